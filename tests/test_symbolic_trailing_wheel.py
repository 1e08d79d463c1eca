"""The Lagrange-derived trailing wheel equals eqs. 2.27, 2.28 and 2.30 of the thesis."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from shimmylib.analysis.linear import symbol_values, system_matrix
from shimmylib.symbolic.lagrange import linearize_second_order
from shimmylib.symbolic.trailing_wheel import (
    Fy,
    Mz,
    characteristic_polynomial,
    closed_loop,
    trailing_wheel_equations,
)
from shimmylib.symbolic.tyre import SYMBOLS as S
from shimmylib.symbolic.tyre import symbolic_tyre
from shimmylib.tyres.string import string_transfer, tyre_state_space

m, I_z, e, V = S["m"], S["I_z"], S["e"], S["V"]
k_psi, d_psi, k_y, d_y = S["k_psi"], S["d_psi"], S["k_y"], S["d_y"]
C_Fa, t_p, sigma, a = S["C_Fa"], S["t_p"], S["sigma"], S["a"]


def _zero(M):
    return sp.simplify(M) == sp.zeros(*M.shape)


def test_yaw_only_equals_eq_2_27():
    """I_t psi'' + d_psi psi' + k_psi psi = -e Fy + Mz, I_t = I_z + m e^2."""
    lin = trailing_wheel_equations(False).linear
    assert _zero(lin.M - sp.Matrix([[I_z + m * e**2]]))
    assert _zero(lin.D - sp.Matrix([[d_psi]]))
    assert _zero(lin.K - sp.Matrix([[k_psi]]))
    assert _zero(lin.B - sp.Matrix([[-e, 1]]))
    tw = trailing_wheel_equations(False)
    assert tw.y_w == sp.Matrix([[-e]]) and tw.psi == sp.Matrix([[1]])  # y_w = -e psi


def test_yaw_and_lateral_equals_eq_2_30():
    lin = trailing_wheel_equations(True).linear
    assert _zero(lin.M - sp.diag(m, I_z))
    assert _zero(lin.D - sp.Matrix([[d_y, d_y * e], [d_y * e, d_y * e**2 + d_psi]]))
    assert _zero(lin.K - sp.Matrix([[k_y, k_y * e], [k_y * e, k_y * e**2 + k_psi]]))
    assert _zero(lin.B - sp.eye(2))


def test_nonlinear_yaw_only_tyre_moment_arm_is_exact():
    """The generalised force of Fy on psi is exactly -e Fy (not only linearised)."""
    eom = trailing_wheel_equations(False).eom[0]
    assert sp.simplify(sp.diff(eom, Fy) - e) == 0
    assert sp.simplify(sp.diff(eom, Mz) + 1) == 0


def test_linearize_rejects_non_equilibrium():
    t = sp.Symbol("t")
    q = sp.Function("q")(t)
    with pytest.raises(ValueError, match="not an equilibrium"):
        linearize_second_order(sp.Matrix([q.diff(t, 2) + 1]), [q])


def test_closed_loop_straight_tangent_equals_eq_2_28():
    """State (psi, psi', alpha') here, (psi', psi, alpha') in the thesis."""
    A = closed_loop("straight_tangent", False).A
    I_t = I_z + m * e**2
    A_thesis = sp.Matrix(
        [
            [-d_psi / I_t, -k_psi / I_t, -C_Fa * (e + t_p) / I_t],
            [1, 0, 0],
            [(e - a) / sigma, V / sigma, -V / sigma],
        ]
    )
    P = sp.Matrix([[0, 1, 0], [1, 0, 0], [0, 0, 1]])
    assert _zero(P * A * P.T - A_thesis)


def test_characteristic_polynomial_yaw_only():
    """READING-NOTES / Sec. 2.4.1 (d_psi = 0):
    I_t sigma s^3 + I_t V s^2 + (k_psi sigma + C_Fa (e+t_p)(e-a)) s + V (k_psi + C_Fa (e+t_p))."""
    s = sp.Symbol("s")
    poly = characteristic_polynomial("straight_tangent", False, s).as_expr().subs(d_psi, 0)
    I_t = I_z + m * e**2
    thesis = (
        I_t * sigma * s**3
        + I_t * V * s**2
        + (k_psi * sigma + C_Fa * (e + t_p) * (e - a)) * s
        + V * (k_psi + C_Fa * (e + t_p))
    )
    assert sp.expand(poly - thesis) == 0


@pytest.mark.parametrize("model", ["straight_tangent", "kluiters"])
def test_symbolic_tyre_equals_numeric_state_space(model):
    ty = symbolic_tyre(model)
    Vn = 17.0
    vals = {k: float(v) for k, v in symbol_values(V=Vn).items()}
    sub = {S[k]: v for k, v in vals.items()}
    num = tyre_state_space(model, Vn)
    for sym_m, num_m in ((ty.A, num.A), (ty.B, num.B), (ty.C, num.C), (ty.D, num.D)):
        np.testing.assert_allclose(np.array(sym_m.subs(sub), dtype=float), num_m, rtol=1e-12)


@pytest.mark.parametrize("tyre", ["straight_tangent", "kluiters"])
@pytest.mark.parametrize("lateral", [False, True])
def test_eigenvalues_are_roots_of_frequency_domain_determinant(tyre, lateral):
    """Independent check of the closed loop: at each eigenvalue s of A,
    det(M s^2 + D s + K - B H(s) T) = 0, with T the wheel kinematics and H
    from string_transfer (frequency domain)."""
    vals = symbol_values(V=20.0, e=0.1, d_psi=3.0, d_y=50.0)
    A = system_matrix(tyre, lateral, V=20.0, e=0.1, d_psi=3.0, d_y=50.0)
    lam = np.linalg.eigvals(A)
    lin = trailing_wheel_equations(lateral).linear
    sub = {S[k]: float(v) for k, v in vals.items()}
    M, D, K, B = (np.array(x.subs(sub), dtype=float) for x in (lin.M, lin.D, lin.K, lin.B))
    tw = trailing_wheel_equations(lateral)
    Ty = np.array(tw.y_w.subs(sub), dtype=float)[0]
    Tp = np.array(tw.psi.subs(sub), dtype=float)[0]
    for s in lam:
        p = s / vals["V"]
        H = np.array([[string_transfer(tyre, o, i, p) for i in ("y", "psi")] for o in ("Fy", "Mz")])
        BHT = B @ H @ np.vstack([Ty, Tp])
        Z = M * s**2 + D * s + K - BHT
        scale = sum(np.linalg.norm(X) for X in (M * s**2, D * s, K, BHT))
        assert np.linalg.svd(Z, compute_uv=False)[-1] <= 1e-10 * scale, (s, Z)
