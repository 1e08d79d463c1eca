"""String tyres of chapter 2 (straight tangent, Kluiters) on the nonlinear trailing wheel.

``shimmylib.models.trailing_wheel`` derives these by the same Lagrange routine
as models m-mctr, with exact kinematics; linearised at straight running they
must reproduce the linear chapter-2 route (:mod:`shimmylib.analysis.linear`):
the same spectrum, and the same Hopf boundaries (eq. 2.29, eqs. 2.31-2.32).
Chapter 2 has no structural damping, so ``zeta_s = 0`` wherever the two
routes are compared.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq, linear_sum_assignment

import shimmylib
from shimmylib import continuation as cont
from shimmylib.analysis.linear import analytic_boundary_values, eigenvalues, system_matrix
from shimmylib.models import trailing_wheel, tyre_only
from shimmylib.symbolic.nonlinear import (
    LINEAR_TYRE_MODELS,
    MF_TYRE_MODELS,
    TYRE_MODELS,
    symbolic_trailing_wheel,
)
from shimmylib.tyres.string import tyre_state_space

TYRES = ("straight_tangent", "kluiters")
CASES = [(t, lat) for t in TYRES for lat in (False, True)]
#: the thesis baseline and two other (e, V) points; the last with suspension damping
POINTS = [{}, {"e": -0.1, "V": 10.0}, {"e": 0.45, "V": 50.0, "d_psi": 20.0, "d_y": 500.0}]


def _chapter2_params() -> dict[str, float]:
    return dict(shimmylib.load_parameters(), zeta_s=0.0)


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"{c[0]}-{'lat' if c[1] else 'yaw'}")
def system(request):
    tyre, lateral = request.param
    return trailing_wheel(tyre, lateral, _chapter2_params())


def _matched(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pair two spectra by least total distance (robust against sorting ties)."""
    i, j = linear_sum_assignment(np.abs(a[:, None] - b[None, :]))
    return a[i], b[j]


def test_tyre_model_tuples():
    assert TYRE_MODELS == ("straight_tangent", "kluiters", "m", "mc", "mct", "mctr")
    assert LINEAR_TYRE_MODELS + MF_TYRE_MODELS == TYRE_MODELS


def test_reads_the_chapter2_parameter_names_only(system):
    """No Magic Formula coefficient, no F_z: C_Fa and t_p come from a, sigma_string, c_c."""
    names = {"e", "V", "k_psi", "d_psi", "m_w", "m_s", "I_wz", "I_sz", "a", "sigma_string"}
    names |= {"c_c", "zeta_s"} | ({"k_y", "d_y"} if system.lateral else set())
    assert set(system.params) == names
    assert system._mod.MF_VARIANT == "linear"


def test_states_are_wheel_frame_relaxation_states(system):
    z = ["alpha_p"] if system.tyre == "straight_tangent" else ["alpha_p", "alpha_l", "phi_l"]
    q = ["psi", "y_s"] if system.lateral else ["psi"]
    assert system.states == q + ["d" + c for c in q] + z


@pytest.mark.parametrize("change", POINTS, ids=["baseline", "e-0.1_V10", "e0.45_V50_damped"])
def test_spectrum_equals_the_chapter2_route(system, change):
    p = dict(system.params, **change)
    lam = np.linalg.eigvals(system.jac(system.equilibrium, p))
    lam2 = eigenvalues(system.tyre, system.lateral, _chapter2_params(), **change)
    assert lam.shape == lam2.shape
    a, b = _matched(lam, lam2)
    assert np.all(np.abs(a - b) <= 1e-9 * np.abs(b))


@pytest.mark.parametrize("lateral", [False, True])
def test_straight_tangent_jacobian_is_the_chapter2_matrix(lateral):
    """Same tyre state alpha_p: the matrices agree entry by entry after y_w = y_s - e psi."""
    p = _chapter2_params()
    sys_ = trailing_wheel("straight_tangent", lateral, p)
    J = sys_.jac(sys_.equilibrium)
    A = system_matrix("straight_tangent", lateral, p)
    if lateral:  # (psi, y_s, dpsi, dy_s, alpha_p) -> (y_w, psi, dy_w, dpsi, alpha_p)
        Tq = np.array([[-p["e"], 1.0], [1.0, 0.0]])
        T = np.zeros((5, 5))
        T[:2, :2] = T[2:4, 2:4] = Tq
        T[4, 4] = 1.0
        J = T @ J @ np.linalg.inv(T)
    assert np.allclose(J, A, rtol=1e-12, atol=1e-12 * np.abs(A).max())


def test_structural_damping_is_the_only_addition_at_the_baseline():
    """With zeta_s of Table 4.2 the yaw row gains -D_s/I_t (eq. 4.17), nothing else."""
    p = dict(shimmylib.load_parameters())
    sys_ = trailing_wheel("straight_tangent", False, p)
    J = sys_.jac(sys_.equilibrium)
    A = system_matrix("straight_tangent", False, p)
    D_s = sys_.structure()["D_s"]
    I_t = p["I_sz"] + p["I_wz"] + (p["m_s"] + p["m_w"]) * p["e"] ** 2
    A[1, 1] -= float(np.squeeze(D_s)) / I_t
    assert p["zeta_s"] > 0
    assert np.allclose(J, A, rtol=1e-12, atol=1e-12 * np.abs(A).max())


