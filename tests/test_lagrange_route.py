"""The nonlinear models' Lagrange equations against sympy's LagrangesMethod.

:func:`shimmylib.symbolic.lagrange.mass_and_forcing` forms ``M q'' = f`` on plain
symbols; :func:`~shimmylib.symbolic.lagrange.mass_and_forcing_by_lagranges_method`
lets sympy's ``LagrangesMethod`` differentiate the time functions themselves.
Both routes must give the same equations: they are compared at random values of
every symbol, on a yaw-only carrier (straight
tangent string tyre), a lateral one (mc) and two tyres driven by a prescribed
wheel motion (mc; mctr, whose rigid ring brings the spin, a torque on the belt
frame and a Rayleigh function of the coordinates), with the loads on the wheel.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from shimmylib.symbolic import nonlinear
from shimmylib.symbolic.lagrange import mass_and_forcing_by_lagranges_method


def _build(tyre: str, lateral: bool, kind: str):
    if kind == "tyre":
        return nonlinear.symbolic_tyre_only(tyre)
    return nonlinear.symbolic_trailing_wheel(tyre, lateral)


def _values(model) -> np.ndarray:
    exprs = list(model.mass) + list(model.forcing)
    if model.axle_mass is not None:  # the loads on the prescribed wheel
        exprs += list(model.axle_mass) + list(model.axle_forcing)
    syms = sorted(set().union(*(sp.sympify(x).free_symbols for x in exprs)), key=str)
    vals = np.random.default_rng(7).uniform(0.3, 1.7, len(syms))
    return np.array(sp.lambdify(syms, exprs, "math")(*vals), dtype=float), syms


@pytest.mark.parametrize(
    ("tyre", "lateral", "kind"),
    [
        ("straight_tangent", False, "trailing"),
        ("mc", True, "trailing"),
        ("mc", False, "tyre"),
        ("mctr", False, "tyre"),
    ],
)
def test_the_plain_symbol_route_equals_lagranges_method(monkeypatch, tyre, lateral, kind):
    ours, syms = _values(_build(tyre, lateral, kind))
    monkeypatch.setattr(nonlinear, "_lagrange", mass_and_forcing_by_lagranges_method)
    theirs, syms_ref = _values(_build(tyre, lateral, kind))
    assert syms == syms_ref
    assert np.any(ours != 0) and ours.size >= 2
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12)
