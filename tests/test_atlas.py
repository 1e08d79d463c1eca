"""Atlases of many designs (shimmylib.atlas): samplers, quantities, store, scheduling on Dask.

Model m throughout (the fastest); the distributed tests share one LocalCluster
of two single-threaded worker processes.
"""

from __future__ import annotations

import math
import os
import signal
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import shimmylib as sl
from shimmylib.atlases import prepare_worker, read_store
from shimmylib.atlases import quantities as atlas_quantities
from shimmylib.parameters import ParameterError, UnknownParameterError

QS = ["critical_speed", "modes"]
ROOT = Path(__file__).resolve().parents[1]


def _designs(n: int = 10) -> pd.DataFrame:
    return sl.latin_hypercube({"k_psi": (30e3, 50e3), "e": (0.05, 0.35)}, n, seed=3)


def _evaluations() -> int:
    return atlas_quantities.EVALUATIONS["count"]


def _same(a: pd.DataFrame, b: pd.DataFrame) -> None:
    """Equal in every column but the timings, exactly."""
    pd.testing.assert_frame_equal(
        a.drop(columns="seconds"), b.drop(columns="seconds"), check_exact=True
    )


# ----------------------------------------------------------------------------- samplers
def test_samplers_are_seeded_and_reproducible():
    dist = {
        "k_psi": sl.Tolerance(10),
        "d_psi": {"uniform": (0.0, 10.0)},
        "F_z": sl.Normal(4000.0, 200.0, 3600.0, 4400.0),
        "sigma_mf": {"tolerance": 6, "shape": "normal"},
    }
    a = sl.monte_carlo(dist, 200, seed=7)
    pd.testing.assert_frame_equal(a, sl.monte_carlo(dist, 200, seed=7))
    assert not a.equals(sl.monte_carlo(dist, 200, seed=8))
    base = sl.load_parameters()
    assert list(a.columns) == list(dist) and len(a) == 200
    assert a.k_psi.between(0.9 * base["k_psi"], 1.1 * base["k_psi"]).all()
    assert a.d_psi.between(0.0, 10.0).all() and a.F_z.between(3600.0, 4400.0).all()
    s = a.sigma_mf / base["sigma_mf"] - 1.0
    assert s.abs().max() <= 0.06 and 0.01 < s.std() < 0.03  # three sigma = the tolerance

    lh = sl.latin_hypercube({"k_psi": (30e3, 50e3), "e": (0.0, 0.3)}, 8, seed=1)
    pd.testing.assert_frame_equal(
        lh, sl.latin_hypercube({"k_psi": (30e3, 50e3), "e": (0.0, 0.3)}, 8, seed=1)
    )
    strata = np.floor((lh.e.to_numpy() - 0.0) / 0.3 * 8).astype(int)
    assert sorted(strata) == list(range(8))  # one design in each stratum

    ff = sl.full_factorial({"k_psi": [30e3, 40e3], "e": [0.1, 0.2, 0.3]})
    assert ff.values.tolist() == [[30e3, 0.1], [30e3, 0.2], [30e3, 0.3],
                                  [40e3, 0.1], [40e3, 0.2], [40e3, 0.3]]  # fmt: skip


def test_unknown_names_raise_with_the_closest_names():
    with pytest.raises(UnknownParameterError, match="k_psi"):
        sl.monte_carlo({"k_pis": sl.Tolerance(5)}, 3, seed=0)
    with pytest.raises(UnknownParameterError, match="k_psi"):
        sl.atlas(pd.DataFrame({"k_pis": [1.0]}), QS, model="m", client="serial", progress=False)
    with pytest.raises(ValueError, match="critical_speed"):
        sl.atlas(_designs(1), ["critical_sped"], model="m", client="serial", progress=False)
    with pytest.raises(ValueError, match="not understood"):
        sl.monte_carlo({"k_psi": {"triangle": 3}}, 3, seed=0)


# ----------------------------------------------------------------------------- serial runs
def test_a_bad_design_gets_its_error_and_the_others_complete():
    d = _designs(4)
    d.loc[1, "k_psi"] = -1.0
    d.loc[2, "e"] = float("nan")
    r = sl.atlas(d, QS, model="m", client="serial", progress=False)
    assert r.status[1].startswith("ParameterError: k_psi = -1: a stiffness must be positive")
    assert r.status[2].startswith("ParameterError: e = nan")
    assert (r.status[[0, 3]] == "ok").all()
    assert r.critical_speed[[0, 3]].notna().all() and r.critical_speed[[1, 2]].isna().all()
    assert r.attrs["atlas"]["failed"] == 2 and r.attrs["atlas"]["computed"] == 4
    with pytest.raises(ParameterError):  # the same error as the parameter set gives
        sl.load_parameters().replace(k_psi=-1.0)


def test_rows_follow_the_designs_order_and_index():
    d = _designs(3)
    d = pd.concat([d, d.iloc[[0]]]).iloc[[2, 0, 3, 1]]  # a repeated design, shuffled
    d.index = ["c", "a", "a2", "b"]
    n0 = _evaluations()
    r = sl.atlas(d, QS, model="m", client="serial", progress=False)
    assert _evaluations() - n0 == 3  # the repeated design is computed once
    assert list(r.index) == ["c", "a", "a2", "b"]
    pd.testing.assert_frame_equal(r[list(d.columns)], d)
    row = r.drop(columns="seconds")
    pd.testing.assert_series_equal(row.loc["a"], row.loc["a2"], check_names=False)
    one = sl.atlas(d.loc[["b"]], QS, model="m", client="serial", progress=False)
    _same(one, r.loc[["b"]])


