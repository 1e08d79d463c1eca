"""Unit helpers for the edges of the library.

Everything inside shimmylib is SI (m, s, kg, N, rad). Degrees, km/h and kN
appear only where a user types a value in or reads a plot, through these
helpers. :data:`UNITS` is the table the parameter loader uses to convert the
thesis's tabulated units to SI.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "UNITS",
    "UnitError",
    "deg",
    "from_deg",
    "from_kmh",
    "from_kN",
    "kmh",
    "kN",
    "to_deg",
    "to_kmh",
    "to_kN",
    "to_si",
]

#: unit as written in data/ -> (factor to SI, SI unit, physical dimension)
UNITS: dict[str, tuple[float, str, str]] = {
    "-": (1.0, "-", "dimensionless"),
    "kg": (1.0, "kg", "mass"),
    "kg m^2": (1.0, "kg m^2", "inertia"),
    "m": (1.0, "m", "length"),
    "mm": (1e-3, "m", "length"),
    "N": (1.0, "N", "force"),
    "kN": (1e3, "N", "force"),
    "N/m": (1.0, "N/m", "translational stiffness"),
    "N/m^2": (1.0, "N/m^2", "stiffness per length"),
    "N m/rad": (1.0, "N m/rad", "rotational stiffness"),
    "kN m/rad": (1e3, "N m/rad", "rotational stiffness"),
    "N s/m": (1.0, "N s/m", "translational damping"),
    "N m s/rad": (1.0, "N m s/rad", "rotational damping"),
    "m/s": (1.0, "m/s", "speed"),
    "km/h": (1.0 / 3.6, "m/s", "speed"),
    "rad": (1.0, "rad", "angle"),
    "deg": (math.pi / 180.0, "rad", "angle"),
    "1/m": (1.0, "1/m", "turn slip"),
    "Hz": (1.0, "Hz", "frequency"),
}


class UnitError(ValueError):
    """A unit that shimmylib does not know, or one of the wrong dimension."""


def to_si(value: float, unit: str) -> tuple[float, str]:
    """Convert ``value`` given in ``unit`` to SI.

    Parameters
    ----------
    value : float
        The number as tabulated.
    unit : str
        One of the keys of :data:`UNITS`.

    Returns
    -------
    (float, str)
        The value in SI units and the SI unit.
    """
    try:
        factor, si_unit, _ = UNITS[unit]
    except KeyError:
        known = ", ".join(repr(u) for u in UNITS)
        raise UnitError(f"unknown unit {unit!r}; known units are {known}") from None
    return value * factor, si_unit


def from_deg(x):
    """Degrees to radians (scalar or array)."""
    return np.deg2rad(x) if np.ndim(x) else math.radians(x)


def to_deg(x):
    """Radians to degrees (scalar or array)."""
    return np.rad2deg(x) if np.ndim(x) else math.degrees(x)


def from_kmh(v):
    """km/h to m/s."""
    return np.asarray(v, dtype=float) / 3.6 if np.ndim(v) else v / 3.6


def to_kmh(v):
    """m/s to km/h."""
    return np.asarray(v, dtype=float) * 3.6 if np.ndim(v) else v * 3.6


def from_kN(f):
    """kN (or kN m/rad) to N (or N m/rad)."""
    return np.asarray(f, dtype=float) * 1e3 if np.ndim(f) else f * 1e3


def to_kN(f):
    """N (or N m/rad) to kN (or kN m/rad)."""
    return np.asarray(f, dtype=float) * 1e-3 if np.ndim(f) else f * 1e-3


# Short aliases for reading code aloud: ``deg(1)`` is one degree in rad.
deg = from_deg
kmh = from_kmh
kN = from_kN
