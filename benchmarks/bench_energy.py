"""Benchmark: zero-energy boundaries for a polar plot (chapter 6 style).

Two tyre models, three excitation frequencies (5, 10, 20 Hz) at 50 km/h, yaw
amplitude 1 deg (and 8 deg), 72 rays, eta up to 1.5 m/rad: the work behind
one of Figs 6.4-6.6. Prints wall times; asserts nothing.

    python benchmarks/bench_energy.py            # mct and mctr if available
    python benchmarks/bench_energy.py --toy      # Kluiters and a saturating tyre

The nonlinear chapter 4 models come from ``shimmylib.models.tyre_only``; if
that is missing, the script falls back to the toy pair.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import shimmylib as sl
from shimmylib.analysis.energy import (
    NoPeriodicResponseError,
    shimmy_energy,
    zero_energy_boundary,
)
from shimmylib.analysis.energy_models import SaturatingStraightTangent
from shimmylib.tyres.linear_tyre_only import string_tyre_only


def models(toy: bool, params):
    if not toy:
        try:
            from shimmylib.models import tyre_only

            return {"mct": tyre_only("mct", params), "mctr": tyre_only("mctr", params)}
        except Exception as exc:  # noqa: BLE001 - report and fall back
            print(f"(chapter 4 models not available: {exc!r}; using the toy pair)")
    return {
        "kluiters": string_tyre_only("kluiters", params),
        "saturating": SaturatingStraightTangent(params=params),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--toy", action="store_true", help="Kluiters + saturating straight tangent")
    ap.add_argument("--rays", type=int, default=72)
    ap.add_argument("--amplitudes", type=float, nargs="+", default=[1.0, 8.0])
    args = ap.parse_args()
    P = sl.load_parameters().replace(V=sl.units.from_kmh(50.0))
    V = P["V"]
    xi = np.linspace(0.0, 2.0 * np.pi, args.rays, endpoint=False)
    ms = models(args.toy, P)
    print(f"V = {V:.2f} m/s, {args.rays} rays, eta_max = 1.5 m/rad")
    # one energy evaluation, for scale
    for name, m in ms.items():
        t0 = time.perf_counter()
        shimmy_energy(m, V / 10.0, np.radians(1.0), 0.2, 1.0)
        print(f"  single periodic solve, {name} ({len(m.states)} states): "
              f"{1e3 * (time.perf_counter() - t0):.1f} ms")  # fmt: skip
    for A_deg in args.amplitudes:
        total = 0.0
        print(f"yaw amplitude {A_deg:g} deg:")
        for name, m in ms.items():
            for f in (5.0, 10.0, 20.0):
                t0 = time.perf_counter()
                try:
                    b = zero_energy_boundary(m, V / f, np.radians(A_deg), xi, eta_max=1.5)
                    note = (
                        f"{b.evaluations} periodic solves, "
                        f"{int(np.sum(np.isfinite(b.eta)))} crossings"
                    )
                except NoPeriodicResponseError as exc:
                    note = f"FAILED: {str(exc)[:120]}"
                dt = time.perf_counter() - t0
                total += dt
                print(f"  {name:>10s} {f:4.0f} Hz: {dt:7.2f} s  ({note})")
        print(f"  polar plot of two models at three frequencies: {total:.1f} s")


if __name__ == "__main__":
    main()
