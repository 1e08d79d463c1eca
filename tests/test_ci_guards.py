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


def test_the_energy_cases_fork_from_a_server_where_other_threads_run(monkeypatch):
    import multiprocessing
    import threading

    from shimmylib.thesis.ch6_energy import _worker_context

    # a kernel or a test worker runs other threads: fork from a fresh server
    monkeypatch.setattr(threading, "active_count", lambda: 3)
    assert _worker_context().get_start_method() == "forkserver"
    # a plain script runs none: fork itself (an unguarded script stays unguarded)
    monkeypatch.setattr(threading, "active_count", lambda: 1)
    assert _worker_context().get_start_method() == "fork"
    # other threads and no fork server (Windows): the workers are spawned
    monkeypatch.setattr(threading, "active_count", lambda: 3)
    monkeypatch.setattr(multiprocessing, "get_all_start_methods", lambda: ["spawn"])
    assert _worker_context().get_start_method() == "spawn"


def _run_script(path: Path, body: str) -> subprocess.CompletedProcess:
    """``body``, then the energy cases of one small grid on two workers, as a script."""
    path.write_text(
        body + "from shimmylib.thesis.ch6_energy import energy_polar_cases\n"
        "cs = energy_polar_cases((20.0,), tyres=('mct',), speeds_kmh=(150.0,),\n"
        "                        amplitudes_deg=(1.0, 8.0), n_rays=8, n_eta=3, workers=2)\n"
        "print('cases', len(cs))\n"
    )
    return subprocess.run([sys.executable, str(path)], capture_output=True, text=True,
                          timeout=300, cwd=path.parent)  # fmt: skip


def test_an_unguarded_script_runs_the_energy_cases_in_parallel(tmp_path):
    """No ``if __name__ == "__main__"``: the workers must not run the script again."""
    out = _run_script(tmp_path / "polar.py", "")
    assert out.returncode == 0, out.stderr[-2000:]
    assert "cases 2" in out.stdout


def test_an_unguarded_script_with_a_thread_is_told_what_to_do(tmp_path):
    """With another thread running, the workers start afresh: say how to guard the script."""
    thread = (
        "import threading, time\n"
        "threading.Thread(target=time.sleep, args=(30,), daemon=True).start()\n"
    )
    out = _run_script(tmp_path / "polar_threaded.py", thread)
    assert out.returncode != 0
    assert "RuntimeError: a worker process of energy_polar_cases ended abruptly" in out.stderr
    assert 'if __name__ == "__main__":' in out.stderr and "workers=1" in out.stderr
