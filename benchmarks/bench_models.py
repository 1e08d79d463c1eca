"""Cold-start generation and evaluation times of the chapter 4 models.

    python benchmarks/bench_models.py            # m, mc, mct (yaw and lateral)
    python benchmarks/bench_models.py --all      # and mctr

For every trailing wheel variant: the time to derive and generate the code
into an empty cache (a fresh temporary ``$SHIMMYLIB_CACHE``), the time to load
it from a warm cache, and the time per call of ``f``, ``jac`` and
``jac_params`` on one state and per state on a batch of 1000. Prints a
table; asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

_CHILD = """
import sys, time
t0 = time.perf_counter()
from shimmylib.models import trailing_wheel
t1 = time.perf_counter()
sys_ = trailing_wheel(sys.argv[1], lateral=sys.argv[2] == "1")
print(t1 - t0, time.perf_counter() - t1, sys_.generated)
"""


def _load_time(tyre: str, lateral: bool, cache: str) -> tuple[float, float, bool]:
    env = dict(os.environ, SHIMMYLIB_CACHE=cache)
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, tyre, "1" if lateral else "0"],
        env=env, capture_output=True, text=True, check=True,
    )  # fmt: skip
    imp, build, gen = out.stdout.split()
    return float(imp), float(build), gen == "True"


def _per_call(fn, reps: int) -> float:
    fn()
    t0 = time.perf_counter()
    for _ in range(reps):
        fn()
    return (time.perf_counter() - t0) / reps


def _timings(s, x, X) -> tuple[float, ...]:
    m = X.shape[1]
    return (
        _per_call(lambda: s.f(x), 300),
        _per_call(lambda: s.jac(x), 100),
        _per_call(lambda: s.jac_params(x), 100),
        _per_call(lambda: s.f_batch(X), 5) / m,
        _per_call(lambda: s.jac_batch(X), 3) / m,
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--all", action="store_true", help="include mctr")
    args = ap.parse_args()
    tyres = ["m", "mc", "mct"] + (["mctr"] if args.all else [])
    from shimmylib.models import trailing_wheel

    rows = []
    with tempfile.TemporaryDirectory() as cache:
        for tyre in tyres:
            for lateral in (False, True):
                _, cold, gen = _load_time(tyre, lateral, cache)
                _, warm, gen2 = _load_time(tyre, lateral, cache)
                assert gen and not gen2
                os.environ["SHIMMYLIB_CACHE"] = cache
                s = trailing_wheel(tyre, lateral=lateral)
                rng = np.random.default_rng(0)
                n = len(s.states)
                x = rng.normal(size=n) * 0.01
                X = rng.normal(size=(n, 1000)) * 0.01
                rows.append(
                    (f"{tyre}/{'lat' if lateral else 'yaw'}", n, cold, warm, *_timings(s, x, X))
                )
    head = (
        f"{'model':10s} {'n':>3s} {'cold [s]':>9s} {'warm [s]':>9s} {'f [us]':>8s} "
        f"{'jac [us]':>9s} {'jac_p [us]':>10s} {'f/state':>8s} {'jac/state':>9s}"
    )
    print(head)
    print("-" * len(head))
    for name, n, cold, warm, f1, j1, jp, fb, jb in rows:
        print(
            f"{name:10s} {n:3d} {cold:9.2f} {warm:9.3f} {f1 * 1e6:8.0f} {j1 * 1e6:9.0f} "
            f"{jp * 1e6:10.0f} {fb * 1e6:8.2f} {jb * 1e6:9.2f}"
        )
    print("batched columns: microseconds per state in a batch of 1000 states")


if __name__ == "__main__":
    main()
