"""Lagrange's equations of the nonlinear models: shimmylib's route against sympy's.

    python benchmarks/bench_lagrange.py

For each model: the time of :func:`shimmylib.symbolic.lagrange.mass_and_forcing`
(the equations formed on plain symbols) and of
:func:`~shimmylib.symbolic.lagrange.mass_and_forcing_by_lagranges_method` (sympy's
``LagrangesMethod``) on the same energies and loads (the reference, in the
same process, each from an empty sympy cache), their ratio, and the largest
difference of the two results at random values of every symbol
(tests/test_lagrange_route.py asserts the agreement).  Prints only.
"""

from __future__ import annotations

import time

import numpy as np
import sympy as sp
from sympy.core.cache import clear_cache

from shimmylib.symbolic import nonlinear
from shimmylib.symbolic.lagrange import mass_and_forcing_by_lagranges_method

CASES = [("mc", True, "trailing"), ("mct", True, "trailing"), ("mctr", False, "trailing"),
         ("mctr", True, "trailing"), ("mctr", False, "tyre")]  # fmt: skip


def _timed(route, tyre, lateral, kind):
    clear_cache()  # each route from sympy's empty cache: no result carried over
    seconds = []

    def wrapped(*args):
        t0 = time.perf_counter()
        out = route(*args)
        seconds.append(time.perf_counter() - t0)
        return out

    nonlinear._lagrange = wrapped
    try:
        if kind == "tyre":
            model = nonlinear.symbolic_tyre_only(tyre)
        else:
            model = nonlinear.symbolic_trailing_wheel(tyre, lateral)
    finally:
        nonlinear._lagrange = ours
    exprs = list(model.mass) + list(model.forcing)
    return seconds[0], exprs


def _values(exprs, syms, vals):
    return np.array(sp.lambdify(syms, exprs, "math")(*vals), dtype=float)


ours = nonlinear._lagrange

if __name__ == "__main__":
    print(f"{'model':24s} {'shimmylib s':>11s} {'sympy s':>8s} {'ratio':>6s} {'max diff':>9s}")
    for tyre, lateral, kind in CASES:
        t_ours, e_ours = _timed(ours, tyre, lateral, kind)
        t_ref, e_ref = _timed(mass_and_forcing_by_lagranges_method, tyre, lateral, kind)
        syms = sorted(set().union(*(sp.sympify(x).free_symbols for x in e_ours)), key=str)
        vals = np.random.default_rng(3).uniform(0.3, 1.7, len(syms))
        a, b = _values(e_ours, syms, vals), _values(e_ref, syms, vals)
        diff = float(np.max(np.abs(a - b) / (1 + np.abs(b))))
        name = f"{kind} {tyre}" + (" lateral" if lateral else "")
        print(f"{name:24s} {t_ours:11.2f} {t_ref:8.2f} {t_ours / t_ref:6.2f} {diff:9.1e}")
