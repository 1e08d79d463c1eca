"""Execute book notebooks (saving widget state) and strip their outputs."""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import nbformat

from .hang import KernelState, kernel_arguments, kernel_state

__all__ = ["LostCellWarning", "NotebookFailed", "execute_notebook", "is_stripped", "strip_notebook"]

# s per cell: fails fast. A slow cell is a failure to look at (see execute_notebook).
# The slowest cell of the book takes about 30 s in the suite here (two pages at a
# time on two cores; the runner prints each page's slowest cell).
DEFAULT_TIMEOUT = 180

# The widget cells used to block now and then: the kernel idle, its reply already
# sent, and the client waiting on the shell socket. The wait is an asyncio poll of
# a zmq socket (pyzmq's edge-triggered file descriptor); its wake-up was lost, and
# the reply was only read when the poll's timeout fired, which ends with a
# non-blocking poll(0) that finds it: the cell then "took" exactly the cell
# timeout (seen with ipykernel 6.31 and 7.4 alike, one widget cell in some tens
# of runs). So the client waits in slices of POLL_SLICE seconds: a lost wake-up
# costs at most one slice, and each one is counted and reported.
POLL_SLICE = 1.0


class LostCellWarning(UserWarning):
    """A notebook was executed again because a cell's request or reply was lost."""


class NotebookFailed(RuntimeError):
    """A cell raised: names the notebook, the cell and the error."""


def _age(msg) -> float:
    """Seconds since the kernel stamped ``msg`` (its header date; same machine)."""
    from datetime import UTC, datetime

    date = msg.get("header", {}).get("date") if isinstance(msg, dict) else None
    if not isinstance(date, datetime):
        return float("nan")
    if date.tzinfo is None:
        date = date.replace(tzinfo=UTC)
    return (datetime.now(UTC) - date).total_seconds()


def _sliced(channel, missed: list[float]) -> None:
    """Make ``channel.get_msg`` wait in slices of POLL_SLICE (see above).

    A message returned by a slice that ran to its end, and sent by the kernel
    more than half a slice before, was there before the poll noticed it: its age
    is appended to ``missed``.
    """
    from queue import Empty

    wait = channel.get_msg

    async def get_msg(timeout: float | None = None):
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            left = POLL_SLICE if deadline is None else min(POLL_SLICE, deadline - time.monotonic())
            t0 = time.monotonic()
            try:
                msg = await wait(timeout=max(left, 0.0))
            except Empty:
                if deadline is not None and time.monotonic() >= deadline:
                    raise
                continue
            if left >= POLL_SLICE and time.monotonic() - t0 >= 0.999 * POLL_SLICE:
                age = _age(msg)
                if not age < 0.5 * POLL_SLICE:  # nan (no date) counts too
                    missed.append(age)
            return msg

    channel.get_msg = get_msg


def _client_class():
    from nbclient import NotebookClient

    class SlicedClient(NotebookClient):
        """nbclient's client, its shell and iopub waits cut into slices; at a
        cell timeout it records what the kernel was doing (``kernel_state``)."""

        missed: list[float]
        stack_dump: Path
        kernel_state: KernelState | None = None

        async def async_start_new_kernel_client(self):
            kc = await super().async_start_new_kernel_client()
            self.missed = []
            _sliced(kc.shell_channel, self.missed)
            _sliced(kc.iopub_channel, self.missed)
            return kc

        async def _async_handle_timeout(self, timeout, cell=None):
            process = getattr(getattr(self.km, "provisioner", None), "process", None)
            self.kernel_state = kernel_state(getattr(process, "pid", None), self.stack_dump)
            return await super()._async_handle_timeout(timeout, cell)

    return SlicedClient


