"""The book's tooling: notebooks stored stripped, failures fail, HTML stays offline."""

import re
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from booktools.execute import (
    LostCellWarning,
    NotebookFailed,
    execute_notebook,
    is_stripped,
    strip_notebook,
)
from booktools.offline import external_loads

ROOT = Path(__file__).resolve().parent.parent
BOOK_NOTEBOOKS = sorted(p for p in (ROOT / "book").rglob("*.ipynb") if "_build" not in p.parts)


def _notebook(path, *sources):
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("# A test")] + [
        nbformat.v4.new_code_cell(s) for s in sources
    ]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, path)
    return path


def test_book_has_notebooks():
    assert BOOK_NOTEBOOKS, "no notebooks found under book/"


@pytest.mark.parametrize("path", BOOK_NOTEBOOKS, ids=lambda p: str(p.relative_to(ROOT)))
def test_notebooks_are_stored_stripped(path):
    problems = is_stripped(path)
    assert not problems, f"{path}: {problems}; run python -m booktools.execute strip {path}"


def test_strip_removes_outputs(tmp_path):
    nb_path = _notebook(tmp_path / "a.ipynb", "1 + 1")
    execute_notebook(nb_path, out=nb_path)
    assert is_stripped(nb_path)
    assert strip_notebook(nb_path)
    assert not is_stripped(nb_path)
    assert not strip_notebook(nb_path)


def test_failing_cell_raises(tmp_path):
    nb_path = _notebook(tmp_path / "bad.ipynb", "x = 1", "raise RuntimeError('deliberate')")
    with pytest.raises(NotebookFailed, match="deliberate"):
        execute_notebook(nb_path)


def test_failing_notebook_fails_the_suite(tmp_path):
    """The notebook test run exits non-zero when one notebook's cell raises."""
    _notebook(tmp_path / "good.ipynb", "print('fine')")
    _notebook(tmp_path / "bad.ipynb", "1 / 0")
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-p",
            "no:cacheprovider",
            str(ROOT / "book_tests" / "test_notebooks.py"),
            "--book-dir",
            str(tmp_path),
            "-q",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert run.returncode == 1, run.stdout + run.stderr
    assert "1 failed, 1 passed" in run.stdout
    assert "ZeroDivisionError" in run.stdout


@pytest.mark.parametrize(
    "html, n",
    [
        ('<script src="https://cdn.example.org/x.js"></script>', 1),
        ('<script src="//cdn.example.org/x.js"></script>', 1),
        ('<link rel="stylesheet" href="https://fonts.example.org/a.css">', 1),
        ("<style>@font-face { src: url(https://f.example.org/a.woff2) }</style>", 1),
        ('<script>const U = "https://unpkg.com/thebe/lib/index.js";</script>', 1),
        ('<script src="_static/require.js"></script>', 0),
        ('<a href="https://example.org">a plain link is not a load</a>', 0),
        ('<link rel="stylesheet" href="../_static/a.css">', 0),
    ],
)
def test_external_load_detector(html, n):
    assert len(external_loads(html)) == n


def test_a_cell_timeout_fails_at_once_without_a_retry(tmp_path, capsys):
    """A slow cell fails, once, and the failure shows the kernel inside the cell."""
    nb_path = _notebook(tmp_path / "slow.ipynb", "import time; time.sleep(30)")
    t0 = time.perf_counter()
    with pytest.raises(NotebookFailed, match="timed out after 2 s") as failed:
        execute_notebook(nb_path, timeout=2)
    assert time.perf_counter() - t0 < 25  # one attempt, not two
    assert "again" not in capsys.readouterr().out
    message = str(failed.value)
    assert "kernel state at the timeout: inside the cell's code" in message
    main_stack = message.split("Current thread", 1)[1]
    assert "in run_code" in main_stack and "in <module>" in main_stack


