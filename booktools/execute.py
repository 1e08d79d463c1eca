"""Execute book notebooks (saving widget state) and strip their outputs."""

from __future__ import annotations

import time
from pathlib import Path

import nbformat

__all__ = ["NotebookFailed", "execute_notebook", "is_stripped", "strip_notebook"]

# s per cell: fails fast. No retry: a cell that times out is a failure to look at.
# The slowest cell of the book takes about 90 s in the suite here (two pages at a
# time on two cores; the runner prints each page's slowest cell).
# The widget cells used to block now and then, the kernel idle and the client
# waiting for the cell's reply: a wake-up lost on a zmq socket, as under
# ipykernel 7's shell-channel thread (ipython/ipykernel#1554; seen here with
# 7.4 too). The pins hold ipykernel 6.31, which reads and answers on one
# shell stream (see environment/requirements.txt).
DEFAULT_TIMEOUT = 180


class NotebookFailed(RuntimeError):
    """A cell raised: names the notebook, the cell and the error."""


def execute_notebook(
    path: str | Path, out: str | Path | None = None, *, timeout: int = DEFAULT_TIMEOUT
) -> float:
    """Run every cell of ``path`` in a fresh ``python3`` kernel.

    The executed notebook, with outputs and ipywidgets state, is written to
    ``out`` (default: nowhere). The kernel starts in the notebook's folder.

    Returns
    -------
    float
        Wall time in seconds.

    Raises
    ------
    NotebookFailed
        If a cell raises or times out.
    """
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError, CellTimeoutError

    path = Path(path)
    t0 = time.perf_counter()
    nb = nbformat.read(path, as_version=4)
    times: dict[int, float] = {}

    def started(cell, cell_index, **_):
        times[cell_index] = time.perf_counter()

    def finished(cell, cell_index, **_):
        times[cell_index] = time.perf_counter() - times[cell_index]

    client = NotebookClient(
        nb,
        timeout=timeout,
        kernel_name="python3",
        resources={"metadata": {"path": str(path.parent)}},
        store_widget_state=True,
        record_timing=False,
        on_cell_execute=started,
        on_cell_executed=finished,
    )
    try:
        client.execute()
    except CellExecutionError as exc:
        raise NotebookFailed(f"{path}: a cell failed\n{exc}") from None
    except CellTimeoutError as exc:
        raise NotebookFailed(f"{path}: a cell timed out after {timeout} s\n{exc}") from None
    elapsed = time.perf_counter() - t0
    if times:
        slow = max(times, key=times.get)
        print(f"{path.name}: slowest cell {slow}, {times[slow]:.1f} s of the {timeout} s allowed")
    if out is not None:
        out = Path(out)
        out.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, out)
    return elapsed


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