def execute_notebook(
    path: str | Path, out: str | Path | None = None, *, timeout: int = DEFAULT_TIMEOUT
) -> float:
    """Run every cell of ``path`` in a fresh ``python3`` kernel.

    The executed notebook, with outputs and ipywidgets state, is written to
    ``out`` (default: nowhere). The kernel starts in the notebook's folder.

    A cell that times out fails the notebook, and the failure shows what the
    kernel was doing (its stacks and CPU use). One case alone is run again, once,
    in a fresh kernel: the kernel was idle, running no cell, so the request or
    the reply was lost between client and kernel. That is printed with the
    kernel's state, never silent.

    Returns
    -------
    float
        Wall time in seconds (all runs).

    Raises
    ------
    NotebookFailed
        If a cell raises or times out.
    """
    path = Path(path)
    t0 = time.perf_counter()
    for attempt in (1, 2):
        try:
            nb = _execute_once(path, timeout)
            break
        except _LostCell as lost:
            print(f"{path.name}: {lost}")
            if attempt == 2:
                raise NotebookFailed(f"{path}: {lost}\n(twice: the second run too)") from None
            print(f"{path.name}: executed again in a fresh kernel (run {attempt + 1})")
            # also in the summary of a test run, not only in the captured output
            warnings.warn(f"{path.name}: a cell was lost with the kernel idle; executed again",
                          LostCellWarning, stacklevel=2)  # fmt: skip
    if out is not None:
        out = Path(out)
        out.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, out)
    return time.perf_counter() - t0


class _LostCell(NotebookFailed):
    """A cell timed out with the kernel idle: its request or reply was lost."""


def _execute_once(path: Path, timeout: int):
    """One run of the notebook at ``path``: the executed notebook, or an exception."""
    import tempfile

    from nbclient.exceptions import CellExecutionError, CellTimeoutError

    nb = nbformat.read(path, as_version=4)
    times: dict[int, float] = {}

    def started(cell, cell_index, **_):
        times[cell_index] = time.perf_counter()

    def finished(cell, cell_index, **_):
        times[cell_index] = time.perf_counter() - times[cell_index]

    with tempfile.TemporaryDirectory(prefix="kernel-stacks-") as tmp:
        dump = Path(tmp) / "stacks.txt"
        client = _client_class()(
            nb,
            timeout=timeout,
            kernel_name="python3",
            resources={"metadata": {"path": str(path.parent)}},
            store_widget_state=True,
            record_timing=False,
            on_cell_execute=started,
            on_cell_executed=finished,
            extra_arguments=kernel_arguments(dump),
        )
        client.stack_dump = dump
        try:
            client.execute()
        except CellExecutionError as exc:
            raise NotebookFailed(f"{path}: a cell failed\n{exc}") from None
        except CellTimeoutError as exc:
            state = client.kernel_state
            report = state.report() if state else "kernel state at the timeout: not taken"
            message = f"a cell timed out after {timeout} s\n{exc}\n{report}"
            if state is not None and state.running_a_cell is False:
                raise _LostCell(message) from None
            raise NotebookFailed(f"{path}: {message}") from None
    if times:
        slow = max(times, key=times.get)
        print(f"{path.name}: slowest cell {slow}, {times[slow]:.1f} s of the {timeout} s allowed")
    missed = getattr(client, "missed", [])
    if missed:
        ages = ", ".join(f"{a:.2f}" for a in missed)
        print(f"{path.name}: {len(missed)} message(s) read only when a {POLL_SLICE:g} s poll "
              f"ran out, {ages} s after the kernel sent them (lost wake-ups)")  # fmt: skip
    return nb


def strip_notebook(path: str | Path) -> bool:
    """Remove outputs, execution counts and widget state in place.

    Returns True if the file changed.
    """
    path = Path(path)
    before = path.read_text(encoding="utf-8")
    nb = nbformat.reads(before, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
        cell.metadata.pop("execution", None)
    nb.metadata.pop("widgets", None)
    after = nbformat.writes(nb) + "\n"
    if after != before:
        path.write_text(after, encoding="utf-8")
        return True
    return False


def is_stripped(path: str | Path) -> list[str]:
    """Reasons why ``path`` is not stored stripped (empty list: it is)."""
    nb = nbformat.read(Path(path), as_version=4)
    problems = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            if cell.get("outputs"):
                problems.append(f"cell {i} has outputs")
            if cell.get("execution_count") is not None:
                problems.append(f"cell {i} has an execution count")
    if "widgets" in nb.metadata:
        problems.append("notebook metadata holds widget state")
    return problems


if __name__ == "__main__":  # python -m booktools.execute strip book/**/*.ipynb
    import sys

    if len(sys.argv) < 3 or sys.argv[1] != "strip":
        raise SystemExit("usage: python -m booktools.execute strip NOTEBOOK...")
    for f in sys.argv[2:]:
        if strip_notebook(f):
            print(f"stripped {f}")