def test_hopf_trails_of_the_yaw_only_straight_tangent_are_eq_2_29():
    """Equilibria in e: Hopf at e = -t_p and e = sigma + a (undamped, eq. 2.29)."""
    p = _chapter2_params()
    sys_ = trailing_wheel("straight_tangent", False, p)
    br = cont.equilibria(sys_, sys_.equilibrium, "e", (-0.3, 0.7))
    hs = sorted(h.params["e"] for h in br.of_kind("H"))
    b = analytic_boundary_values(False, p)
    assert len(hs) == 2
    assert hs[0] == pytest.approx(float(b["hopf_lower"]), abs=1e-8)
    assert hs[1] == pytest.approx(float(b["hopf_upper"]), abs=1e-8)


def test_hopf_stiffnesses_of_the_lateral_straight_tangent_are_eq_2_32():
    """Equilibria in k_psi at e = 0.2: Hopf at the boundaries P1 and P2 (eqs. 2.31-2.32)."""
    p = _chapter2_params()
    sys_ = trailing_wheel("straight_tangent", True, p)
    br = cont.equilibria(sys_, sys_.equilibrium, "k_psi", (1e3, 2e5))
    hs = sorted(h.params["k_psi"] for h in br.of_kind("H"))
    b = analytic_boundary_values(True, p)
    expected = sorted([float(b["P1"]), float(b["P2"])])
    assert len(hs) == 2
    assert hs == pytest.approx(expected, rel=1e-8)


def test_hopf_trail_of_the_kluiters_tyre_is_the_chapter2_crossing():
    """No closed form for Kluiters: the crossing of the chapter-2 eigenvalues instead."""
    p = _chapter2_params()
    sys_ = trailing_wheel("kluiters", False, p)
    br = cont.equilibria(sys_, sys_.equilibrium, "e", (0.2, 0.7))
    hs = [h.params["e"] for h in br.of_kind("H")]
    assert len(hs) == 1

    def lead(e: float) -> float:
        return float(eigenvalues("kluiters", False, p, e=e)[0].real)

    e_ch2 = brentq(lead, hs[0] - 0.02, hs[0] + 0.02, xtol=1e-14, rtol=1e-15)
    assert hs[0] == pytest.approx(e_ch2, abs=1e-8)


def _state(system, rng, scale=0.02):
    return rng.normal(size=len(system.states)) * scale


def test_state_jacobian_matches_central_differences(system):
    rng = np.random.default_rng(11)
    n = len(system.states)
    p = dict(system.params, zeta_s=0.05, d_psi=10.0)
    for _ in range(3):
        x = _state(system, rng)
        J = system.jac(x, p)
        h = 1e-6
        Jn = np.column_stack(
            [(system.f(x + h * v, p) - system.f(x - h * v, p)) / (2 * h) for v in np.eye(n)]
        )
        assert np.allclose(J, Jn, rtol=1e-6, atol=1e-7 * np.abs(J).max())


def test_parameter_jacobian_matches_central_differences(system):
    """Every parameter, the string ones (through C_Fa, C_Ma of eq. 2.15) included."""
    rng = np.random.default_rng(5)
    x = _state(system, rng)
    p0 = dict(system.params, zeta_s=0.05)
    f0 = np.abs(system.f(x, p0))
    JP = system.jac_params(x, p0)
    for j, name in enumerate(system.params):
        pv = p0[name]
        h = 1e-5 * max(abs(pv), 1e-2)
        pp, pm = dict(p0), dict(p0)
        pp[name], pm[name] = pv + h, pv - h
        fd = (system.f(x, pp) - system.f(x, pm)) / (2 * h)
        exact = system.jac_p(x, p0, name)
        assert np.array_equal(exact, JP[:, j])
        scale = f0 / max(abs(pv), 1e-2) + np.abs(exact) + 1e-12
        assert np.all(np.abs(fd - exact) <= 1e-6 * scale), name
    assert np.any(system.jac_p(x, p0, "c_c") != 0)


def test_straight_running_is_an_equilibrium_and_yaw_enters_exactly():
    """x = 0 is an equilibrium; a large yaw angle stays in sin/cos (exact kinematics)."""
    p = _chapter2_params()
    sys_ = trailing_wheel("straight_tangent", False, p)
    assert np.all(sys_.f(sys_.equilibrium) == 0)
    x = np.array([0.6, 0.0, 0.0])  # psi = 0.6 rad, at rest in yaw, no deflection
    alpha_dot = sys_.f(x)[2]
    assert alpha_dot == pytest.approx(p["V"] * np.sin(0.6) / p["sigma_string"], rel=1e-14)
    sym = symbolic_trailing_wheel("kluiters", True)
    assert sym.mf_variant == "linear" and sym.slips.rows == 2


@pytest.mark.parametrize("tyre", TYRES)
def test_tyre_only_transfer_equals_the_chapter2_state_space(tyre):
    """Prescribed wheel motion: the same (Fy, Mz) transfer from (y_w, psi) as eqs. 2.22/2.24."""
    p = _chapter2_params()
    t = tyre_only(tyre, p)
    A, B, C, D = t.state_space()
    ss = tyre_state_space(tyre, p["V"], p)
    n = A.shape[0]
    assert n == ss.A.shape[0]
    for s in (2j, 15.0 + 40j, 300j):
        R = np.linalg.solve(s * np.eye(n) - A, np.eye(n))
        Rs = np.linalg.solve(s * np.eye(n) - ss.A, np.eye(n))
        for k6, k4 in ((0, 0), (3, 2)):  # y_w, psi; the next columns are their derivatives
            w6 = np.array([1.0, s, s * s])
            H = C @ R @ (B[:, k6 : k6 + 3] @ w6) + D[:, k6 : k6 + 3] @ w6
            w4 = np.array([1.0, s])
            Hs = ss.C @ Rs @ (ss.B[:, k4 : k4 + 2] @ w4) + ss.D[:, k4 : k4 + 2] @ w4
            assert np.allclose(H, Hs, rtol=1e-10, atol=1e-10 * np.abs(Hs).max())
