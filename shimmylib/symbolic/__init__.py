"""Symbolic layer on sympy: Lagrange's equations, Hurwitz conditions.

* :mod:`.lagrange` - Lagrange's equations and their linearisation;
* :mod:`.tyre` - straight tangent and Kluiters tyres as symbolic state space;
* :mod:`.trailing_wheel` - the trailing wheel of Fig. 2.9 (yaw only, yaw and
  lateral), derived by Lagrange, and its closed loop with a tyre;
* :mod:`.hurwitz` - Hurwitz matrix, determinants, Lienard-Chipart conditions;
* :mod:`.stability` - the analytic boundaries of eq. 2.29 and eqs. 2.31-2.32.

The names below load on first use: a model built from cached code imports
:mod:`.numeric` and :mod:`.codegen` through this package and must not pay for
sympy.
"""

from __future__ import annotations

import importlib

# name -> submodule that defines it; imported when first asked for
_LAZY = {
    "hurwitz_determinants": "hurwitz",
    "hurwitz_matrix": "hurwitz",
    "lienard_chipart": "hurwitz",
    "LinearSecondOrder": "lagrange",
    "lagrange_equations": "lagrange",
    "linearize_second_order": "lagrange",
    "AnalyticBoundaries": "stability",
    "analytic_boundaries": "stability",
    "hurwitz_conditions": "stability",
    "ClosedLoop": "trailing_wheel",
    "TrailingWheelEquations": "trailing_wheel",
    "characteristic_polynomial": "trailing_wheel",
    "closed_loop": "trailing_wheel",
    "trailing_wheel_equations": "trailing_wheel",
    "SYMBOLS": "tyre",
    "SymbolicTyre": "tyre",
    "symbolic_tyre": "tyre",
}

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


def __getattr__(name: str) -> object:
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
