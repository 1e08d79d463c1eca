"""Numerical continuation and bifurcation analysis for ODEs dx/dt = f(x, p).

Equilibria (LP, H, BP), limit cycles by orthogonal collocation with Floquet
multipliers (LPC, PD, NS) and branch switching at PD and branch points of
cycles, and two-parameter curves of Hopf points, folds (GH, BT, ZH, CP), folds of
cycles, period doublings and torus bifurcations (LPPD, PDNS, LPNS, NSNS,
R1-R4).  Built on numpy and scipy only.

The numerical settings of a run (steps, Newton, detection, collocation mesh) are
one immutable :class:`ContinuationSettings`; each function takes ``settings=``
(default: its own entry of ``EQUILIBRIA``, ``CYCLES``, ``CURVES``,
``CYCLE_FOLD_CURVE``) and any setting as a keyword overriding it.  Every
:class:`Branch` and :class:`SpecialPoint` carries its ODE as ``system``.

Example
-------
>>> import numpy as np
>>> from shimmylib import continuation as cont
>>> def f(x, p):
...     r2 = x[0] ** 2 + x[1] ** 2
...     return np.array([p["mu"] * x[0] - x[1] - x[0] * r2, x[0] + p["mu"] * x[1] - x[1] * r2])
>>> sys = cont.ODE(f, {"mu": -0.5}, states=["x", "y"])
>>> eq = cont.equilibria(sys, [0.0, 0.0], "mu", (-0.5, 0.5))
>>> h = eq.of_kind("H")[0]
>>> round(h.params["mu"], 12), round(h.data["omega"], 12), round(h.data["l1"], 8)
(0.0, 1.0, -2.0)
>>> lc = cont.cycles(sys, h, "mu", (-0.5, 0.5))
>>> round(float(lc.points.max_x.iloc[-1] ** 2), 10)  # r^2 = mu at the upper bound
0.5
>>> fine = cont.CYCLES.replace(ntst=20, max_points=50)  # same as ntst=20, max_points=50
>>> len(cont.cycles(sys, h, "mu", (-0.5, 0.5), settings=fine)) <= 50
True
>>> h.system is sys
True

Conventions
-----------
* ``l1`` uses Kuznetsov's normalisation <q, q> = <p, q> = 1; for
  z' = (mu + i w) z + c z|z|^2 in x = Re z, y = Im z it equals 2 Re(c) / w.
* Each continuation parameter enters the arclength scaled by the width of its
  bounds, so ``ds`` is a fraction of that width (plus the state change).
* Jacobians not supplied are taken by complex step through ``f`` when it is
  complex-safe; complex numbers never reach a user's ``jac`` or ``jac_p``.
"""

import importlib
from typing import TYPE_CHECKING

# Loaded on first use: a model needs ODE alone, and the branch machinery brings
# pandas and scipy.sparse, which every notebook kernel would otherwise pay for.
_LAZY = {
    "ODE": ".ode",
    "ContinuationError": ".ode",
    "Branch": ".branch",
    "IncompleteBranchWarning": ".branch",
    "SpecialPoint": ".branch",
    "KINDS": ".branch",
    "ContinuationSettings": ".settings",
    "EQUILIBRIA": ".settings",
    "CYCLES": ".settings",
    "CURVES": ".settings",
    "CYCLE_FOLD_CURVE": ".settings",
    "equilibria": ".equilibria",
    "cycles": ".cycles",
    "hopf_curve": ".curves",
    "fold_curve": ".curves",
    "cycle_fold_curve": ".curves",
    "period_doubling_curve": ".cycle_curves",
    "torus_curve": ".cycle_curves",
    "first_lyapunov": "._systems",
}

if TYPE_CHECKING:  # for type checkers and editors: the same names, eagerly
    from ._systems import first_lyapunov
    from .branch import KINDS, Branch, IncompleteBranchWarning, SpecialPoint
    from .curves import cycle_fold_curve, fold_curve, hopf_curve
    from .cycle_curves import period_doubling_curve, torus_curve
    from .cycles import cycles
    from .equilibria import equilibria
    from .ode import ODE, ContinuationError
    from .settings import CURVES, CYCLE_FOLD_CURVE, CYCLES, EQUILIBRIA, ContinuationSettings

__all__ = [
    "ODE",
    "Branch",
    "IncompleteBranchWarning",
    "SpecialPoint",
    "KINDS",
    "ContinuationError",
    "ContinuationSettings",
    "EQUILIBRIA",
    "CYCLES",
    "CURVES",
    "CYCLE_FOLD_CURVE",
    "equilibria",
    "cycles",
    "hopf_curve",
    "fold_curve",
    "cycle_fold_curve",
    "period_doubling_curve",
    "torus_curve",
    "first_lyapunov",
]


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
