"""The suite's guards against hangs: per-test limits, the CI reaper, no fork from threads."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_every_test_has_a_hang_guard(request):
    assert request.config.pluginmanager.hasplugin("timeout"), "pytest-timeout is not installed"
    assert float(request.config.getini("timeout")) == 600
    assert request.config.getini("timeout_method") == "thread"
    assert float(request.config.getini("faulthandler_timeout")) > 0


def test_the_reaper_ends_and_names_what_a_run_left_running():
    """A process of the run that left its session (as a Jupyter kernel does) is found."""
    env = {**os.environ, "SHIMMYLIB_CI_RUN": f"test-{os.getpid()}-{time.time_ns()}"}
    stray = subprocess.Popen(
        [sys.executable, "-c", "import time; time.sleep(120)"], env=env, start_new_session=True
    )
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
    try:
        out = subprocess.run(
            [sys.executable, str(ROOT / ".ci" / "reap.py"), "SIGKILL"],
            env=env, capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        assert out.returncode == 0, out.stderr
        assert stray.wait(timeout=10) == -9
        assert f"SIGKILL to {stray.pid}: " in out.stdout and "time.sleep(120)" in out.stdout
        assert other.poll() is None, "a process without the run's marker was signalled"
        assert str(other.pid) not in out.stdout
    finally:
        for p in (stray, other):
            p.kill()
            p.wait()


def test_the_reaper_refuses_to_run_without_a_marker():
    env = {k: v for k, v in os.environ.items() if k != "SHIMMYLIB_CI_RUN"}
    out = subprocess.run(
        [sys.executable, str(ROOT / ".ci" / "reap.py"), "SIGKILL"],
        env=env, capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert out.returncode == 2 and "SHIMMYLIB_CI_RUN is not set" in out.stderr


def test_the_energy_cases_fork_from_a_server_not_from_the_caller(monkeypatch):
    import multiprocessing

    from shimmylib.thesis.ch6_energy import _worker_context

    assert _worker_context().get_start_method() == "forkserver"
    # without a fork server (Windows) the workers are spawned, never forked from here
    monkeypatch.setattr(multiprocessing, "get_all_start_methods", lambda: ["spawn"])
    assert _worker_context().get_start_method() == "spawn"
