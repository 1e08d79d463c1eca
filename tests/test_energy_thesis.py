"""The investigation of the printed energies of Figs 3.6-3.7 (shimmylib.thesis.energy)."""

from __future__ import annotations

import numpy as np
import pytest

import shimmylib
from shimmylib.energy import shimmy_energy
from shimmylib.thesis.energy import (
    PRINTED_FIG_3_6_3_7,
    first_period_energy,
    fit_printed_energies,
    von_schlippe_energy,
)

P = shimmylib.load_parameters()
a = P["a"]
A, ETA, XI = np.radians(1.0), 1.5 * P["a"], np.radians(150.0)


def test_free_parameter_formula_matches_string_model():
    st = shimmylib.tyres.string.StringTyre.from_params(P)
    lam = a * np.array([5.0, 10.0, 40.0, 100.0])
    ours = von_schlippe_energy(lam, A, ETA, XI, st.C_Fa, st.C_Ma, st.sigma, st.a)
    ref = shimmy_energy("von_schlippe", lam, A, ETA, XI)
    for key in ("W_y", "W_z", "W"):
        np.testing.assert_allclose(ours[key], ref[key], rtol=1e-12)


def test_table_ii2_does_not_give_the_printed_numbers():
    """The difference READING-NOTES reports: several per cent, both figures."""
    for k in (40, 10):
        r = shimmy_energy("von_schlippe", k * a, A, ETA, XI)
        assert abs(r["W"] / PRINTED_FIG_3_6_3_7[k]["W"] - 1) > 0.01
        # but the signs agree
        for key in ("W_y", "W_z", "W"):
            assert np.sign(r[key]) == np.sign(PRINTED_FIG_3_6_3_7[k][key])


def test_no_input_reading_fits_both_figures():
    one = {k: fit_printed_energies(("eta", "xi"), P, wavelengths=(k,)) for k in (40, 10)}
    assert one[40]["max_residual"] < 1e-8 and one[10]["max_residual"] < 1e-8
    assert abs(one[40]["values"]["eta"] - one[10]["values"]["eta"]) > 0.4 * a
    assert fit_printed_energies(("eta", "xi"), P)["max_residual"] > 0.01
    assert fit_printed_energies(("A", "eta"), P)["max_residual"] > 0.01


def test_longer_relaxation_length_reproduces_printed_numbers():
    """Two string parameters fit four printed numbers to their printed precision."""
    f = fit_printed_energies(("sigma", "c_c"), P)
    assert f["max_residual"] < 2e-4
    assert f["values"]["sigma"] == pytest.approx(0.539, abs=0.002)
    assert f["values"]["c_c"] == pytest.approx(0.863e5, rel=0.01)
    # freeing a as well leaves it where it was
    g = fit_printed_energies(("sigma", "c_c", "a"), P)
    assert g["values"]["a"] == pytest.approx(a, rel=1e-3)


def test_first_period_from_rest_is_not_the_printed_number():
    for k in (40, 10):
        r = first_period_energy(k * a, A, ETA, XI, P)
        assert abs(r["W"] / PRINTED_FIG_3_6_3_7[k]["W"] - 1) > 0.2


def test_bad_fit_name():
    with pytest.raises(ValueError, match="unknown quantity"):
        fit_printed_energies(("mu",), P)
    with pytest.raises(ValueError, match="either c_c"):
        fit_printed_energies(("c_c", "C_Fa"), P)
