"""Start-up time of a model built from cached code (issue 16: target under 1 s).

    python benchmarks/import_time.py                 # 5 repeats, tyre mct
    python benchmarks/import_time.py -n 9 --tyre m

Times fresh interpreters running ``import shimmylib as sl; sl.trailing_wheel(tyre)``
with a warm code cache (``$SHIMMYLIB_CACHE``, or ``~/.cache/shimmylib``; the first
run fills it if needed), and ``import shimmylib`` alone, from outside the process
(interpreter start-up included, as a user at a shell sees it). Prints the medians,
the ratio to the 1 s target, the heavy modules the build leaves in ``sys.modules``
and the load average, since a busy machine slows every import. Asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

TARGET = 1.0  # seconds, for the build from a warm cache
HEAVY = ("sympy", "pandas", "scipy.sparse", "scipy.linalg", "matplotlib")

_PROBE = """
import json, sys
import shimmylib as sl
model = sl.trailing_wheel({tyre!r})
print(json.dumps({{"generated": model.generated,
                  "loaded": [m for m in {heavy!r} if m in sys.modules]}}))
"""


def _run(code: str) -> tuple[float, str]:
    """Wall-clock seconds of ``python -c code`` in a new process, and its output."""
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return time.perf_counter() - t0, out.stdout


def _median(code: str, repeats: int) -> tuple[float, list[float]]:
    times = [_run(code)[0] for _ in range(repeats)]
    return statistics.median(times), times


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", "--repeats", type=int, default=5)
    ap.add_argument("--tyre", default="mct")
    args = ap.parse_args(argv)

    probe = _PROBE.format(tyre=args.tyre, heavy=HEAVY)
    warm_up, out = _run(probe)  # fills the cache when it is cold
    first = json.loads(out.splitlines()[-1])
    if first["generated"]:
        print(f"cache was cold: generated {args.tyre} in {warm_up:.2f} s")
    loaded = json.loads(_run(probe)[1].splitlines()[-1])["loaded"]

    command = f"import shimmylib as sl; sl.trailing_wheel({args.tyre!r})"
    t_build, builds = _median(command, args.repeats)
    t_import, imports = _median("import shimmylib", args.repeats)
    t_python, _ = _median("pass", args.repeats)

    def row(label: str, t: float, times: list[float] | None = None) -> str:
        runs = f"  (runs: {', '.join(f'{x:.2f}' for x in times)})" if times else ""
        return f"{label:45s} {t:6.3f} s{runs}"

    print(f"python {sys.version.split()[0]}, load average {os.getloadavg()[0]:.2f}, "
          f"{os.cpu_count()} cores, median of {args.repeats}")  # fmt: skip
    print(row(f"python -c {command!r}", t_build, builds))
    print(row("python -c 'import shimmylib'", t_import, imports))
    print(row("python -c 'pass' (interpreter start-up)", t_python))
    print(f"ratio to the {TARGET:g} s target: {t_build / TARGET:.2f}")
    print(f"heavy modules loaded by the build: {', '.join(loaded) or 'none'}")


if __name__ == "__main__":
    main()
