"""What an atlas computes per design: the quantities, their columns and how each is found.

Every quantity is computed by the existing toolkit on the design's model
(:func:`shimmylib.trailing_wheel` at the design's parameters), never by new
numerics:

``"critical_speed"``
    The lowest Hopf point of straight running along ``V`` at the design's
    trail ``e`` (the critical-speed part of :func:`shimmylib.study`,
    :mod:`shimmylib.gear_study`, by the same routine,
    :func:`shimmylib.analysis.bifurcation.hopf_points`). Columns ``critical_speed`` (m/s) and
    ``critical_frequency`` (Hz, of the Hopf pair). ``inf`` when straight
    running is stable over the whole speed range, NaN when it is unstable
    over all of it.
``"hopf_trails"``
    The unstable trail interval at the design's speed: the lowest and the
    highest Hopf point of straight running along ``e``
    (:func:`shimmylib.analysis.bifurcation.hopf_points`). Columns
    ``hopf_trail_lower``, ``hopf_trail_upper`` (m); with one Hopf point only,
    the end on the side that is unstable up to the range's bound is NaN;
    both NaN without a Hopf point.
``"cycle_amplitude"``
    The yaw amplitude ``max |psi|`` (rad) of the stable limit cycle at the
    design's trail and speed, 0 where straight running is stable; from the
    cycle branches along ``e`` (:func:`shimmylib.limit_cycles`, as the
    limit-cycle part of :func:`shimmylib.study`), interpolated linearly at
    the design's trail (the largest, if two stable cycles coexist there).
    NaN if straight running is unstable and no stable cycle was found at the
    trail (a branch that stopped short; see the ``notes`` column). Column
    ``cycle_amplitude``.
``"bistable"``
    Whether a fold of cycles (LPC) lies outside the unstable trail interval,
    so that a stable cycle coexists with stable straight running there.
    Columns ``bistable`` (bool) and ``fold_trail`` (m, that fold; NaN if none).
    Shares the cycle branches with ``"cycle_amplitude"``.
``"modes"``
    The least damped mode of the linearisation at the design point
    (:func:`shimmylib.modes`): ``mode_frequency`` (Hz), ``mode_damping_ratio``
    (negative: growing), ``mode_name``, and ``stable`` (every eigenvalue in
    the left half-plane).

Every value is SI (Hz for frequencies), as in the rest of the toolkit.
"""

from __future__ import annotations

import functools
import math
import time
import traceback
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from ..parameters import ParameterEntry, ParameterSet

__all__ = ["DEFAULT_CYCLES", "DEFAULT_RANGES", "QUANTITIES", "AtlasSpec", "evaluate"]

#: the ranges the quantities search, SI: the thesis gear's (data/gears/thesis.toml)
DEFAULT_RANGES: Mapping[str, tuple[float, float]] = MappingProxyType(
    {"e": (-0.9, 0.7), "V": (10.0 / 3.6, 150.0 / 3.6)}
)

#: options of the limit-cycle branches (as :func:`shimmylib.study` uses them)
DEFAULT_CYCLES: Mapping[str, Any] = MappingProxyType(
    {"ntst": 20, "max_points": 250, "ds_max": 0.5, "time_limit": 60.0}
)

#: quantity -> {column: (dtype, description)}
QUANTITIES: Mapping[str, Mapping[str, tuple[str, str]]] = MappingProxyType(
    {
        "critical_speed": {
            "critical_speed": ("float64", "lowest Hopf speed along V at the design's trail, m/s"),
            "critical_frequency": ("float64", "frequency of that Hopf pair, Hz"),
        },
        "hopf_trails": {
            "hopf_trail_lower": ("float64", "lowest Hopf trail along e at the design's speed, m"),
            "hopf_trail_upper": ("float64", "highest Hopf trail along e, m"),
        },
        "cycle_amplitude": {
            "cycle_amplitude": ("float64", "yaw amplitude of the stable cycle, rad (0: stable)"),
        },
        "bistable": {
            "bistable": ("boolean", "a fold of cycles outside the unstable trail interval"),
            "fold_trail": ("float64", "trail of that fold, m"),
        },
        "modes": {
            "mode_frequency": ("float64", "frequency of the least damped mode, Hz"),
            "mode_damping_ratio": ("float64", "its damping ratio (negative: growing)"),
            "mode_name": ("string", "its dominant coordinate"),
            "stable": ("boolean", "straight running is stable at the design point"),
        },
    }
)


