"""The nonlinear models' Lagrange equations against sympy's LagrangesMethod.

:func:`shimmylib.symbolic.nonlinear._lagrange` forms ``M q'' = f`` on plain
symbols; sympy's :class:`~sympy.physics.mechanics.LagrangesMethod` differentiates
the time functions themselves.  Both routes must give the same equations: they
are compared at random values of every symbol, on a yaw-only carrier (straight
tangent string tyre), a lateral one (mc) and two tyres driven by a prescribed
wheel motion (mc; mctr, whose rigid ring brings the spin, a torque on the belt
frame and a Rayleigh function of the coordinates), with the loads on the wheel.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me

from shimmylib.symbolic import nonlinear


def _sympy_route(kinetic, potential, rayleigh, coords, loads, N):
    lm = me.LagrangesMethod(kinetic - potential, coords, forcelist=loads or None, frame=N)
    lm.form_lagranges_equations()
    forcing = lm.forcing
    if rayleigh != 0:
        forcing = forcing + sp.Matrix(
            [-sp.diff(rayleigh, c.diff(me.dynamicsymbols._t)) for c in coords]
        )
    return lm.mass_matrix, forcing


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
    monkeypatch.setattr(nonlinear, "_lagrange", _sympy_route)
    theirs, syms_ref = _values(_build(tyre, lateral, kind))
    assert syms == syms_ref
    assert np.any(ours != 0) and ours.size >= 2
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12)
