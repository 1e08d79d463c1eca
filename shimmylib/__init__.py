"""shimmylib: tyre models and shimmy analysis, after S. Ran (2016).

The public face of the package. Models, solvers and plotting live in their own
modules; this file only re-exports the entry points a user needs.
"""

from __future__ import annotations

from . import units
from .parameters import (
    ParameterError,
    ParameterSet,
    UnknownParameterError,
    load_model_table,
    load_parameters,
)
from .tyres.magic_formula import (
    cornering_stiffness,
    magic_formula,
    pneumatic_trail,
    turn_slip_factors,
)
from .tyres.string import string_transfer
from .tyres.tir import TirError, read_tir

__version__ = "0.1.0"

__all__ = [
    "ParameterError",
    "ParameterSet",
    "UnknownParameterError",
    "load_model_table",
    "load_parameters",
    "TirError",
    "cornering_stiffness",
    "magic_formula",
    "pneumatic_trail",
    "read_tir",
    "string_transfer",
    "turn_slip_factors",
    "units",
]