def test_interrupted_atlas_resumes_from_the_store(tmp_path):
    d = _designs(6)
    store = tmp_path / "store"

    class Stop(Exception):
        pass

    def stop_after_two(p):
        if p.batches == 2:
            raise Stop

    n0 = _evaluations()
    with pytest.raises(Stop):
        sl.atlas(d, QS, model="m", client="serial", store=store, progress=stop_after_two,
                 batch_size=2)  # fmt: skip
    assert _evaluations() - n0 == 4 and len(read_store(store)) == 4
    seen = []
    r = sl.atlas(d, QS, model="m", client="serial", store=store, progress=seen.append,
                 batch_size=2)  # fmt: skip
    assert _evaluations() - n0 == 6  # the two designs not stored, nothing else
    assert r.attrs["atlas"]["from_store"] == 4 and r.attrs["atlas"]["computed"] == 2
    assert seen[-1].done == 6 and seen[-1].remaining == 0 and seen[-1].failed == 0
    assert len(read_store(store)) == 6
    _same(r, sl.atlas(d, QS, model="m", client="serial", progress=False))
    # other quantities or settings are other keys: nothing of the store is reused
    n1 = _evaluations()
    sl.atlas(d.iloc[:1], ["modes"], model="m", client="serial", store=store, progress=False)
    assert _evaluations() - n1 == 1


def test_quantities_agree_with_the_gear_study():
    gear = sl.load_gear(ROOT / "data" / "gears" / "thesis.toml")
    st = sl.study(gear, tyre_models=("m",), parts=["modes", "critical_speed", "margins"])["m"]
    r = sl.atlas(
        pd.DataFrame({"e": [gear.params["e"]]}),
        ["critical_speed", "hopf_trails", "modes"],
        model="m", base=gear.params, client="serial", progress=False, zeta7=gear.zeta7,
        ranges={"e": gear.ranges["e"], "V": gear.ranges["V"]},
    ).iloc[0]  # fmt: skip
    assert r.status == "ok"
    assert r.critical_speed == st["critical_speed"].result["V"]
    pts = st["margins"].result["points"]
    hopf_e = sorted(pts[(pts.parameter == "e") & (pts.kind == "H")]["value"])
    assert (r.hopf_trail_lower, r.hopf_trail_upper) == (hopf_e[0], hopf_e[-1])
    modes = st["modes"].result
    least = modes.loc[modes.damping_ratio.idxmin()]
    assert r.mode_damping_ratio == least.damping_ratio
    assert r.mode_frequency == least.frequency_Hz
    assert bool(r.stable) == bool(modes.stable.all()) == (r.mode_damping_ratio > 0)


def test_cycle_amplitude_and_bistability_of_one_design():
    d = pd.DataFrame({"e": [0.25]})  # inside the unstable interval of model m at 100 km/h
    r = sl.atlas(d, ["cycle_amplitude", "bistable"], model="m", client="serial",
                 progress=False).iloc[0]  # fmt: skip
    assert r.status == "ok" and 0.01 < r.cycle_amplitude < 1.0
    assert not r.bistable and math.isnan(r.fold_trail)  # model m: a supercritical branch
    # the simulated yaw motion settles on the cycle
    model = sl.trailing_wheel("m", params=sl.load_parameters().replace(e=0.25))
    x0 = np.zeros(len(model.states))
    x0[model.states.index("psi")] = r.cycle_amplitude
    sim = sl.simulate(model, 2.0, x0=x0, method="DOP853", rtol=1e-9,
                      t_eval=np.linspace(1.5, 2.0, 2001))  # fmt: skip
    psi = sim.x[model.states.index("psi")]
    assert np.max(np.abs(psi)) == pytest.approx(r.cycle_amplitude, rel=5e-3)
    # a stable design has no cycle to settle on, and none is computed
    stable = sl.atlas(pd.DataFrame({"e": [0.0]}), ["cycle_amplitude", "modes"], model="m",
                      client="serial", progress=False).iloc[0]  # fmt: skip
    assert stable.stable and stable.cycle_amplitude == 0.0


# ----------------------------------------------------------------------------- on Dask
@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    import dask
    from distributed.utils import get_mp_context

    # workers fork from a server that has imported shimmylib once: a quick start, and a
    # quick restart of the worker that a test kills
    with dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}):
        get_mp_context().set_forkserver_preload(
            [
                "distributed",
                "shimmylib.atlases.run",
                "shimmylib.models",
                "shimmylib.analysis.studies",
            ]
        )
        cluster = distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        )
        c = distributed.Client(cluster)
        c.run(prepare_worker, "m")  # build the model up front
        yield c
        c.close()
        cluster.close()


@pytest.fixture(scope="module")
def serial():
    return sl.atlas(_designs(), QS, model="m", client="serial", progress=False)


def test_distributed_run_equals_the_serial_run(client, serial):
    r = sl.atlas(_designs(), QS, model="m", client=client, progress=False)
    _same(r, serial)
    assert r.attrs["atlas"]["computed"] == len(serial) and (r.status == "ok").all()


def test_a_killed_worker_loses_no_design_and_repeats_none(client, serial, tmp_path):
    store = tmp_path / "store"
    killed = []

    def kill_one(p):
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    r = sl.atlas(_designs(), QS, model="m", client=client, store=store, progress=kill_one,
                 batch_size=1)  # fmt: skip
    assert killed, "no worker was busy when the first batch came back"
    _same(r, serial)
    rows = pd.concat([pd.read_parquet(p) for p in sorted(store.glob("*.parquet"))])
    assert len(rows) == len(serial) and rows.key.is_unique
    assert set(rows.key) == set(read_store(store).index)
