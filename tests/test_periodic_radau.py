"""Radau IIA collocation of the forced periodic response (chapter 6 energy polar plots).

Independent truths: the analytic energy of a linear string tyre (eqs 3.7-3.8),
the order of the method under step refinement, the Fourier collocation, a
plain simulation run to the periodic steady state, and the Floquet
multipliers of a linear tyre (exp(lambda T)).
"""

from __future__ import annotations

import numpy as np
import pytest

import shimmylib as sl
from shimmylib.energy import shimmy_energy, zero_energy_boundary
from shimmylib.models import tyre_only
from shimmylib.periodic.fourier import solve_periodic_batch
from shimmylib.periodic.radau import (
    RADAU_A,
    RADAU_B,
    RADAU_C,
    eta_tangent,
    refine_steps,
    solve_periodic_radau,
)
from shimmylib.tyres.linear_tyre_only import string_tyre_only

DEG = np.pi / 180
P50 = sl.load_parameters().replace(V=sl.units.from_kmh(50.0))


@pytest.fixture(scope="module")
def mct():
    return tyre_only("mct", P50)


def test_radau_coefficients_are_the_order_5_method():
    # simplifying conditions B(5) and C(3): sum b c^(k-1) = 1/k, sum_j a_ij c_j^(k-1) = c_i^k/k
    for k in range(1, 6):
        assert RADAU_B @ RADAU_C ** (k - 1) == pytest.approx(1.0 / k, abs=1e-15)
    for k in range(1, 4):
        np.testing.assert_allclose(RADAU_A @ RADAU_C ** (k - 1), RADAU_C**k / k, atol=1e-15)


def test_linear_tyre_energy_converges_with_order_five_to_the_analytic_value():
    m = string_tyre_only("kluiters", P50)
    lam, A, eta, xi = 40 * P50["a"], 1 * DEG, 0.3, 2.0
    exact = float(shimmy_energy("kluiters", lam, A, eta, xi, P50)["W"])
    om = 2 * np.pi * P50["V"] / lam
    err = [
        abs(solve_periodic_radau(m, m.params, om, A, eta, xi, n_steps=N).W[0] - exact)
        for N in (8, 16, 32)
    ]
    order = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    assert np.all(order > 4.5), order
    assert err[-1] < 1e-6 * abs(exact)


def test_radau_equals_fourier_collocation_for_mct_at_one_degree(mct):
    xi = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    om = np.full(xi.size, 2 * np.pi * 10.0)
    r = solve_periodic_radau(mct, mct.params, om, 1 * DEG, 0.3, xi, n_steps=128)
    b = solve_periodic_batch(mct, mct.params, om, np.full(xi.size, DEG), np.full(xi.size, 0.3), xi)
    assert r.converged.all() and b.converged.all()
    W_f = np.sum(b.work(), axis=0)
    np.testing.assert_allclose(r.W, W_f, rtol=0, atol=1e-9 * np.abs(W_f).max())


def test_saturated_orbit_is_an_orbit_of_a_plain_simulation(mct):
    """From the collocated state at t = 0, solve_ivp returns to it after one period.

    Slip up to about 6 deg, past the linear range but below the slip where
    mct's frozen contact-patch mode turns unstable (about 7 deg). Simulating
    from rest to the steady state would take minutes: the 10 g contact patch
    rings near 1.7 kHz; the multiplier check covers attraction.
    """
    from scipy.integrate import solve_ivp

    from shimmylib.periodic.fourier import wheel_input

    om, A, eta, xi = 2 * np.pi * 10.0, 4 * DEG, 0.1, 1.0
    r = solve_periodic_radau(mct, mct.params, om, A, eta, xi, n_steps=128, multipliers=True)
    assert r.converged[0] and r.multiplier[0] < 1.0
    x0 = r.x_grid()[0, :, 0]

    def u_of(t):
        one = np.ones(1)
        return wheel_input(np.atleast_1d(om * t), om * one, A * one, eta * one, xi * one)[:, 0, :]

    def f(t, x):
        return mct.rhs(x[:, None], u_of(t))[:, 0]

    def jac(t, x):
        return mct.rhs_jacobian(x[:, None], u_of(t))[:, :, 0]

    T = 2 * np.pi / om
    t = np.linspace(0.0, T, 4001)
    sol = solve_ivp(f, (0.0, T), x0, method="Radau", jac=jac, rtol=1e-10, atol=1e-13, t_eval=t)
    assert sol.success
    scale = np.abs(r.X[0]).max(axis=(0, 1))
    np.testing.assert_allclose(sol.y[:, -1] / scale, x0 / scale, atol=1e-5)
    from scipy.integrate import simpson

    Fy, Mz = mct.forces(sol.y, u_of(t))
    u = u_of(t)
    W_sim = simpson(Fy * u[1], x=t) + simpson(Mz * u[4], x=t)
    assert W_sim == pytest.approx(r.W[0], rel=1e-5)


