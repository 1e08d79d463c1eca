"""The exact public entry points the issues name exist at the top level."""

import pytest

import shimmylib as sl


@pytest.mark.parametrize(
    "name",
    [
        "load_parameters",
        "read_tir",
        "magic_formula",
        "string_transfer",
        "shimmy_energy",
        "trailing_wheel",
        "tyre_only",
        "units",
    ],
)
def test_entry_point_exists(name):
    assert callable(getattr(sl, name)) or name == "units"


def test_every_listed_name_resolves():
    for name in sl.__all__:
        assert getattr(sl, name) is not None, name


def test_continuation_module():
    from shimmylib import continuation as cont

    for name in ("ODE", "equilibria", "cycles", "hopf_curve", "fold_curve", "cycle_fold_curve"):
        assert hasattr(cont, name), name


def test_unknown_attribute():
    with pytest.raises(AttributeError, match="no attribute 'magic'"):
        sl.magic  # noqa: B018


def test_lazy_names_are_the_functions_not_their_modules():
    import types

    assert callable(sl.simulate) and not isinstance(sl.simulate, types.ModuleType)
    assert isinstance(sl.continuation, types.ModuleType)
