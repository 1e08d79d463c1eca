"""Numerical continuation and bifurcation analysis for ODEs dx/dt = f(x, p).

Equilibria (LP, H, BP), limit cycles by orthogonal collocation with Floquet
multipliers (LPC, PD, NS), and two-parameter curves of Hopf points, folds and
folds of cycles (GH, BT, ZH, CP).  Built on numpy and scipy only.
"""

from .branch import KINDS, Branch, SpecialPoint
from .curves import cycle_fold_curve, fold_curve, hopf_curve
from .cycles import cycles
from .equilibria import equilibria
from .ode import ODE, ContinuationError

__all__ = [
    "ODE",
    "Branch",
    "SpecialPoint",
    "KINDS",
    "ContinuationError",
    "equilibria",
    "cycles",
    "hopf_curve",
    "fold_curve",
    "cycle_fold_curve",
]
