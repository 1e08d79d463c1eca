"""Symbolic layer on sympy: Lagrange's equations, Hurwitz conditions.

* :mod:`.lagrange` - Lagrange's equations and their linearisation;
* :mod:`.tyre` - straight tangent and Kluiters tyres as symbolic state space;
* :mod:`.trailing_wheel` - the trailing wheel of Fig. 2.9 (yaw only, yaw and
  lateral), derived by Lagrange, and its closed loop with a tyre;
* :mod:`.hurwitz` - Hurwitz matrix, determinants, Lienard-Chipart conditions;
* :mod:`.stability` - the analytic boundaries of eq. 2.29 and eqs. 2.31-2.32.
"""

from __future__ import annotations

from .hurwitz import hurwitz_determinants, hurwitz_matrix, lienard_chipart
from .lagrange import LinearSecondOrder, lagrange_equations, linearize_second_order
from .stability import AnalyticBoundaries, analytic_boundaries, hurwitz_conditions
from .trailing_wheel import (
    ClosedLoop,
    TrailingWheelEquations,
    characteristic_polynomial,
    closed_loop,
    trailing_wheel_equations,
)
from .tyre import SYMBOLS, SymbolicTyre, symbolic_tyre

__all__ = [
    "SYMBOLS",
    "AnalyticBoundaries",
    "ClosedLoop",
    "LinearSecondOrder",
    "SymbolicTyre",
    "TrailingWheelEquations",
    "analytic_boundaries",
    "characteristic_polynomial",
    "closed_loop",
    "hurwitz_conditions",
    "hurwitz_determinants",
    "hurwitz_matrix",
    "lagrange_equations",
    "lienard_chipart",
    "linearize_second_order",
    "symbolic_tyre",
    "trailing_wheel_equations",
]
