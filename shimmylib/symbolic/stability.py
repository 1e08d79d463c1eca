"""Analytic stability conditions of the trailing wheel with the straight tangent tyre.

Everything here is derived from :func:`~shimmylib.symbolic.trailing_wheel.characteristic_polynomial`
by the Hurwitz/Lienard-Chipart criterion and sympy factorisation; nothing is
typed in from the thesis. Tests compare the results with eq. 2.29 (yaw only)
and eqs. 2.31-2.32 (yaw and lateral).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp

from .hurwitz import lienard_chipart
from .reproducible import reproducible
from .trailing_wheel import characteristic_polynomial
from .tyre import SYMBOLS

__all__ = ["AnalyticBoundaries", "analytic_boundaries", "hurwitz_conditions"]


@cache  # its sympy work is in reproducible callees
def hurwitz_conditions(
    tyre: str = "straight_tangent", lateral: bool = False, undamped: bool = True
) -> dict[str, sp.Expr]:
    """Lienard-Chipart conditions of the trailing wheel (all must be > 0).

    Parameters
    ----------
    tyre : str
        ``"straight_tangent"`` or ``"kluiters"``.
    lateral : bool
        Yaw only or yaw and lateral.
    undamped : bool
        Set ``d_psi = d_y = 0`` (the case of eqs. 2.29 and 2.31) before
        forming the determinants; the conditions are then factored. With
        damping they are left unfactored (factoring the fourth determinant of
        the yaw-and-lateral case takes minutes) - fine for evaluation.
    """
    poly = characteristic_polynomial(tyre, lateral)
    c = poly.all_coeffs()
    if undamped:
        zero = {SYMBOLS["d_psi"]: 0, SYMBOLS["d_y"]: 0}
        c = [sp.expand(x.subs(zero)) for x in c]
    return lienard_chipart(c, factor=undamped)


def _factors_with(expr: sp.Expr, sym: sp.Symbol) -> list[sp.Expr]:
    """Factors of ``expr`` that are linear in ``sym`` (those give boundaries)."""
    _, facs = sp.factor_list(expr)
    return [f for f, _ in facs if f.has(sym) and sp.degree(f, sym) == 1]


@dataclass(frozen=True)
class AnalyticBoundaries:
    """Stability boundaries of the undamped trailing wheel with the straight tangent tyre.

    Attributes
    ----------
    lateral : bool
        Yaw only (boundaries are values of ``e``) or yaw and lateral
        (boundaries are values of ``k_psi`` as functions of ``e``).
    boundaries : dict of str -> sympy.Expr
        Yaw only: ``"divergence"`` ``e = -(t_p + k_psi/C_Fa)``, ``"hopf_lower"``
        ``e = -t_p``, ``"hopf_upper"`` ``e = sigma + a``.
        Yaw and lateral: ``"L"``, ``"P1"``, ``"P2"`` (``k_psi`` on the boundary)
        and ``"inertia"``, the quantity that must be positive for any
        stability (the thesis prints it as ``I_z > m sigma t_p``).
    conditions : dict of str -> sympy.Expr
        The Lienard-Chipart expressions they come from.
    """

    lateral: bool
    boundaries: dict[str, sp.Expr]
    conditions: dict[str, sp.Expr]


@cache
@reproducible
def analytic_boundaries(lateral: bool = False) -> AnalyticBoundaries:
    """Derive the analytic stability boundaries (eq. 2.29, eqs. 2.31-2.32).

    The boundaries are the roots of the factors of the Lienard-Chipart
    conditions that involve the design parameters (``e`` for yaw only,
    ``k_psi`` with lateral flexibility).
    """
    S = SYMBOLS
    cond = hurwitz_conditions("straight_tangent", lateral, True)
    e, k_psi = S["e"], S["k_psi"]
    if not lateral:
        # a_3 > 0 gives the divergence boundary; Delta_2 > 0 the two Hopf boundaries
        (fa,) = _factors_with(cond["a_3"], e)
        (div,) = sp.solve(fa, e)
        hopf = sorted(
            (sp.solve(f, e)[0] for f in _factors_with(cond["Delta_2"], e)),
            key=lambda x: float(x.subs({S["t_p"]: 0.05, S["sigma"]: 0.4, S["a"]: 0.05})),
        )
        b = {"divergence": div, "hopf_lower": hopf[0], "hopf_upper": hopf[1]}
        return AnalyticBoundaries(False, b, cond)
    (fa,) = _factors_with(cond["a_5"], k_psi)
    (L,) = sp.solve(fa, k_psi)
    roots = [sp.solve(f, k_psi)[0] for f in _factors_with(cond["Delta_4"], k_psi)]
    # P2 is the root that does not depend on the tyre's relaxation length
    P2 = next(r for r in roots if not r.has(S["sigma"]))
    P1 = next(r for r in roots if r.has(S["sigma"]))
    # Delta_2 = (positive parameters) * (a factor linear in I_z)
    (inertia,) = [f for f in _factors_with(cond["Delta_2"], S["I_z"]) if not f.is_Symbol]
    # orient it so that it is positive where Delta_2 is positive
    sign = sp.sign(sp.simplify(cond["Delta_2"] / inertia).subs(dict.fromkeys(S.values(), 1)))
    b = {
        "L": sp.simplify(L),
        "P1": sp.simplify(P1),
        "P2": sp.simplify(P2),
        "inertia": sp.expand(sign * inertia),
    }
    return AnalyticBoundaries(True, b, cond)
