"""The rigid ring model mctr: belt equations against eq. 4.5, Jacobians, belt frequencies."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from shimmylib.models import trailing_wheel, tyre_only
from shimmylib.symbolic.nonlinear import T_FY, T_MZ, param, symbolic_tyre_only
from shimmylib.thesis.tyre_baseline import belt_frequencies, k_cpsi_from_total


def _s(name):
    return sp.Symbol(name, real=True)


@pytest.fixture(scope="module")
def ring():
    return symbolic_tyre_only("mctr")


def test_linearised_belt_and_patch_equations_reduce_to_eq_45(ring):
    """Lagrange in relative coordinates, recombined into one equation per body (eq. 4.5)."""
    q = [x.name for x in ring.q]
    assert q == ["y_b", "psi_b", "gamma_b", "y_c", "psi_c"]
    qdd = sp.Matrix([_s("dd" + n) for n in q])
    E = ring.mass * qdd - ring.forcing
    E = dict(zip(q, E, strict=True))
    small = [*ring.q, *ring.u, *qdd, *ring.inputs, T_FY, T_MZ]
    lin = {}
    for k, ex in E.items():
        assert ex.xreplace(dict.fromkeys(small, 0)) == 0
        # first-order Taylor term: one variable at a time, the others set to zero first
        lin[k] = sp.expand(
            sum(
                sp.diff(ex.xreplace({w: 0 for w in small if w is not v}), v).xreplace({v: 0}) * v
                for v in small
            )
        )
    P = {n: param(n) for n in "m_b m_c I_bx I_by I_bz I_cz k_by k_bpsi k_bgamma k_cy k_cpsi "
         "d_by d_bpsi d_bgamma d_cy d_cpsi R_l R_e V".split()}  # fmt: skip
    Om = P["V"] / P["R_e"]
    y_b, psi_b, gamma_b, y_c, psi_c = ring.q
    dy_b, dpsi_b, dgamma_b, dy_c, dpsi_c = ring.u
    ddy_b, ddpsi_b, ddgamma_b, ddy_c, ddpsi_c = qdd
    _, _, ddy_w, _, dpsi, ddpsi = ring.inputs
    R_l = P["R_l"]
    thesis = {
        "a": P["m_b"] * (ddy_w + ddy_b) + P["d_by"] * dy_b + P["k_by"] * y_b
        - P["d_cy"] * dy_c - P["k_cy"] * y_c,
        "b": P["I_bz"] * (ddpsi + ddpsi_b) + P["d_bpsi"] * dpsi_b + P["k_bpsi"] * psi_b
        + P["d_bpsi"] * Om * gamma_b + P["I_by"] * Om * dgamma_b
        - P["d_cpsi"] * dpsi_c - P["k_cpsi"] * psi_c,
        "c": P["I_bx"] * ddgamma_b + P["d_bgamma"] * dgamma_b + P["k_bgamma"] * gamma_b
        - P["d_bgamma"] * Om * psi_b - P["I_by"] * Om * (dpsi + dpsi_b)
        - P["d_cy"] * R_l * dy_c - P["k_cy"] * R_l * y_c,
        "d": P["m_c"] * (ddy_w + ddy_b + ddy_c + R_l * ddgamma_b) + P["d_cy"] * dy_c
        + P["k_cy"] * y_c - T_FY,
        "e": P["I_cz"] * (ddpsi + ddpsi_b + ddpsi_c) + P["d_cpsi"] * dpsi_c
        + P["k_cpsi"] * psi_c - T_MZ,
    }  # fmt: skip
    ours = {
        "a": lin["y_b"] - lin["y_c"],
        "b": lin["psi_b"] - lin["psi_c"],
        "c": lin["gamma_b"] - R_l * lin["y_c"],
        "d": lin["y_c"],
        "e": lin["psi_c"],
    }
    for k in "abcde":
        assert sp.expand(ours[k] - thesis[k]) == 0, f"eq. 4.5{k}"


def test_tyre_only_mctr_jacobians_match_central_differences():
    t = tyre_only("mctr")
    rng = np.random.default_rng(1)
    n = len(t.states)
    x, u = rng.normal(size=n) * 0.005, rng.normal(size=6) * 0.005
    A, B, C, D = t.jacobians(x, u)
    h = 1e-6
    An = np.column_stack([(t.rhs(x + h * e, u) - t.rhs(x - h * e, u)) / (2 * h) for e in np.eye(n)])
    Cn = np.column_stack(
        [(np.array(t.forces(x + h * e, u)) - np.array(t.forces(x - h * e, u))) / (2 * h)
         for e in np.eye(n)]
    )  # fmt: skip
    assert np.allclose(A, An, rtol=1e-6, atol=1e-7 * np.abs(A).max())
    assert np.allclose(C, Cn, rtol=1e-6, atol=1e-7 * np.abs(C).max())
    assert np.all(t.rhs(np.zeros(n), np.zeros(6)) == 0)


def test_trailing_wheel_mctr_yaw_only():
    sys_ = trailing_wheel("mctr")
    assert sys_.states[0] == "psi" and len(sys_.states) == 18
    assert np.all(sys_.f(sys_.equilibrium) == 0)
    rng = np.random.default_rng(2)
    n = len(sys_.states)
    x = rng.normal(size=n) * 0.005
    J = sys_.jac(x)
    h = 1e-6
    Jn = np.column_stack([(sys_.f(x + h * e) - sys_.f(x - h * e)) / (2 * h) for e in np.eye(n)])
    assert np.allclose(J, Jn, rtol=1e-6, atol=1e-7 * np.abs(J).max())
    for name in ("e", "k_psi", "k_cy", "V", "I_by", "zeta_s"):
        pv = sys_.params[name]
        hp = 1e-6 * abs(pv)
        fd = (sys_.f(x, dict(sys_.params, **{name: pv + hp}))
              - sys_.f(x, dict(sys_.params, **{name: pv - hp}))) / (2 * hp)  # fmt: skip
        exact = sys_.jac_p(x, None, name)
        scale = np.abs(sys_.f(x)) / abs(pv) + np.abs(exact) + 1e-12
        assert np.all(np.abs(fd - exact) <= 1e-5 * scale), name


def test_belt_natural_frequencies_with_fixed_rim():
    """Appendix II: 42.41 Hz (lateral) and 53.49 Hz (yaw, camber) - printed values."""
    f = belt_frequencies()
    assert f["lateral"] == pytest.approx(42.41, abs=0.05)
    assert f["yaw"] == pytest.approx(53.49, abs=0.05)
    assert f["camber"] == pytest.approx(53.49, abs=0.05)


def test_contact_patch_yaw_stiffness_from_the_total():
    """Eq. II.8: 1/k_psi,tyre = 1/k_bpsi + 1/k_cpsi; Table II.5 prints 5.51e3 N m/rad."""
    assert k_cpsi_from_total() == pytest.approx(5.51e3, rel=0.005)
