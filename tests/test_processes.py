"""Default worker processes: one per CPU this process may use, or $SHIMMYLIB_WORKERS."""

from __future__ import annotations

import os

import pytest

from shimmylib import processes
from shimmylib.processes import available_cpus, default_workers


def test_one_per_available_cpu_capped(monkeypatch):
    monkeypatch.delenv("SHIMMYLIB_WORKERS", raising=False)
    if hasattr(os, "sched_getaffinity"):
        assert available_cpus() == len(os.sched_getaffinity(0))
    monkeypatch.setattr(processes, "available_cpus", lambda: 6)
    assert default_workers() == 6
    assert default_workers(cap=4) == 4
    monkeypatch.setattr(processes, "available_cpus", lambda: 1)
    assert default_workers(cap=4) == 1


def test_the_environment_gives_the_count(monkeypatch):
    monkeypatch.setattr(processes, "available_cpus", lambda: 8)
    monkeypatch.setenv("SHIMMYLIB_WORKERS", "1")
    assert default_workers(cap=4) == 1
    monkeypatch.setenv("SHIMMYLIB_WORKERS", " 6 ")  # not capped: the runner knows best
    assert default_workers(cap=4) == 6
    monkeypatch.setenv("SHIMMYLIB_WORKERS", "")
    assert default_workers(cap=4) == 4


@pytest.mark.parametrize("value", ["0", "-2", "two", "1.5"])
def test_a_bad_count_is_refused_by_name(monkeypatch, value):
    monkeypatch.setenv("SHIMMYLIB_WORKERS", value)
    with pytest.raises(ValueError, match=rf"SHIMMYLIB_WORKERS = '{value}'.*at least 1"):
        default_workers()


def test_the_energy_cases_take_the_default(monkeypatch):
    """With SHIMMYLIB_WORKERS=1 the cases run in this process: no pool is started."""
    from shimmylib.thesis import ch6_energy

    def no_pool(*args, **kwargs):
        raise AssertionError("a process pool was started")

    monkeypatch.setattr(ch6_energy, "ProcessPoolExecutor", no_pool)
    monkeypatch.setenv("SHIMMYLIB_WORKERS", "1")
    kw = dict(tyres=("mct",), frequencies=(20.0,), speeds_kmh=(50.0,), n_rays=8, n_eta=3)
    cases = ch6_energy.energy_polar_cases(amplitudes_deg=(1.0, 2.0), **kw)
    assert [c.label for c in cases] == ["mct: 1; 50", "mct: 2; 50"]
    monkeypatch.setenv("SHIMMYLIB_WORKERS", "2")
    with pytest.raises(AssertionError, match="process pool"):
        ch6_energy.energy_polar_cases(amplitudes_deg=(1.0, 2.0), **kw)
