"""simulate(method="CVODE"): SUNDIALS' BDF against solve_ivp's Radau, and how runs end."""

import time

import numpy as np
import pytest

import shimmylib as sl
from shimmylib.analysis.simulate import SimulationError


@pytest.fixture(scope="module")
def mct():
    # Fig. 5.13's model: at large slip a lightly damped contact-patch mode near 1.8 kHz
    return sl.trailing_wheel("mct").replace(F_z=5000.0, zeta_s=0.02, e=0.1855)


def _x0(model, *psi0_deg):
    X0 = np.zeros((len(model.states), len(psi0_deg)))
    X0[model.states.index("psi")] = np.radians(psi0_deg)
    return X0[:, 0] if len(psi0_deg) == 1 else X0


def test_cvode_agrees_with_radau_on_the_stiff_contact_patch(mct):
    t = np.linspace(0.0, 0.1, 201)
    x0 = _x0(mct, 5.6)
    ref = sl.simulate(mct, 0.1, x0=x0, t_eval=t, rtol=1e-9, atol=1e-11)
    run = sl.simulate(mct, 0.1, x0=x0, t_eval=t, rtol=1e-8, atol=1e-10, method="CVODE")
    assert run.completed and run.t_reached == 0.1
    np.testing.assert_array_equal(run.t, t)
    scale = np.abs(ref.x).max(axis=1, keepdims=True)
    assert np.max(np.abs(run.x - ref.x) / scale) < 1e-5  # measured 3.8e-6
    # and the error shrinks with the tolerance (CVODE converges to the same solution)
    loose = sl.simulate(mct, 0.1, x0=x0, t_eval=t, rtol=1e-5, atol=1e-7, method="CVODE")
    assert np.max(np.abs(loose.x - ref.x) / scale) > np.max(np.abs(run.x - ref.x) / scale)


def test_a_batch_is_its_runs_one_by_one(mct):
    t = np.linspace(0.0, 0.3, 301)
    both = sl.simulate(mct, 0.3, x0=_x0(mct, 5.6, 2.2), t_eval=t, rtol=1e-9, atol=1e-11,
                       method="CVODE")  # fmt: skip
    for psi0, run in zip((5.6, 2.2), both, strict=True):
        one = sl.simulate(mct, 0.3, x0=_x0(mct, psi0), t_eval=t, rtol=1e-9, atol=1e-11,
                          method="CVODE")  # fmt: skip
        scale = np.abs(one.x).max(axis=1, keepdims=True)
        assert np.max(np.abs(run.x - one.x) / scale) < 1e-6


@pytest.mark.parametrize("runs", [1, 3])
def test_the_in_place_right_hand_side_is_f(mct, runs):
    n = len(mct.states)
    rng = np.random.default_rng(2)
    y = 0.05 * rng.standard_normal(n * runs)
    out = np.empty_like(y)
    mct.ivp_into(runs=runs)(0.0, y, out)
    f = mct.f_batch(y.reshape(n, runs, order="F")).ravel(order="F")
    np.testing.assert_allclose(out, f, rtol=1e-13, atol=1e-13 * np.abs(out).max())


def test_a_run_that_blows_up_says_so():
    # model m with negative trail: straight running unstable, the yaw angle grows
    m = sl.trailing_wheel("m").replace(e=-0.05)
    t = np.linspace(0.0, 5.0, 501)
    # one call into SUNDIALS, output by output, step by step
    for kw in ({"t_eval": t}, {"t_eval": t, "progress": lambda t, t1: None}, {}):
        with pytest.raises(SimulationError, match="the run blew up: a state exceeded 0.5"):
            sl.simulate(m, 5.0, x0=[0.01, 0.0, 0.0], blowup=0.5, method="CVODE", **kw)
        run = sl.simulate(m, 5.0, x0=[0.01, 0.0, 0.0], blowup=0.5, method="CVODE",
                          check=False, **kw)  # fmt: skip
        assert not run.completed and run.t_reached < 5.0
        if "t_eval" in kw:  # the output times only, as solve_ivp gives them
            assert np.all(np.isin(run.t, t)) and run.t[-1] < run.t_reached
            assert np.max(np.abs(run.x[:, -1])) < 0.5
        else:  # every step, the last one on the stop
            assert np.max(np.abs(run.x[:, -1])) == pytest.approx(0.5, rel=1e-6)


