"""The time simulation helper: exact Jacobian, named events and outputs, clear failures."""

from __future__ import annotations

import numpy as np
import pytest

from shimmylib.analysis.simulate import SimulationError, simulate
from shimmylib.models import trailing_wheel, tyre_only


def test_stable_run_completes_with_named_outputs_and_events():
    sys_ = trailing_wheel("mc")
    p = dict(sys_.params, e=0.6)  # e > sigma: stable (Sec. 5.1)
    x0 = sys_.equilibrium.copy()
    x0[0] = np.radians(1.0)
    res = simulate(
        sys_, (0.0, 0.3), x0=x0, params=p, events={"psi_zero": lambda t, x: x[0]},
        t_eval=np.linspace(0, 0.3, 301), rtol=1e-6, atol=1e-9,
    )  # fmt: skip
    assert res.completed and res.t_reached == pytest.approx(0.3)
    assert res["psi_deg"][0] == pytest.approx(1.0)
    assert len(res.events["psi_zero"]) >= 1
    assert set(res.to_frame().columns) >= {"psi", "Fy", "Mz", "alpha"}
    assert abs(res["psi_deg"][-1]) < 0.5


def test_a_run_that_blows_up_reports_the_time_it_reached():
    sys_ = trailing_wheel("m")
    p = dict(sys_.params, d_psi=-200.0, zeta_s=0.0)  # negative yaw damping: grows for ever
    x0 = sys_.equilibrium.copy()
    x0[0] = 1e-3
    with pytest.raises(SimulationError, match=r"blew up.*t = "):
        simulate(sys_, 5.0, x0=x0, params=p, blowup=10.0, rtol=1e-6)
    res = simulate(sys_, 5.0, x0=x0, params=p, blowup=10.0, check=False, rtol=1e-6)
    assert not res.completed and res.t_reached < 5.0 and "blew up" in res.message


def test_terminal_event_stops_without_error():
    sys_ = trailing_wheel("mc")
    x0 = sys_.equilibrium.copy()
    x0[0] = np.radians(1.0)
    res = simulate(
        sys_, 1.0, x0=x0, events={"psi_zero": (lambda t, x: x[0], True, -1.0)}, rtol=1e-6
    )
    assert not res.completed and res.t_reached < 1.0 and "psi_zero" in res.message


def test_tyre_only_needs_an_input():
    with pytest.raises(ValueError, match="u\\(t\\)"):
        simulate(tyre_only("m"), 0.1, x0=np.zeros(1))


def test_bad_initial_state_is_refused():
    with pytest.raises(ValueError, match="x0 must have"):
        simulate(trailing_wheel("m"), 0.1, x0=np.zeros(2))


def test_a_batch_of_initial_states_matches_single_runs():
    sys_ = trailing_wheel("m")
    x0 = np.zeros((len(sys_.states), 2))
    x0[0] = np.radians([0.5, 2.0])
    t = np.linspace(0.0, 0.5, 51)
    runs = simulate(sys_, 0.5, x0=x0, t_eval=t, rtol=1e-9, atol=1e-12)
    for j, run in enumerate(runs):
        one = simulate(sys_, 0.5, x0=x0[:, j], t_eval=t, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(run.x, one.x, atol=1e-7)
        assert run.completed and "psi_deg" in run.outputs


def test_period_orbit_cuts_one_period_between_upward_crossings():
    sys_ = trailing_wheel("m")
    x0 = sys_.equilibrium.copy()
    x0[0] = np.radians(1.0)
    res = simulate(sys_, 1.0, x0=x0, t_eval=np.linspace(0, 1.0, 2001), rtol=1e-8)
    t, X = res.period_orbit()
    assert X.shape == (t.size, len(sys_.states)) and t[0] == 0.0
    assert X[0, 0] < 0 <= X[1, 0] and X[-1, 0] < 0  # from one upward crossing to the next


def test_progress_is_reported_and_a_time_limit_stops_cleanly():
    import time

    sys_ = trailing_wheel("m")
    x0 = sys_.equilibrium.copy()
    x0[0] = np.radians(1.0)
    seen = []
    res = simulate(sys_, 0.2, x0=x0, progress=lambda t, t1: seen.append((t, t1)))
    assert res.completed and seen and seen[-1][1] == 0.2 and seen[-1][0] == pytest.approx(0.2)
    assert all(b[0] >= a[0] for a, b in zip(seen, seen[1:], strict=False))

    def slow(t, t1):
        time.sleep(0.01)

    res = simulate(sys_, 50.0, x0=x0, progress=slow, time_limit=0.3)
    assert not res.completed and "wall-time limit of 0.3 s" in res.message
    assert 0 < res.t_reached < 50.0 and res.t[-1] <= res.t_reached
    runs = simulate(sys_, 50.0, x0=np.stack([x0, 2 * x0], axis=1), progress=slow, time_limit=0.3)
    assert all(not r.completed and "wall-time limit" in r.message for r in runs)
    with pytest.raises(ValueError, match="time_limit"):
        simulate(sys_, 1.0, x0=x0, time_limit=0.0)
