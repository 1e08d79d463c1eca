"""Shimmy energy: the energy flow method (thesis chapter 3) for any tyre model.

The tyre is driven by a prescribed harmonic wheel-centre motion (eq. 3.6) and
the work its force and moment do on the wheel over one period is the shimmy
energy (eq. 3.5). This package holds

* :mod:`~shimmylib.energy.shimmy_energy`: the analytic energies of the string
  tyres, the energy of any tyre-only model through its periodic response
  (:mod:`shimmylib.periodic`), the plain check by simulation, and the
  zero-energy boundaries in the polar (eta, xi) plane;
* :mod:`~shimmylib.energy.rays`: the root search along rays of that plane,
  which knows nothing about tyres.
"""

from .rays import RayRoots, ray_roots
from .shimmy_energy import (
    NONLINEAR_MODELS,
    STRING_MODELS,
    NoPeriodicResponseError,
    PeriodicResponse,
    ZeroEnergyBoundary,
    contact_line_snapshot,
    critical_wavelength,
    energy_by_simulation,
    energy_components,
    periodic_response,
    resolve_model,
    shimmy_energy,
    transfer_matrix,
    zero_energy_boundary,
    zero_energy_circle,
    zero_energy_eta,
)

__all__ = [
    "NONLINEAR_MODELS",
    "STRING_MODELS",
    "NoPeriodicResponseError",
    "PeriodicResponse",
    "RayRoots",
    "ZeroEnergyBoundary",
    "contact_line_snapshot",
    "critical_wavelength",
    "energy_by_simulation",
    "energy_components",
    "periodic_response",
    "ray_roots",
    "resolve_model",
    "shimmy_energy",
    "transfer_matrix",
    "zero_energy_boundary",
    "zero_energy_circle",
    "zero_energy_eta",
]
