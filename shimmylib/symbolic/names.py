"""The tyre models the symbolic suspension models are built with, importable without sympy.

:mod:`shimmylib.models` checks a model name against these before it loads the
generated code; :mod:`.nonlinear` derives the equations of each.
"""

from __future__ import annotations

__all__ = ["LINEAR_TYRE_MODELS", "MF_TYRE_MODELS", "TYRE_MODELS"]

#: string tyres of chapter 2 with a finite state (eqs. 2.22, 2.24): linear force element
LINEAR_TYRE_MODELS: tuple[str, ...] = ("straight_tangent", "kluiters")
#: Magic Formula tyres of Table 4.1
MF_TYRE_MODELS: tuple[str, ...] = ("m", "mc", "mct", "mctr")
#: every tyre model that is an ODE and goes on the trailing wheel
TYRE_MODELS: tuple[str, ...] = LINEAR_TYRE_MODELS + MF_TYRE_MODELS