# The first cell makes the kernel drop the next execute request once (without a
# reply), the way a lost message looks from the client: the kernel sits idle.
_DROP_NEXT_REQUEST = """
import os
if not os.path.exists({marker!r}) or {always}:
    open({marker!r}, "w").close()
    _k = get_ipython().kernel
    _handler = _k.shell_handlers["execute_request"]
    def _drop_once(*args, **kwargs):
        _k.shell_handlers["execute_request"] = _handler
    _k.shell_handlers["execute_request"] = _drop_once
"""


def test_a_lost_request_is_reported_and_run_again_once(tmp_path, capsys):
    marker = tmp_path / "dropped-once"
    src = _DROP_NEXT_REQUEST.format(marker=str(marker), always=False)
    nb_path = _notebook(tmp_path / "lost.ipynb", src, "print('second cell')")
    with pytest.warns(LostCellWarning, match="lost.ipynb: a cell was lost with the kernel idle"):
        execute_notebook(nb_path, out=nb_path, timeout=3)
    out = capsys.readouterr().out
    assert "idle, not running any cell (the request or its reply was lost)" in out
    assert "lost.ipynb: executed again in a fresh kernel (run 2)" in out
    executed = nbformat.read(nb_path, as_version=4)
    assert executed.cells[2].outputs[0]["text"] == "second cell\n"


def test_a_request_lost_twice_fails(tmp_path):
    src = _DROP_NEXT_REQUEST.format(marker=str(tmp_path / "m"), always=True)
    nb_path = _notebook(tmp_path / "lost.ipynb", src, "print('second cell')")
    with (
        pytest.raises(NotebookFailed, match="twice: the second run too"),
        pytest.warns(LostCellWarning),
    ):
        execute_notebook(nb_path, timeout=3)


def test_the_runner_reports_the_slowest_cell(tmp_path, capsys):
    nb_path = _notebook(tmp_path / "two.ipynb", "import time; time.sleep(0.3)")
    execute_notebook(nb_path, timeout=60)
    out = capsys.readouterr().out  # cell 0 is the markdown title: the code cell is 1
    assert re.search(r"two\.ipynb: slowest cell 1, \d\.\d s of the 60 s allowed", out), out


class _LostWakeUpChannel:
    """A shell channel whose poll misses the wake-up of a message that arrives at
    ``arrive`` s: like pyzmq's asyncio poll, it only finds the message when its
    timeout fires (the final non-blocking poll), or at once if polled after."""

    def __init__(self, arrive: float):
        self.t0 = time.monotonic()
        self.arrive = arrive

    async def get_msg(self, timeout=None):
        import asyncio
        from queue import Empty

        start = time.monotonic() - self.t0
        if start >= self.arrive:
            return self._reply()
        if timeout is None:
            await asyncio.sleep(3600)
        await asyncio.sleep(timeout)
        if time.monotonic() - self.t0 >= self.arrive:
            return self._reply()
        raise Empty

    def _reply(self):
        from datetime import UTC, datetime, timedelta

        sent = datetime.now(UTC) - timedelta(seconds=time.monotonic() - self.t0 - self.arrive)
        return {"msg": "reply", "header": {"date": sent}}


def test_a_lost_wake_up_costs_one_poll_slice_and_is_counted():
    import asyncio

    from booktools import execute

    ch = _LostWakeUpChannel(arrive=0.3)
    missed: list[float] = []
    execute._sliced(ch, missed)
    t0 = time.monotonic()
    msg = asyncio.run(ch.get_msg(timeout=60))
    waited = time.monotonic() - t0
    assert msg["msg"] == "reply"
    # found at the end of the first slice, not at the 60 s timeout
    assert execute.POLL_SLICE <= waited < execute.POLL_SLICE + 0.5
    assert len(missed) == 1 and 0.6 < missed[0] < 1.2  # sent 0.3 s into the slice


def test_sliced_polls_still_time_out():
    import asyncio
    from queue import Empty

    from booktools import execute

    ch = _LostWakeUpChannel(arrive=1e9)
    execute._sliced(ch, [])
    t0 = time.monotonic()
    with pytest.raises(Empty):
        asyncio.run(ch.get_msg(timeout=1.5))
    assert 1.5 <= time.monotonic() - t0 < 2.5