def test_floquet_multipliers_of_a_linear_tyre_are_exp_lambda_T():
    m = string_tyre_only("kluiters", P50)
    om = 2 * np.pi * 5.0
    r = solve_periodic_radau(m, m.params, om, DEG, 0.2, 0.5, n_steps=64, multipliers=True)
    f0 = np.asarray(m.rhs(np.zeros(len(m.states)), np.zeros(6), m.params), dtype=float)
    # Jacobian of the linear rhs by columns
    n = len(m.states)
    A = np.column_stack(
        [np.asarray(m.rhs(np.eye(n)[j], np.zeros(6), m.params), dtype=float) - f0 for j in range(n)]
    )
    want = np.abs(np.exp(np.linalg.eigvals(A) * 2 * np.pi / om)).max()
    assert r.multiplier[0] == pytest.approx(want, rel=1e-6)


def test_refined_warm_start_converges_faster_to_the_same_orbit(mct):
    args = (mct, mct.params, 2 * np.pi * 5.0, 8 * DEG, 0.5, 1.0)
    coarse = solve_periodic_radau(*args, n_steps=32)
    warm = solve_periodic_radau(*args, n_steps=64, X0=refine_steps(coarse.X))
    cold = solve_periodic_radau(*args, n_steps=64)
    assert warm.converged[0] and cold.converged[0]
    assert warm.iterations[0] < cold.iterations[0]
    assert warm.W[0] == pytest.approx(cold.W[0], rel=1e-10)


def test_failures_are_reported_not_raised(mct):
    r = solve_periodic_radau(mct, mct.params, 2 * np.pi * 5.0, 8 * DEG, 0.5, 1.0,
                             n_steps=32, max_iter=1, homotopy=())  # fmt: skip
    assert not r.converged[0] and np.isnan(r.W[0])
    assert "did not converge" in r.message[0]


def test_delayed_output_models_are_refused():
    with pytest.raises(ValueError, match="delayed"):
        solve_periodic_radau(string_tyre_only("von_schlippe", P50), P50, 30.0, DEG, 0.1, 0.0)


def test_mct_boundary_roots_have_zero_energy_by_the_fourier_solver(mct):
    xi = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    b = zero_energy_boundary(mct, P50["V"] / 5.0, DEG, xi, eta_max=1.5, w_rtol=1e-6)
    assert b.solver == "radau" and b.failures == 0
    assert np.all(np.isfinite(b.eta[:, 0]))  # the origin lies inside at 5 Hz, 50 km/h
    e = b.eta[:, 0]
    W = shimmy_energy(mct, P50["V"] / 5.0, DEG, e, xi)["W"]
    scale = np.abs(shimmy_energy(mct, P50["V"] / 5.0, DEG, 0.5 * e, xi)["W"]).max()
    np.testing.assert_allclose(W, 0.0, atol=1e-5 * scale)


def test_eta_tangent_is_the_derivative_of_the_orbit_and_of_W(mct):
    om, A, xi = 2 * np.pi * 10.0, 4 * DEG, np.array([0.5, 2.5])
    kw = dict(n_steps=32, tol=1e-12)
    base = solve_periodic_radau(mct, mct.params, om, A, 0.1, xi, **kw)
    T, dW = eta_tangent(mct, mct.params, om, A, 0.1, xi, base.X)
    assert T.shape == base.X.shape
    d = 1e-4
    up = solve_periodic_radau(mct, mct.params, om, A, 0.1 + d, xi, X0=base.X, **kw)
    dn = solve_periodic_radau(mct, mct.params, om, A, 0.1 - d, xi, X0=base.X, **kw)
    fd = (up.X - dn.X) / (2 * d)
    scale = np.abs(fd).max(axis=(1, 2), keepdims=True)
    np.testing.assert_allclose(T / scale, fd / scale, atol=1e-5)
    np.testing.assert_allclose(dW, (up.W - dn.W) / (2 * d), rtol=1e-5)