@dataclass(frozen=True)
class AtlasSpec:
    """The model settings and quantities of an atlas: everything but the parameter values.

    Attributes
    ----------
    model : str
        Tyre model of :func:`shimmylib.trailing_wheel`.
    lateral : bool
    zeta7 : str
    quantities : tuple of str
        Keys of :data:`QUANTITIES`.
    ranges : tuple of (name, (lo, hi))
        Search ranges of ``e`` and ``V`` (SI).
    cycles : tuple of (option, value)
        Options of the limit-cycle branches.
    """

    model: str
    lateral: bool
    zeta7: str
    quantities: tuple[str, ...]
    ranges: tuple[tuple[str, tuple[float, float]], ...]
    cycles: tuple[tuple[str, Any], ...] = field(default=())

    @property
    def columns(self) -> dict[str, str]:
        """Quantity column -> dtype, in the order of the quantities."""
        return {c: dt for q in self.quantities for c, (dt, _) in QUANTITIES[q].items()}

    def token(self) -> str:
        """A canonical text of the settings, for the design keys."""
        rng = ";".join(f"{n}={lo.hex()},{hi.hex()}" for n, (lo, hi) in self.ranges)
        cyc = ";".join(f"{k}={v!r}" for k, v in self.cycles)
        return (
            f"model={self.model}|lateral={self.lateral}|zeta7={self.zeta7}|"
            f"quantities={','.join(sorted(self.quantities))}|ranges={rng}|cycles={cyc}"
        )


# ----------------------------------------------------------------------------- per worker
@functools.cache
def _cached_model(tyre: str, lateral: bool, zeta7: str):
    """The model of a worker process, built once (a design changes its parameters only)."""
    from ..models import trailing_wheel

    return trailing_wheel(tyre, lateral, zeta7=zeta7)


#: how many designs this process has evaluated (for tests and benchmarks)
EVALUATIONS = {"count": 0}


def design_model(spec: AtlasSpec, params: ParameterSet):
    """The model of one design: the worker's cached model with the design's values."""
    m = _cached_model(spec.model, spec.lateral, spec.zeta7)
    model = m.replace(**{n: params[n] for n in m.param_names})
    model.param_vector()  # the model's own checks (structure, positive loads)
    return model


def base_from_entries(entries: Mapping[str, ParameterEntry]) -> ParameterSet:
    """Rebuild a ParameterSet sent to a worker as its entries (a ParameterSet does not pickle)."""
    return ParameterSet(entries)


# ----------------------------------------------------------------------------- the quantities
class _Design:
    """One design's model and the intermediate results its quantities share."""

    def __init__(self, model, spec: AtlasSpec):
        self.model = model
        self.ranges = dict(spec.ranges)
        self.cycle_options = dict(spec.cycles)
        self.notes: list[str] = []

    @functools.cached_property
    def max_real(self) -> float:
        lam = np.linalg.eigvals(self.model.jac(self.model.equilibrium))
        return float(lam.real.max())

    @functools.cached_property
    def hopf_e(self) -> list[float]:
        from ..analysis.bifurcation import hopf_points

        return [h.params["e"] for h in hopf_points(self.model, "e", self.ranges["e"])]

    @functools.cached_property
    def interval(self) -> tuple[float, float]:
        """(lower, upper) of the unstable trail interval, NaN for an end not in the range."""
        hs = self.hopf_e
        if not hs:
            return (math.nan, math.nan)
        if len(hs) >= 2:
            return (hs[0], hs[-1])
        lo, hi = self.ranges["e"]
        x0 = self.model.equilibrium
        at_hi = np.linalg.eigvals(self.model.jac(x0, {**self.model.params, "e": hi}))
        return (hs[0], math.nan) if at_hi.real.max() > 0 else (math.nan, hs[0])

    @functools.cached_property
    def cycles(self) -> list[tuple[Any, Any]]:
        """(branch, its cycle table) for every cycle branch along e, as the gear study has them."""
        from ..analysis.bifurcation import cycle_table
        from ..analysis.studies import limit_cycles

        if _tyre_family(self.model.tyre) == "string":
            raise ValueError(
                f"{self.model.tyre} is a linear (string) tyre model: its Hopf points start no "
                "limit cycles of bounded amplitude"
            )
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            branches = limit_cycles(self.model, "e", self.ranges["e"], **self.cycle_options)
        for w in caught:
            text = f"{w.category.__name__}: {w.message}"
            if text not in self.notes:
                self.notes.append(text)
        return [(br, cycle_table(br, ("psi",), "e")) for br in branches]


def _tyre_family(tyre: str) -> str:
    from ..tyres.registry import TYRES

    return TYRES[tyre].family if tyre in TYRES else ""


def _critical_speed(d: _Design) -> dict[str, Any]:
    # as the critical-speed part of shimmylib.study: the lowest Hopf point along V
    from ..analysis.bifurcation import hopf_points

    hs = hopf_points(d.model, "V", d.ranges["V"])
    if not hs:
        lo = d.ranges["V"][0]
        x0 = d.model.equilibrium
        lam = np.linalg.eigvals(d.model.jac(x0, {**d.model.params, "V": lo}))
        return {
            "critical_speed": math.nan if lam.real.max() > 0 else math.inf,
            "critical_frequency": math.nan,
        }
    h = hs[0]
    omega = float(h.data.get("omega", math.nan))
    return {"critical_speed": float(h.params["V"]), "critical_frequency": omega / (2.0 * math.pi)}


def _hopf_trails(d: _Design) -> dict[str, Any]:
    lo, hi = d.interval
    return {"hopf_trail_lower": lo, "hopf_trail_upper": hi}


