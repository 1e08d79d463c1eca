"""Bad input to the string models gets an error that names the problem."""

from __future__ import annotations

import pytest

from shimmylib.tyres.string import (
    StringTyre,
    steady_state_stiffnesses,
    string_transfer,
    tyre_state_space,
)


def test_unknown_model_lists_valid_ones():
    with pytest.raises(ValueError, match="unknown tyre model 'fiala'.*'segel'.*'straight_tangent'"):
        string_transfer("fiala", "Fy", "alpha", 1j)
    with pytest.raises(ValueError, match="valid models"):
        steady_state_stiffnesses("brush")


def test_unknown_output_and_input():
    with pytest.raises(ValueError, match="unknown output 'Fx'"):
        string_transfer("segel", "Fx", "alpha", 1j)
    with pytest.raises(ValueError, match="unknown input 'kappa'"):
        string_transfer("segel", "Fy", "kappa", 1j)


@pytest.mark.parametrize(
    ("field", "value", "words"),
    [
        ("sigma", 0.0, "relaxation length sigma"),
        ("sigma", -0.4, "relaxation length sigma"),
        ("a", 0.0, "half contact length a"),
        ("a", float("nan"), "half contact length a"),
        ("c_c", -1.0, "carcass stiffness c_c"),
    ],
)
def test_non_positive_string_parameters(field, value, words):
    base = {"a": 0.05, "sigma": 0.448, "c_c": 1.2e5}
    base[field] = value
    with pytest.raises(ValueError, match=words):
        string_transfer("von_schlippe", "Fy", "alpha", 1j, base)
    with pytest.raises(ValueError, match="must be positive"):
        StringTyre(**base)


def test_velocity_and_delay_models_in_state_space():
    with pytest.raises(ValueError, match="forward velocity V = -3"):
        tyre_state_space("kluiters", -3.0)
    with pytest.raises(ValueError, match="pure delay"):
        tyre_state_space("von_schlippe", 10.0)
    with pytest.raises(ValueError, match="valid models"):
        tyre_state_space("nope", 10.0)


def test_missing_parameter_names_it():
    with pytest.raises(KeyError, match="c_c"):
        string_transfer("segel", "Fy", "alpha", 1j, {"a": 0.05, "sigma": 0.4})
