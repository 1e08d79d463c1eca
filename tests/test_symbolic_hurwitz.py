"""Hurwitz conditions derived in sympy recover eq. 2.29 and eqs. 2.31-2.32."""

from __future__ import annotations

import numpy as np
import sympy as sp

from shimmylib.analysis.linear import eigenvalues, symbol_values
from shimmylib.symbolic.hurwitz import hurwitz_determinants, hurwitz_matrix, lienard_chipart
from shimmylib.symbolic.stability import analytic_boundaries, hurwitz_conditions
from shimmylib.symbolic.tyre import SYMBOLS as S

m, I_z, e = S["m"], S["I_z"], S["e"]
k_psi, k_y = S["k_psi"], S["k_y"]
C_Fa, t_p, sigma, a = S["C_Fa"], S["t_p"], S["sigma"], S["a"]


def test_hurwitz_matrix_textbook_cases():
    s = sp.Symbol("s")
    H = hurwitz_matrix(sp.Poly(s**3 + 6 * s**2 + 11 * s + 6, s))
    assert H == sp.Matrix([[6, 6, 0], [1, 11, 0], [0, 6, 6]])
    assert all(d > 0 for d in hurwitz_determinants(sp.Poly((s + 1) * (s + 2) * (s + 3), s)))
    # s^3 + s^2 + s + 1 = (s + 1)(s^2 + 1): marginal, Delta_2 = 0
    assert hurwitz_determinants([1, 1, 1, 1])[1] == 0
    # s^2 - s + 1: unstable
    assert hurwitz_determinants([1, -1, 1])[0] < 0
    c = sp.symbols("c0:5", positive=True)
    lc = lienard_chipart(list(c))
    assert set(lc) == {"a_4", "a_2", "Delta_3", "Delta_1"}


def test_yaw_only_boundaries_are_eq_2_29():
    b = analytic_boundaries(False).boundaries
    assert sp.simplify(b["divergence"] - (-(t_p + k_psi / C_Fa))) == 0
    assert sp.simplify(b["hopf_lower"] - (-t_p)) == 0
    assert sp.simplify(b["hopf_upper"] - (sigma + a)) == 0
    # the shimmy boundaries do not depend on inertia, velocity, C_Fa or k_psi
    for key in ("hopf_lower", "hopf_upper"):
        assert not b[key].free_symbols & {I_z, m, S["V"], C_Fa, k_psi}


def test_yaw_and_lateral_boundaries_are_eq_2_32():
    b = analytic_boundaries(True).boundaries
    P1 = (
        -k_y * e**2
        + k_y * e * (sigma + a)
        + I_z * (C_Fa - e * k_y) / (m * (sigma + a))
        + I_z * k_y / m
        - C_Fa * t_p
    )
    P2 = k_y * (e + t_p) * (I_z - e * m * t_p) / (m * t_p)
    L = -C_Fa * (e + t_p)
    assert sp.simplify(b["P1"] - P1) == 0
    assert sp.simplify(b["P2"] - P2) == 0
    assert sp.simplify(b["L"] - L) == 0
    # none depends on V (Sec. 2.4.2)
    assert all(S["V"] not in b[k].free_symbols for k in ("P1", "P2", "L"))


def test_delta_4_is_product_of_the_two_parabolas():
    """Delta_4 = (positive) * (k_psi - P2) * (P1 - k_psi): between P1 and P2 is stable."""
    b = analytic_boundaries(True)
    d4 = b.conditions["Delta_4"]
    ratio = sp.simplify(d4 / ((k_psi - b.boundaries["P2"]) * (b.boundaries["P1"] - k_psi)))
    assert ratio.free_symbols <= {C_Fa, I_z, S["V"], m, t_p, sigma, a}
    assert sp.simplify(ratio - C_Fa**2 * I_z * S["V"] ** 2 * m**3 * t_p * (sigma + a)) == 0


def test_inertia_condition_differs_from_the_printed_one():
    """Derived: I_z > m t_p (sigma + a); the thesis prints I_z > m sigma t_p.

    With I_z between the two the system is unstable at every (e, k_psi) of a
    dense grid (eigenvalues), so the derived condition is the right one.
    """
    inertia = analytic_boundaries(True).boundaries["inertia"]
    assert sp.expand(inertia - (I_z - m * t_p * (sigma + a))) == 0
    v = symbol_values()
    lo, hi = float(v["m"] * v["t_p"] * v["sigma"]), float(v["m"] * v["t_p"] * (v["sigma"] + v["a"]))
    I_gap = 0.5 * (lo + hi) - 0.66  # wheel share stays at I_wz = 0.66
    E, K = np.meshgrid(np.linspace(-0.1, 0.5, 61), np.linspace(1e3, 80e3, 60))
    lam = eigenvalues("straight_tangent", True, e=E, k_psi=K, I_sz=I_gap)
    assert np.all(lam[..., 0].real > 0)
    # just above the derived bound, part of the plane is stable again
    lam = eigenvalues("straight_tangent", True, e=E, k_psi=K, I_sz=hi * 1.05 - 0.66)
    assert np.any(lam[..., 0].real < 0)


def test_conditions_cached_and_damped_variant():
    assert hurwitz_conditions("straight_tangent", True) is hurwitz_conditions(
        "straight_tangent", True
    )
    damped = hurwitz_conditions("straight_tangent", False, undamped=False)
    assert S["d_psi"] in damped["Delta_2"].free_symbols


def test_labelled_points_of_fig_2_12():
    """The points marked on Fig. 2.12 are intersections of the derived boundaries:
    P1 = L at e = -I_z/(m(sigma+a)) and e = sigma + a + C_Fa/k_y; P1 = P2 at
    e = C_Fa t_p/(k_y (sigma + a + t_p)); P2 = 0 at e = -t_p and e = I_z/(m t_p)."""
    b = analytic_boundaries(True).boundaries
    P1, P2, L = b["P1"], b["P2"], b["L"]

    def roots(expr):
        return {sp.simplify(r) for r in sp.solve(sp.numer(sp.together(expr)), e)}

    def same(a_set, b_set):
        return len(a_set) == len(b_set) and all(
            any(sp.simplify(x - y) == 0 for y in b_set) for x in a_set
        )

    assert same(roots(P1 - L), {-I_z / (m * (sigma + a)), sigma + a + C_Fa / k_y})
    assert same(roots(P1 - P2), {C_Fa * t_p / (k_y * (sigma + a + t_p))})
    assert same(roots(P2), {-t_p, I_z / (m * t_p)})