def _cycle_amplitude(d: _Design) -> dict[str, Any]:
    if d.max_real < 0:
        return {"cycle_amplitude": 0.0}
    e0 = d.model.params["e"]
    best = math.nan
    for _, t in d.cycles:
        e = t["e"].to_numpy(dtype=float)
        a = np.radians(t["psi_deg"].to_numpy(dtype=float))
        ok = t["stable"].to_numpy(dtype=bool)
        for i in range(len(e) - 1):
            if not (ok[i] and ok[i + 1]) or not min(e[i], e[i + 1]) <= e0 <= max(e[i], e[i + 1]):
                continue
            w = 0.0 if e[i + 1] == e[i] else (e0 - e[i]) / (e[i + 1] - e[i])
            amp = float(a[i] + w * (a[i + 1] - a[i]))
            best = amp if math.isnan(best) else max(best, amp)
    if math.isnan(best):
        d.notes.append(
            f"no stable cycle found at e = {e0:g} m although straight running is unstable"
        )
    return {"cycle_amplitude": best}


def _bistable(d: _Design) -> dict[str, Any]:
    lo, hi = d.interval
    lo = -math.inf if math.isnan(lo) and d.hopf_e else lo
    hi = math.inf if math.isnan(hi) and d.hopf_e else hi
    folds = np.array([s.params["e"] for br, _ in d.cycles for s in br.of_kind("LPC")])
    if d.hopf_e:
        outside = folds[(folds < lo) | (folds > hi)]
        # the fold farthest from the interval: the widest bistable range
        dist = np.maximum(lo - outside, outside - hi)
        fold = float(outside[np.argmax(dist)]) if outside.size else math.nan
    else:  # no Hopf point: any fold bounds cycles around a stable straight running
        fold = float(folds[0]) if folds.size else math.nan
    return {"bistable": not math.isnan(fold), "fold_trail": fold}


def _modes(d: _Design) -> dict[str, Any]:
    from ..analysis.studies import modes

    df = modes(d.model)
    row = df.loc[df["damping_ratio"].idxmin()]
    return {
        "mode_frequency": float(row["frequency_Hz"]),
        "mode_damping_ratio": float(row["damping_ratio"]),
        "mode_name": str(row["name"]),
        "stable": bool(df["stable"].all()),
    }


_COMPUTE: dict[str, Callable[[_Design], dict[str, Any]]] = {
    "critical_speed": _critical_speed,
    "hopf_trails": _hopf_trails,
    "cycle_amplitude": _cycle_amplitude,
    "bistable": _bistable,
    "modes": _modes,
}


def _failure(exc: BaseException) -> str:
    text = str(exc).strip() or traceback.format_exception_only(type(exc), exc)[-1].strip()
    return f"{type(exc).__name__}: {text}"


def evaluate(overrides: Mapping[str, Any], base: ParameterSet, spec: AtlasSpec) -> dict[str, Any]:
    """Every quantity of one design; a failure is recorded, never raised.

    Parameters
    ----------
    overrides : mapping
        The design's values (SI) by parameter name; the rest come from ``base``.
    base : ParameterSet
    spec : AtlasSpec

    Returns
    -------
    dict
        The quantity columns (NaN or missing where they failed), ``status``
        (``"ok"``, or ``"<Error>: <message>"``; a quantity that failed alone is
        named in brackets after its message, failures joined by ``"; "``),
        ``seconds`` (wall time) and ``notes`` (warnings, ``"; "``-joined).
    """
    t0 = time.perf_counter()
    EVALUATIONS["count"] += 1
    out: dict[str, Any] = {c: None for c in spec.columns}
    failures: list[str] = []
    notes: list[str] = []
    try:
        params = base.replace(**{k: _number(v) for k, v in overrides.items()})
        d = _Design(design_model(spec, params), spec)
    except Exception as exc:  # a design that fails never stops the atlas
        failures.append(_failure(exc))
    else:
        for q in spec.quantities:
            try:
                out.update(_COMPUTE[q](d))
            except Exception as exc:
                failures.append(f"{_failure(exc)} [{q}]")
        notes = d.notes
    out["status"] = "; ".join(failures) if failures else "ok"
    out["notes"] = "; ".join(notes)
    out["seconds"] = time.perf_counter() - t0
    return out


def _number(v: Any) -> Any:
    """NumPy scalars as plain floats (ParameterSet.replace names what is not a number)."""
    return float(v) if isinstance(v, np.generic | int | float) and not isinstance(v, bool) else v


def check_quantities(quantities: str | Sequence[str]) -> tuple[str, ...]:
    """The quantities as a tuple of known names, in the order given, without repeats."""
    from ..parameters import closest_names

    qs = (quantities,) if isinstance(quantities, str) else tuple(quantities)
    if not qs:
        raise ValueError(f"no quantities asked for; the quantities are {', '.join(QUANTITIES)}")
    for q in qs:
        if q not in QUANTITIES:
            close = closest_names(q, QUANTITIES)
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise ValueError(
                f"unknown quantity {q!r}{hint}; the quantities are {', '.join(QUANTITIES)}"
            )
    return tuple(dict.fromkeys(qs))
