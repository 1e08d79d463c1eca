"""Benchmark: the computations behind the chapter 6 figures. Prints wall times; asserts nothing.

    python benchmarks/bench_chapter6.py              # everything below
    python benchmarks/bench_chapter6.py --skip-energy

* Figs 6.2-6.3: exact frequency responses, 2 tyres x 2 inputs x 2 speeds x 600 frequencies;
* Figs 6.7-6.11: tracked mode sweeps (mctr, 161 values of e);
* Figs 6.12-6.14: one Hopf map (mctr, (e, k_psi), 150 km/h) with its eigenvalue grid;
* Figs 6.4-6.6: the 24 zero-energy boundaries (Radau collocation + ray search, two
  worker processes); ``bench_energy.py`` times them one by one.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def _t(label: str, fn):
    t0 = time.perf_counter()
    out = fn()
    print(f"{label:<60s} {time.perf_counter() - t0:8.2f} s", flush=True)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--skip-energy", action="store_true")
    args = ap.parse_args()

    from shimmylib.analysis.frequency_response import frequency_response
    from shimmylib.analysis.modes import mode_sweep
    from shimmylib.models import trailing_wheel, tyre_only
    from shimmylib.thesis.ch6_stability import hopf_map

    tyres = _t(
        "tyre_only mct, mctr (cached code)", lambda: {n: tyre_only(n) for n in ("mct", "mctr")}
    )
    freq = np.geomspace(1, 100, 600)

    def frf():
        return [frequency_response(t, k, freq, {**t.params, "V": v / 3.6})
                for t in tyres.values() for k in ("lateral", "yaw") for v in (50, 150)]  # fmt: skip

    _t("Figs 6.2-6.3: 8 frequency responses x 600 frequencies", frf)
    m = _t("trailing_wheel mctr", lambda: trailing_wheel("mctr", True))
    p = {**m.params, "k_psi": 20e3, "V": 150 / 3.6}
    _t("Figs 6.7-6.9: one mctr mode sweep, 161 values of e",
       lambda: mode_sweep(m, "e", np.linspace(-0.2, 0.6, 161), p))  # fmt: skip
    _t("Fig 6.12: one mctr Hopf map (e, k_psi) at 150 km/h + 51x41 grid",
       lambda: hopf_map("mctr", ("e", "k_psi"), {"e": (0.0, 0.5), "k_psi": (5e3, 45e3)},
                        [20e3, 40e3], (np.linspace(0, 0.5, 51), np.linspace(5e3, 45e3, 41)),
                        V=150 / 3.6, zeta_s=0.02))  # fmt: skip
    if not args.skip_energy:
        from shimmylib.thesis.ch6_energy import energy_polar_cases

        _t("Figs 6.4-6.6: all 24 boundaries, book settings (per case: bench_energy.py)",
           lambda: energy_polar_cases(n_rays=36, n_eta=5, w_rtol=1e-3))  # fmt: skip


if __name__ == "__main__":
    main()
