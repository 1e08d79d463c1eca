"""shimmylib: tyre models and shimmy analysis, after S. Ran (2016).

The public face of the package. Models, solvers and plotting live in their own
modules; this file only re-exports the entry points a user needs. The heavier
ones (symbolic models, continuation, energy) load on first use, so that
``import shimmylib`` stays quick.
"""

from __future__ import annotations

import importlib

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
    magic_formula_terms,
    pneumatic_trail,
    turn_slip_factors,
)
from .tyres.string import (
    StringTyre,
    a_over_lambda_to_s_over_V,
    simulate_von_schlippe,
    steady_state_stiffnesses,
    string_transfer,
    tyre_state_space,
)
from .tyres.tir import TirError, read_tir

__version__ = "0.1.0"

# name -> module that defines it; imported when first asked for
_LAZY = {
    "trailing_wheel": "shimmylib.models",
    "tyre_only": "shimmylib.models",
    "shimmy_energy": "shimmylib.energy",
    "periodic_response": "shimmylib.energy",
    "zero_energy_boundary": "shimmylib.energy",
    "energy_by_simulation": "shimmylib.energy",
    "NoPeriodicResponseError": "shimmylib.energy",
    "simulate": "shimmylib.analysis.simulate",
    "SimulationError": "shimmylib.analysis.simulate",
    "eigenvalues": "shimmylib.analysis.linear",
    "eigenvalue_map": "shimmylib.analysis.linear",
    "stability_map": "shimmylib.analysis.studies",
    "StabilityMap": "shimmylib.analysis.studies",
    "modes": "shimmylib.analysis.studies",
    "limit_cycles": "shimmylib.analysis.studies",
    "SimulationResult": "shimmylib.analysis.simulate",
    "energy": "shimmylib.energy",
    "periodic": "shimmylib.periodic",
    "thesis": "shimmylib.thesis",
    "study": "shimmylib.gear_study",
    "GearStudy": "shimmylib.gear_study",
    "load_gear": "shimmylib.gear",
    "Gear": "shimmylib.gear",
    "GearError": "shimmylib.gear",
    "write_report": "shimmylib.report",
    "mode_properties": "shimmylib.analysis.linear",
    "hurwitz_stable": "shimmylib.analysis.linear",
    "von_schlippe_eigenvalues": "shimmylib.analysis.linear",
    "continuation": "shimmylib.continuation",
    "symbolic": "shimmylib.symbolic",
    "sensitivity": "shimmylib.analysis.sensitivity",
    "atlas": "shimmylib.atlases",
    "full_factorial": "shimmylib.atlases",
    "latin_hypercube": "shimmylib.atlases",
    "monte_carlo": "shimmylib.atlases",
    "Tolerance": "shimmylib.atlases",
    "Normal": "shimmylib.atlases",
    "Uniform": "shimmylib.atlases",
    "read_store": "shimmylib.atlases",
}

_LAZY_MODULES = {"continuation", "symbolic", "energy", "periodic", "thesis"}

__all__ = [
    "ParameterError",
    "ParameterSet",
    "StringTyre",
    "TirError",
    "UnknownParameterError",
    "a_over_lambda_to_s_over_V",
    "cornering_stiffness",
    "load_model_table",
    "load_parameters",
    "magic_formula",
    "magic_formula_terms",
    "pneumatic_trail",
    "read_tir",
    "simulate_von_schlippe",
    "steady_state_stiffnesses",
    "string_transfer",
    "turn_slip_factors",
    "tyre_state_space",
    "units",
    *_LAZY,
]


def __getattr__(name: str):
    if name in _LAZY:
        module = importlib.import_module(_LAZY[name])
        value = module if name in _LAZY_MODULES else getattr(module, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'shimmylib' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
