"""The generated model code in C against its Python routes (issue 16).

    python benchmarks/bench_compiled.py [--all]

Part 1, in this process: for each generated function of models m, mct (lateral)
and, with ``--all``, mctr (lateral), the time per call at one point on the float
twin and in C, and per point on a batch of 640 points (a collocation mesh of
160 x 4) in numpy and in C; the ratios are Python / C.

Part 2, in child processes (``SHIMMYLIB_COMPILE`` is read when a model loads):
whole computations with the C route on and off, in turn, best of ``--repeat``:
model m's cycle branch with 160 mesh intervals (the AUTO-07p comparison of
bench_vs_auto.py), the Hopf curves of mct with lateral flexibility at 100 km/h
in (e, k_psi) (one of ch5/turn-slip-lateral's twelve maps), and 10 s of mct's
free response at 200 km/h (ch5/turn-slip).

Prints only; asserts nothing. Skips with a message where no C compiler is found.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import timeit

import numpy as np

_WORK = {
    "cycles m, NTST 160": """
import shimmylib as sl
from shimmylib import continuation as cont
m = sl.trailing_wheel("m").replace(F_z=4000.0, zeta_s=0.02)
eq = cont.equilibria(m, m.equilibrium, "e", (-0.1, 0.7))
h = min(eq.of_kind("H"), key=lambda s: abs(s.params["e"] - 0.06897))
run = lambda: cont.cycles(m, h, "e", (-0.1, 0.7), ntst=160, ncol=4, ds_max=0.1, max_points=200)
""",
    "Hopf curves mct lateral": """
import numpy as np
from shimmylib.thesis import chapter5 as sb
model = sb.shimmy_model("mct", lateral=True, zeta_s=0.02, e=0.0, V=100 / 3.6)
bounds = {"e": (-0.15, 0.55), "k_psi": (5e3, 60e3)}
grid = (np.linspace(-0.15, 0.55, 36), np.linspace(5e3, 60e3, 23))
run = lambda: sb.hopf_curves(model, ("e", "k_psi"), bounds, grid=grid)
""",
    "simulation mct 10 s": """
import numpy as np
import shimmylib as sl
from shimmylib.thesis import chapter5 as sb
model = sb.shimmy_model("mct", zeta_s=0.02, e=0.41, V=200 / 3.6)
x0 = np.zeros(len(model.states)); x0[0] = np.radians(1.0)
run = lambda: sl.simulate(model, 10.0, x0=x0, rtol=1e-5, atol=1e-7, blowup=np.inf)
""",
}

_TIMER = """
import time
run()  # warm-up: imports, generated code, libraries
best = float("inf")
for _ in range({repeat}):
    t0 = time.perf_counter(); run(); best = min(best, time.perf_counter() - t0)
print(best)
"""


def _arguments(model):
    mod, P = model._mod, model.param_vector()
    X = model.equilibrium + 0.01
    S = mod.module.slips_val(X, P)[0]
    XT = np.concatenate([X, mod.module.mf_val(S, P)[0]])
    return P, {"slips_val": X, "slips_jac": X, "mf_val": S, "mf_grad": S, "mf_grad_s": S,
               "dyn_val": XT, "dyn_jac": XT, "dyn_jac_x": XT}  # fmt: skip


def _per_call(f, *args, number: int) -> float:
    return min(timeit.repeat(lambda: f(*args), number=number, repeat=3)) / number


def part1(tyres: list[tuple[str, bool]]) -> None:
    import shimmylib as sl

    print("Part 1: time per call (us); twin = Python floats, C = compiled; batch of 640 points")
    print(f"  {'model':12s} {'function':10s} {'twin':>8s} {'C':>7s} {'ratio':>6s}"
          f" {'numpy/pt':>9s} {'C/pt':>7s} {'ratio':>6s}")  # fmt: skip
    for tyre, lateral in tyres:
        model = sl.trailing_wheel(tyre, lateral=lateral)
        mod = model._mod
        if mod.compiled is None:
            print(f"  {tyre}: not compiled ({mod.backend})")
            continue
        P, calls = _arguments(model)
        label = tyre + (" lateral" if lateral else "")
        for name, arg in calls.items():
            if name not in mod.compiled:
                continue
            c = mod.compiled[name]
            t_twin = _per_call(getattr(mod.twin, name), arg.tolist(), P.tolist(), number=300)
            t_c = _per_call(c, arg, P, number=300)
            XB = np.repeat(arg[:, None], 640, axis=1)
            t_np = _per_call(getattr(mod.module, name), XB, P, number=3) / 640
            t_cb = _per_call(c, XB, P, number=10) / 640
            single = f"{1e6 * t_twin:8.1f} {1e6 * t_c:7.1f} {t_twin / t_c:6.1f}"
            batch = f"{1e6 * t_np:9.2f} {1e6 * t_cb:7.2f} {t_np / t_cb:6.1f}"
            print(f"  {label:12s} {name:10s} {single} {batch}")


def part2(repeat: int) -> None:
    print("\nPart 2: whole computations, best of", repeat, "(s)")
    print(f"  {'computation':26s} {'Python':>8s} {'C':>8s} {'ratio':>6s}")
    for label, setup in _WORK.items():
        times = {"0": float("inf"), "1": float("inf")}
        # the two routes in turn, so that a slower spell of the machine hits both
        for _ in range(repeat):
            for flag in ("0", "1"):
                env = dict(os.environ, SHIMMYLIB_COMPILE=flag, OMP_NUM_THREADS="1",
                           OPENBLAS_NUM_THREADS="1")  # fmt: skip
                code = setup + _TIMER.format(repeat=1)
                out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                     text=True, check=True)  # fmt: skip
                times[flag] = min(times[flag], float(out.stdout.split()[-1]))
        print(f"  {label:26s} {times['0']:8.2f} {times['1']:8.2f} {times['0'] / times['1']:6.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--all", action="store_true", help="mctr (lateral) too")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    from shimmylib.symbolic import compiled

    if compiled._compiler() is None:
        print("skipped: no C compiler found ($CC, cc, gcc)")
        return
    tyres = [("m", False), ("mct", True)] + ([("mctr", True)] if args.all else [])
    part1(tyres)
    part2(args.repeat)


if __name__ == "__main__":
    main()
