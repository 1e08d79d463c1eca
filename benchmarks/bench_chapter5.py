"""Timings of the chapter 5 building blocks (CPU and wall seconds).

Run: ``python benchmarks/bench_chapter5.py``. Each line is one typical
computation of the chapter's notebooks, so a slow-down shows where it comes from.
"""

from __future__ import annotations

import time

import numpy as np

from shimmylib.thesis import chapter5 as sb
from shimmylib.units import from_kmh


def _timed(label: str, fn):
    t, w = time.process_time(), time.perf_counter()
    out = fn()
    print(
        f"{label:<58s} cpu {time.process_time() - t:6.2f} s  wall {time.perf_counter() - w:6.2f} s"
    )
    return out


def main() -> None:
    m0 = sb.shimmy_model("m", zeta_s=0.0, e=-0.1)
    _timed("equilibria m, e in [-0.9, 0.7] (BP, 2 H)", lambda: sb.equilibrium_branch(m0))
    mc = sb.shimmy_model("mc", zeta_s=0.02, e=0.0)
    hs = sb.hopf_points(mc, "e", (-0.1, 0.7))
    _timed("cycles mc, 4 kN, zeta_s = 0.02 (closed curve, ntst 20)",
           lambda: sb.limit_cycle_branch(mc, hs[0], "e", (-0.1, 0.7)))  # fmt: skip
    mct = sb.shimmy_model("mct", zeta_s=0.02, e=0.0)
    hs = sb.hopf_points(mct, "e", (-0.1, 0.7))
    _timed("cycles mct, 4 kN, zeta_s = 0.02 (with LPC)",
           lambda: sb.limit_cycle_branch(mct, hs[0], "e", (-0.1, 0.7)))  # fmt: skip
    bounds = {"e": (-0.1, 0.7), "F_z": (1500.0, 6500.0)}
    _timed("Hopf curves m, (e, F_z), zeta_s = 0.02",
           lambda: sb.hopf_curves(sb.shimmy_model("m", e=0.0), ("e", "F_z"), bounds))  # fmt: skip
    lat = sb.shimmy_model("mct", lateral=True, zeta_s=0.0, e=0.0, V=from_kmh(50.0))
    grid = (np.linspace(-0.1, 0.5, 91), np.linspace(5e3, 55e3, 76))
    _timed(
        "eigenvalue grid 91 x 76, mct lateral", lambda: sb.stability_grid(lat, ("e", "k_psi"), grid)
    )
    sim = sb.shimmy_model("mct", zeta_s=0.02, e=0.41, V=from_kmh(200.0))
    _timed("simulate mct 1 s at 200 km/h (Radau, rtol 1e-5)",
           lambda: sb.free_response(sim, 1.0, 1.0, rtol=1e-5, atol=1e-7))  # fmt: skip


if __name__ == "__main__":
    main()