class _GoesNan:
    """A one-state model whose right-hand side turns nan at t = 0.5 s."""

    states = ["x"]
    params: dict = {}

    def ivp_functions(self, p=None, u=None):
        def fun(t, x):
            return np.array([np.nan if t > 0.5 else -x[0]])

        return fun, lambda t, x: np.array([[-1.0]])

    def outputs(self, x, p):
        return {}


@pytest.mark.timeout(120)
def test_a_run_that_stalls_on_nan_ends_and_says_so():
    t = np.linspace(0.0, 1.0, 11)
    for kw in ({}, {"t_eval": [0.0, 1.0]}, {"t_eval": t}, {"t_eval": t, "time_limit": 60}):
        run = sl.simulate(_GoesNan(), 1.0, x0=[1.0], method="CVODE", check=False, **kw)
        assert not run.completed and 0.4 < run.t_reached <= 1.0
        assert "failed" in run.message or "non-finite" in run.message, run.message
        assert np.all(np.isfinite(run.x)) and np.all(run.t <= 0.5 + 1e-9)


def test_t_eval_outside_the_span_is_refused(mct):
    with pytest.raises(ValueError, match="t_eval must hold times within t_span"):
        sl.simulate(mct, 0.1, x0=_x0(mct, 5.6), t_eval=[0.0, 0.2], method="CVODE")


def test_progress_and_the_wall_time_limit(mct):
    seen = []
    t = np.linspace(0.0, 0.2, 201)
    run = sl.simulate(mct, 0.2, x0=_x0(mct, 5.6), t_eval=t, method="CVODE",
                      progress=lambda t, t1: seen.append((t, t1)))  # fmt: skip
    assert run.completed and len(seen) >= 200 and seen[-1] == (0.2, 0.2)
    assert all(a[0] <= b[0] for a, b in zip(seen, seen[1:], strict=False))
    t0 = time.perf_counter()
    run = sl.simulate(mct, 60.0, x0=_x0(mct, 5.6), t_eval=np.linspace(0, 60, 6001),
                      method="CVODE", time_limit=0.5)  # fmt: skip
    assert time.perf_counter() - t0 < 10
    assert not run.completed and 0 < run.t_reached < 60
    assert run.message.startswith("stopped at the wall-time limit of 0.5 s")
    assert run.t[-1] <= run.t_reached


def test_steps_as_outputs_without_t_eval(mct):
    run = sl.simulate(mct, 0.05, x0=_x0(mct, 5.6), method="CVODE")
    assert run.completed and run.t[0] == 0.0 and run.t[-1] == 0.05
    assert np.all(np.diff(run.t) > 0) and run.t.size > 20


def test_what_cvode_does_not_take_is_refused(mct):
    x0 = _x0(mct, 5.6)
    with pytest.raises(ValueError, match="method='CVODE' takes no events"):
        sl.simulate(mct, 0.1, x0=x0, method="CVODE", events={"up": lambda t, x: x[0]})
    with pytest.raises(ValueError, match="method='CVODE' has no dense output"):
        sl.simulate(mct, 0.1, x0=x0, method="CVODE", dense_output=True)


def test_a_tyre_driven_by_a_wheel_motion_agrees_with_radau():
    # the input u(t) reaches CVODE's right-hand side at the integrator's own times
    tyre = sl.tyre_only("mct")
    w = 2 * np.pi * 5.0

    def u(t):
        y, a = 0.01 * np.sin(w * t), 0.02 * np.sin(w * t)
        dy, da = 0.01 * w * np.cos(w * t), 0.02 * w * np.cos(w * t)
        return np.array([y, dy, -w * w * y, a, da, -w * w * a])

    t = np.linspace(0.0, 0.05, 51)
    x0 = np.zeros(len(tyre.states))
    ref = sl.simulate(tyre, 0.05, x0=x0, u=u, t_eval=t, rtol=1e-7, atol=1e-9)
    run = sl.simulate(tyre, 0.05, x0=x0, u=u, t_eval=t, rtol=1e-9, atol=1e-11, method="CVODE")
    assert run.completed and set(run.outputs) == set(ref.outputs)
    scale = np.abs(ref.x).max(axis=1, keepdims=True)
    assert np.max(np.abs(run.x - ref.x) / scale) < 1e-5  # measured 6.9e-7
