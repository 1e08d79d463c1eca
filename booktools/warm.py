"""Generate the model code the book uses before its notebooks run.

Cold, generating a model costs from under a second (m) to about 8 s (mctr with
lateral flexibility); all of these take about 16 s on two cores. Done here,
before the notebooks start, it is paid once and never counts against a notebook
cell's timeout; with the code cache already warm it takes a second.
``python -m booktools.warm``.
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor

# (kind, tyre, lateral, zeta7): every variant the book's pages and the gear
# files build, slowest first so that the two workers finish together
VARIANTS = [
    ("trailing", "mctr", True, "atan"),
    ("trailing", "mct", True, "atan"),
    ("trailing", "mctr", False, "atan"),
    ("trailing", "mct", False, "atan"),
    ("trailing", "mct", False, "acos"),
    ("trailing", "mc", True, "atan"),
    ("trailing", "m", True, "atan"),
    ("trailing", "mc", False, "atan"),
    ("trailing", "mc", False, "acos"),
    ("trailing", "m", False, "atan"),
    ("trailing", "m", False, "acos"),
    ("tyre", "mctr", False, "atan"),
    ("tyre", "mct", False, "atan"),
    ("tyre", "mc", False, "atan"),
    ("tyre", "m", False, "atan"),
]


def _warm(variant: tuple[str, str, bool, str]) -> tuple[tuple, float, bool, str]:
    from shimmylib.symbolic.numeric import load_numeric
    from shimmylib.symbolic.pointwise import pointwise

    t0 = time.perf_counter()
    mod, generated = load_numeric(*variant)
    backend = pointwise(mod).backend  # and its C library, built once here
    return variant, time.perf_counter() - t0, generated, backend


def main(workers: int = 2) -> None:
    t0 = time.perf_counter()
    with ProcessPoolExecutor(workers) as pool:
        for (kind, tyre, lateral, zeta7), dt, generated, backend in pool.map(_warm, VARIANTS):
            what = "generated" if generated else "cached"
            print(f"{kind:8s} {tyre:5s} lateral={lateral!s:5s} {zeta7}: {what} in {dt:.1f} s; "
                  f"{backend}")  # fmt: skip
    print(f"model code ready in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
