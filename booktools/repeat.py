"""Execute notebooks again and again, two at a time as the suite does, to show a hang.

    python -m booktools.repeat --times 10 book/ch2/stability.ipynb book/ch6/modes.ipynb

Each pass executes every notebook given (``--workers`` at a time, each in its own
process and kernel, like the suite's two pytest-xdist workers) with the suite's
cell timeout. It prints one line per execution and a summary; the exit status
is 1 if any execution failed or timed out.
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from booktools.execute import DEFAULT_TIMEOUT, NotebookFailed, execute_notebook

__all__ = ["main"]


def _run(path: str, timeout: int) -> tuple[str, float, str]:
    t0 = time.perf_counter()
    try:
        execute_notebook(path, timeout=timeout)
    except NotebookFailed as exc:
        kind = "timeout" if "timed out" in str(exc) else "failed"
        return path, time.perf_counter() - t0, f"{kind}: {str(exc).splitlines()[0]}"
    return path, time.perf_counter() - t0, "ok"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m booktools.repeat", description=__doc__)
    ap.add_argument("notebooks", nargs="+", type=Path)
    ap.add_argument("--times", type=int, default=10, help="passes over the notebooks")
    ap.add_argument("--workers", type=int, default=2, help="notebooks at a time")
    ap.add_argument("--timeout", type=int, default=DEFAULT_TIMEOUT, help="s per cell")
    args = ap.parse_args(argv)
    missing = [str(p) for p in args.notebooks if not p.is_file()]
    if missing:
        ap.error(f"no such notebook: {', '.join(missing)}")
    bad, runs = [], 0
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        for k in range(1, args.times + 1):
            t0 = time.perf_counter()
            jobs = [pool.submit(_run, str(p), args.timeout) for p in args.notebooks]
            for job in jobs:
                path, seconds, status = job.result()
                runs += 1
                print(f"pass {k:2d}  {path}: {seconds:6.1f} s  {status}", flush=True)
                if status != "ok":
                    bad.append((k, path, status))
            print(f"pass {k:2d} done in {time.perf_counter() - t0:.1f} s", flush=True)
    print(f"{runs} executions, {len(bad)} failed or timed out")
    for k, path, status in bad:
        print(f"  pass {k}: {path}: {status}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
