"""Benchmark: the zero-energy boundaries of Figs 6.4-6.6 (and a chapter 3 toy pair).

All 24 boundaries of the three energy polar plots of chapter 6 (mct and mctr;
V = 50 and 150 km/h; 5, 10 and 20 Hz; yaw amplitude 1 and 8 deg), with the
settings of the book notebook and, for comparison, with the library defaults
(finer sampling along the rays, tighter accuracy of W). Prints wall times per
boundary and in total; asserts nothing.

    python benchmarks/bench_energy.py                 # book settings, then defaults
    python benchmarks/bench_energy.py --book-only
    python benchmarks/bench_energy.py --toy           # Kluiters + saturating tyre, 1 s

Reference (this 2-core machine, 2026-12): see the closing notes of issues 4 and 8.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import shimmylib as sl
from shimmylib.energy import shimmy_energy, zero_energy_boundary
from shimmylib.thesis.ch6_energy import energy_polar_cases

#: what book/ch6/energy-polar.ipynb uses
BOOK = {"n_rays": 36, "n_eta": 5, "w_rtol": 1e-3}
DEFAULTS = {"n_rays": 72}


def run(label: str, settings: dict) -> float:
    print(f"{label}: {settings}")
    t0 = time.perf_counter()
    cases = energy_polar_cases(progress=lambda s: print("  " + s, flush=True), **settings)
    total = time.perf_counter() - t0
    by_f = {}
    for c in cases:
        by_f[c.frequency] = by_f.get(c.frequency, 0.0) + c.seconds
    worst = max(cases, key=lambda c: c.seconds)
    errs = max(c.boundary.W_error for c in cases)
    fails = sum(c.boundary.failures for c in cases)
    print("  per figure: " + ", ".join(f"{f:g} Hz {s:.1f} s" for f, s in by_f.items()))
    print(f"  slowest: {worst.frequency:g} Hz {worst.label} {worst.seconds:.1f} s")
    print(f"  largest W_error {errs:.2e} J; points without a periodic response: {fails}")
    print(f"  all three figures: {total:.1f} s")
    return total


def toy() -> None:
    from shimmylib.tyres.examples import SaturatingStraightTangent
    from shimmylib.tyres.linear_tyre_only import string_tyre_only

    P = sl.load_parameters().replace(V=sl.units.from_kmh(50.0))
    xi = np.linspace(0.0, 2.0 * np.pi, 72, endpoint=False)
    lam = 40 * P["a"]
    for name, m in {
        "kluiters": string_tyre_only("kluiters", P),
        "saturating": SaturatingStraightTangent(params=P),
    }.items():
        t0 = time.perf_counter()
        shimmy_energy(m, lam, np.radians(1.0), 0.2, 1.0)
        t1 = time.perf_counter()
        zero_energy_boundary(m, lam, np.radians(8.0), xi, eta_max=0.7)
        t2 = time.perf_counter()
        print(f"  {name:>10s}: one periodic solve {1e3 * (t1 - t0):6.1f} ms, "
              f"boundary (72 rays, 8 deg) {t2 - t1:5.2f} s")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--toy", action="store_true", help="chapter 3 toy pair only")
    ap.add_argument("--book-only", action="store_true", help="skip the library defaults")
    args = ap.parse_args()
    if args.toy:
        toy()
        return
    t_book = run("book settings", BOOK)
    if not args.book_only:
        t_def = run("library defaults", DEFAULTS)
        print(f"defaults / book settings: {t_def / t_book:.1f}x")


if __name__ == "__main__":
    main()
