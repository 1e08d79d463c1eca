"""Numerical settings of a continuation run: one immutable, validated object.

Modelled on BifurcationKit.jl's ``ContinuationPar``.  Every continuation function
takes ``settings=`` (default: its own entry of the per-problem defaults below) and
still accepts each setting as a keyword that overrides it, so

>>> from shimmylib import continuation as cont
>>> cont.CYCLES.replace(max_points=50, ntst=80).max_points
50

gives the same run as ``cycles(..., max_points=50, ntst=80)``.

Example
-------
>>> s = cont.ContinuationSettings(ds_max=0.02)
>>> s.ds, s.ds_max, s.max_points
(0.01, 0.02, 1000)
>>> try:
...     s.replace(max_pionts=5)
... except cont.ContinuationError as err:
...     print(str(err).split(";")[0])
ContinuationSettings has no setting 'max_pionts' (did you mean 'max_points'?)
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._engine import Options
from .ode import ContinuationError

__all__ = [
    "ContinuationSettings",
    "EQUILIBRIA",
    "CYCLES",
    "CURVES",
    "CYCLE_FOLD_CURVE",
    "MESH_SETTINGS",
    "resolve",
]

# Settings of the periodic-orbit discretisation; only cycles() reads them.
MESH_SETTINGS = frozenset({"ntst", "ncol", "adapt"})
_MAX_NTST = 10_000  # beyond this a mesh is a typo, not a discretisation
_MAX_NCOL = 7  # Gauss-Legendre collocation is implemented up to degree 7


@dataclass(frozen=True)
class ContinuationSettings:
    """Settings of pseudo-arclength continuation (step control, Newton, detection, mesh).

    Immutable: derive variants with :meth:`replace`.  The class defaults are
    those of :func:`~shimmylib.continuation.equilibria`; each continuation function
    has its own defaults (:data:`EQUILIBRIA`, :data:`CYCLES`, :data:`CURVES`,
    :data:`CYCLE_FOLD_CURVE`), so start from those to change one value, e.g.
    ``CYCLES.replace(ds_max=0.5)``.  A function ignores the settings it has no use
    for (the mesh settings outside :func:`~shimmylib.continuation.cycles`).

    Parameters
    ----------
    ds : float
        Initial step in pseudo-arclength.  Each continuation parameter enters the
        arclength scaled by the width of its bounds, so ``ds`` is a fraction of that
        width, plus the change of the state in its own units (for cycles: the
        L2 change of the orbit over one period plus the relative change of the
        period; for two-parameter curves the eigenvector parts do not count).
        Must satisfy ``ds_min <= ds <= ds_max``.  As a keyword of a continuation
        function it is clipped into ``[ds_min, ds_max]`` instead, as it always was.
    ds_min : float
        Smallest step, same units as ``ds``: a branch whose step is halved below it
        (Newton fails, or the tangent turns too fast) stops there.
    ds_max : float
        Largest step, same units as ``ds``; the step grows towards it on easy stretches.
    max_points : int
        Number of points after which a run stops, per direction: a branch run both
        ways from an interior start has up to ``2 * max_points - 1`` rows.
    max_newton : int
        Newton iterations per correction before the step is halved (the chord
        iteration, see ``chord``, may take up to twice as many cheap iterations).
    xtol : float
        Newton convergence: ``max |dy| <= xtol * (1 + max |y|)`` in the scaled unknowns
        (states, period ratio, parameters as fractions of the bounds' width).
    loc_tol : float
        Special points are located (by the Illinois method in arclength) until the
        bracket is shorter than ``loc_tol`` times (1 + the step that contains them).
    cos_min : float
        Smallest cosine between successive tangents (weighted inner product) for a
        step to be accepted; a sharper turn halves the step.  In ``[0, 1)``.
    grow : float
        Factor (>= 1) by which the step grows after a step that converged quickly,
        up to ``ds_max`` (slow convergence shrinks it by 0.7).
    detect : bool
        Detect and locate special points (LP, H, BP, LPC, PD, NS, GH, BT, ZH, CP).
        False gives the bare branch; values in ``user_points`` are still landed on.
    chord : bool
        Correct with Newton-chord iterations reusing the factorisation of the
        previous point before falling back to full Newton (fewer LU decompositions
        for the same converged points). Pays where an LU costs much more than a
        residual: on by default for cycles (the collocation system), off for
        equilibria and for Hopf and fold curves (small dense systems, where full
        Newton takes fewer and longer steps).
    ntst : int
        Cycles: number of mesh intervals of the collocation, 2 to 10000.
    ncol : int
        Cycles: collocation (Gauss) points per interval, which is the polynomial
        degree of the orbit on each interval, 1 to 7.
    adapt : int
        Cycles: re-distribute the mesh every ``adapt`` accepted points (0: fixed mesh).
    time_limit : float or None
        Wall time (s) after which a run stops cleanly with the points found so
        far and a ``stop_reason`` beginning ``incomplete: wall-time limit``;
        None: no limit.
    progress : callable or None
        ``progress(n_points, max_points, where)``, called after every accepted
        point (``where`` describes it in the user's parameters), e.g. to show
        progress in a notebook; None: silent.

    Raises
    ------
    ContinuationError
        When a value is out of range; the message starts with the field's name.
    """

    ds: float = 0.01
    ds_min: float = 1e-9
    ds_max: float = 0.05
    max_points: int = 1000
    max_newton: int = 10
    xtol: float = 1e-10
    loc_tol: float = 1e-13
    cos_min: float = 0.9
    grow: float = 1.3
    detect: bool = True
    chord: bool = True
    ntst: int = 40
    ncol: int = 4
    adapt: int = 3
    time_limit: float | None = None
    progress: Callable[[int, int, str], None] | None = None

    def __post_init__(self) -> None:
        for name in ("ds", "ds_min", "ds_max", "xtol", "loc_tol"):
            self._set(name, _positive(name, getattr(self, name)))
        if self.ds_min > self.ds_max:
            raise _error("ds_min", f"must be <= ds_max = {self.ds_max!r}, got {self.ds_min!r}")
        if not self.ds_min <= self.ds <= self.ds_max:
            raise _error(
                "ds",
                f"must lie in [ds_min, ds_max] = [{self.ds_min!r}, {self.ds_max!r}], "
                f"got {self.ds!r}",
            )
        cos_min = _real("cos_min", self.cos_min)
        if not 0.0 <= cos_min < 1.0:
            raise _error("cos_min", f"must lie in [0, 1), got {self.cos_min!r}")
        self._set("cos_min", cos_min)
        grow = _real("grow", self.grow)
        if grow < 1.0:
            raise _error("grow", f"must be >= 1, got {self.grow!r}")
        self._set("grow", grow)
        self._set("max_points", _integer("max_points", self.max_points, 1))
        self._set("max_newton", _integer("max_newton", self.max_newton, 1))
        self._set("ntst", _integer("ntst", self.ntst, 2, _MAX_NTST))
        self._set("ncol", _integer("ncol", self.ncol, 1, _MAX_NCOL))
        self._set("adapt", _integer("adapt", self.adapt, 0))
        for name in ("detect", "chord"):
            value = getattr(self, name)
            if not isinstance(value, bool | np.bool_):
                raise _error(name, f"must be True or False, got {value!r}")
            self._set(name, bool(value))
        if self.time_limit is not None:
            try:
                limit = float(self.time_limit)
            except (TypeError, ValueError):
                raise _error(
                    "time_limit", f"must be seconds or None, got {self.time_limit!r}"
                ) from None
            if not limit > 0:
                raise _error("time_limit", f"must be > 0 s, got {self.time_limit!r}")
            self._set("time_limit", limit)
        if self.progress is not None and not callable(self.progress):
            raise _error("progress", f"must be callable or None, got {self.progress!r}")

    def _set(self, name: str, value: Any) -> None:
        # Frozen: normalised values (float, int, bool) go in through object.__setattr__.
        object.__setattr__(self, name, value)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The names of all settings, in declaration order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    def replace(self, **changes: Any) -> ContinuationSettings:
        """A copy with some settings changed (validated like the constructor).

        Raises
        ------
        ContinuationError
            For a name that is not a setting (with the closest valid name) or an
            invalid value.
        """
        unknown = [k for k in changes if k not in self.names()]
        if unknown:
            raise ContinuationError(
                f"ContinuationSettings has no setting {_listing(unknown)}"
                f"{_suggest(unknown, self.names())}; valid settings: {', '.join(self.names())}"
            )
        return dataclasses.replace(self, **changes)

    def options(self) -> Options:
        """The continuation engine's (mutable, per-run) options for these settings."""
        return Options(
            ds=self.ds,
            ds_min=self.ds_min,
            ds_max=self.ds_max,
            max_points=self.max_points,
            max_newton=self.max_newton,
            xtol=self.xtol,
            loc_tol=self.loc_tol,
            cos_min=self.cos_min,
            grow=self.grow,
            detect=self.detect,
            chord=self.chord,
            time_limit=self.time_limit,
            progress=self.progress,
        )


def resolve(
    settings: ContinuationSettings | None,
    default: ContinuationSettings,
    overrides: dict[str, Any],
    *,
    mesh: bool = False,
) -> ContinuationSettings:
    """The settings of one call: ``settings`` (None: ``default``) with keyword overrides.

    Parameters
    ----------
    settings : ContinuationSettings or None
        What the caller passed as ``settings=``.
    default : ContinuationSettings
        The function's defaults.
    overrides : dict
        The function's remaining keyword arguments; each must be a setting.
    mesh : bool
        Whether the function reads the mesh settings ``ntst, ncol, adapt``; when it
        does not, they are refused as keywords (they would be silently ignored).

    Returns
    -------
    ContinuationSettings
    """
    if settings is None:
        settings = default
    elif not isinstance(settings, ContinuationSettings):
        raise ContinuationError(
            f"settings must be a ContinuationSettings, got {type(settings).__name__}"
        )
    if not overrides:
        return settings
    valid = [k for k in ContinuationSettings.names() if mesh or k not in MESH_SETTINGS]
    unknown = sorted(k for k in overrides if k not in valid)
    if unknown:
        if not mesh and set(unknown) & MESH_SETTINGS:
            hint = " (ntst, ncol and adapt are settings of cycles only)"
        else:
            hint = _suggest(unknown, valid)
        raise ContinuationError(
            f"unknown option(s): {', '.join(unknown)}{hint}; valid: {', '.join(valid)}"
        )
    values = dataclasses.asdict(settings)
    values.update(overrides)
    # Before the settings object, a keyword step outside [ds_min, ds_max] was clipped
    # into it (also when only ds_min or ds_max was given): existing calls rely on that.
    ds, lo, hi = values["ds"], values["ds_min"], values["ds_max"]
    if all(_is_real(v) for v in (ds, lo, hi)) and ds > 0 and 0 < lo <= hi:
        values["ds"] = min(max(ds, lo), hi)
    return ContinuationSettings(**values)


# ---------------------------------------------------------------- validation helpers
def _error(name: str, reason: str) -> ContinuationError:
    return ContinuationError(f"{name} {reason}")


def _is_real(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _real(name: str, value: Any) -> float:
    if not _is_real(value) or not math.isfinite(value):
        raise _error(name, f"must be a finite number, got {value!r}")
    return float(value)


def _positive(name: str, value: Any) -> float:
    out = _real(name, value)
    if out <= 0:
        raise _error(name, f"must be > 0, got {value!r}")
    return out


def _integer(name: str, value: Any, lo: int, hi: int | None = None) -> int:
    if not isinstance(value, numbers.Integral) or isinstance(value, bool):
        raise _error(name, f"must be an integer, got {value!r}")
    out = int(value)
    if out < lo or (hi is not None and out > hi):
        span = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise _error(name, f"must be an integer {span}, got {value!r}")
    return out


def _listing(names: list[str]) -> str:
    return ", ".join(repr(k) for k in names)


def _suggest(names: list[str], valid: list[str] | tuple[str, ...]) -> str:
    """' (did you mean 'ds'?)' for the first name with a close match, else ''."""
    for k in names:
        close = difflib.get_close_matches(k, valid, n=1)
        if close:
            return f" (did you mean {close[0]!r}?)"
    return ""


# ---------------------------------------------------------------- per-problem defaults
#: Defaults of :func:`~shimmylib.continuation.equilibria`: the class defaults, full
#: Newton (a small dense LU costs about a residual; model m: 31.4 -> 29.2 ms a branch).
EQUILIBRIA = ContinuationSettings(chord=False)
#: Defaults of :func:`~shimmylib.continuation.cycles`.
CYCLES = ContinuationSettings(ds_max=0.2, max_points=300)
#: Defaults of :func:`~shimmylib.continuation.hopf_curve` and
#: :func:`~shimmylib.continuation.fold_curve`: full Newton, with its quadratic
#: convergence the step control takes longer steps (model m's Hopf curve: 37 points in
#: 94 ms with chord steps, 31 points in 80 ms without).
CURVES = ContinuationSettings(max_points=500, chord=False)
#: Defaults of :func:`~shimmylib.continuation.cycle_fold_curve`: each residual of the
#: LPC system needs an LU of its own, so chord steps do not pay.
CYCLE_FOLD_CURVE = CURVES.replace(max_newton=12)
