"""The derived mct equations with lateral flexibility against eq. 4.21 of Ran (2016)."""

from __future__ import annotations

import pytest
import sympy as sp

from shimmylib.symbolic.nonlinear import T_FY, T_MZ, param, symbolic_trailing_wheel


@pytest.fixture(scope="module")
def mct():
    return symbolic_trailing_wheel("mct", lateral=True)


def _sym(name):
    return sp.Symbol(name, real=True)


def _thesis_421(dy_s_in_V_cy):
    """Eq. 4.21 typed in from the thesis, with m = m_s + m_w - m_c, I_z = I_sz + I_wz.

    ``dy_s_in_V_cy`` is the factor of dy_s/dt in V_cy: ``cos(psi)`` by the
    kinematics, ``sin(psi)`` as printed in eqs. 4.21d and 4.22.
    """
    psi, y_s, y_c, alpha, phi = (_sym(n) for n in "psi y_s y_c alpha_c phi".split())
    dpsi, dy_s, dy_c = (_sym(n) for n in "dpsi dy_s dy_c".split())
    ddpsi, ddy_s, ddy_c = (_sym(n) for n in "ddpsi ddy_s ddy_c".split())
    p = {
        n: param(n) for n in "m_s m_w m_c I_sz I_wz e k_psi d_psi k_y d_y k_c d_c V sigma_c".split()
    }
    m = p["m_s"] + p["m_w"] - p["m_c"]
    I_z = p["I_sz"] + p["I_wz"]
    e, m_c, V = p["e"], p["m_c"], p["V"]
    s, c = sp.sin(psi), sp.cos(psi)
    cross = e * m * c + y_c * m_c * s + e * m_c * c
    a = (
        (I_z + m * e**2 + m_c * e**2 + m_c * y_c**2) * ddpsi - e * m_c * ddy_c
        + p["d_psi"] * dpsi + p["k_psi"] * psi + 2 * m_c * y_c * dy_c * dpsi - cross * ddy_s
        - (T_MZ - e * T_FY)
    )  # fmt: skip
    b = (
        (m + m_c) * ddy_s + m_c * c * ddy_c - cross * ddpsi + p["d_y"] * dy_s + p["k_y"] * y_s
        - 2 * m_c * dy_c * dpsi * s + e * m * dpsi**2 * s + m_c * (e * s - y_c * c) * dpsi**2
        - T_FY * c
    )  # fmt: skip
    cc = (
        m_c * ddy_c + m_c * c * ddy_s - e * m_c * ddpsi + p["d_c"] * dy_c + p["k_c"] * y_c
        - m_c * y_c * dpsi**2 - T_FY
    )  # fmt: skip
    V_cx = V * c + dy_s * s - y_c * dpsi
    V_cy = -V * s + dy_s * dy_s_in_V_cy(psi) + dy_c - e * dpsi
    V_c = sp.sqrt(V_cx**2 + V_cy**2)
    d = (-V_cy - V_cx * alpha) / p["sigma_c"]
    ee = (-V_cx * phi - V_cx * dpsi / V_c) / p["sigma_c"]
    return sp.Matrix([a, b, cc]), sp.Matrix([d, ee]), (ddpsi, ddy_s, ddy_c)


def _derived(model):
    qdd = sp.Matrix([_sym("dd" + q.name) for q in model.q])
    undamped = {param("zeta_s"): 0}  # eq. 4.21 is printed without structural damping
    return (model.mass * qdd - model.forcing).subs(undamped), model.zdot


def test_mechanical_equations_equal_eq_421abc(mct):
    ours, _ = _derived(mct)
    thesis, _, _ = _thesis_421(sp.cos)
    assert [q.name for q in mct.q] == ["psi", "y_s", "y_c"]
    for k in range(3):
        assert sp.simplify(sp.expand(ours[k] - thesis[k])) == 0, f"eq. 4.21{'abc'[k]}"


def test_relaxation_equations_equal_eq_421de_with_cos(mct):
    _, zdot = _derived(mct)
    _, thesis, _ = _thesis_421(sp.cos)
    for k in range(2):
        assert sp.simplify(zdot[k] - thesis[k]) == 0, f"eq. 4.21{'de'[k]}"


def test_printed_sin_in_V_cy_is_not_what_the_kinematics_give(mct):
    """Eqs. 4.21d and 4.22 print dy_s/dt sin(psi) in V_cy: a misprint (see the book)."""
    _, zdot = _derived(mct)
    _, printed, _ = _thesis_421(sp.sin)
    diff = sp.simplify(zdot[0] - printed[0])
    assert diff != 0
    dy_s, psi = _sym("dy_s"), _sym("psi")
    # the whole difference is dy_s (sin psi - cos psi) / sigma_c
    expected = dy_s * (sp.sin(psi) - sp.cos(psi)) / param("sigma_c")
    assert sp.simplify(diff - expected) == 0
