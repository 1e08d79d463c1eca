"""Benchmark: the free response of Fig. 5.13 (model mct at large slip) on each integrator.

Model mct at F_z = 5 kN, zeta_s = 0.02, e = 0.1855 m, from psi0 = 5.6 and 2.2 deg,
2000 output samples per second: the runs of book/ch5/bistability.ipynb. Times
solve_ivp's Radau (the runs one after the other, its quicker route for two) and
SUNDIALS' CVODE (both runs as one system), each against a reference computed
with CVODE at rtol 1e-10, and prints wall times, the ratio and the largest error
of psi. Asserts nothing.

    python benchmarks/bench_simulate.py             # 6 s of simulated time
    python benchmarks/bench_simulate.py --t-end 80  # the thesis's span (CVODE only)
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from shimmylib.thesis import chapter5 as sb

PSI0 = (5.6, 2.2)


def timed(model, t_end: float, method: str, rtol: float):
    t0 = time.perf_counter()
    runs = sb.free_response(model, list(PSI0), t_end, rtol=rtol, atol=rtol * 1e-2, method=method)
    return time.perf_counter() - t0, runs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=6.0)
    args = ap.parse_args()
    model = sb.shimmy_model("mct", zeta_s=0.02, F_z=5000.0, e=0.1855)
    t_ref, ref = timed(model, args.t_end, "CVODE", 1e-10)
    print(f"reference (CVODE, rtol 1e-10): {t_ref:.2f} s for {args.t_end:g} s of both runs")
    psi = model.states.index("psi")
    cases = [("CVODE", 1e-4), ("CVODE", 1e-6)]
    if args.t_end <= 10:
        cases += [("Radau", 1e-4), ("Radau", 1e-6)]
    times = {}
    for method, rtol in cases:
        dt, runs = timed(model, args.t_end, method, rtol)
        times[method, rtol] = dt
        err = max(np.abs(r.x[psi] - q.x[psi]).max() for r, q in zip(runs, ref, strict=True))
        print(f"{method:5s} rtol {rtol:.0e}: {dt:6.2f} s, largest error of psi {err:.1e} rad")
    for rtol in (1e-4, 1e-6):
        if ("Radau", rtol) in times:
            ratio = times["Radau", rtol] / times["CVODE", rtol]
            print(f"rtol {rtol:.0e}: CVODE {ratio:.1f}x quicker than Radau")


if __name__ == "__main__":
    main()
