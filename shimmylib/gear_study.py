"""The shimmy study of a gear (:func:`study`): per tyre model, modes, maps, cycles and margins.

For each tyre model of a :class:`~shimmylib.gear.Gear` the study computes, at
and around the nominal point:

* ``modes``: the linearised modes (:func:`shimmylib.modes`);
* ``map_e_V`` and ``map_e_F_z``: the stability maps in (e, V) and (e, F_z)
  (:func:`shimmylib.stability_map`);
* ``critical_speed``: the Hopf points of straight running along V at the
  nominal trail and load (:func:`shimmylib.analysis.bifurcation.equilibrium_branch`),
  the lowest being the critical speed;
* ``margins``: the Hopf and divergence points along each of e, V and F_z
  through the nominal point, the nearest of each as a signed distance;
* ``limit_cycles``: the limit-cycle branches along e at the nominal speed
  (:func:`shimmylib.limit_cycles`), with their folds (LPC) and the bistable
  ranges where a stable cycle coexists with stable straight running.

Each of these is a :class:`StudyPart` with its time, its status and, when it
failed, the reason: a part that raises one of the toolkit's errors
(``ParameterError``, ``ContinuationError``, ``ValueError``, ``RuntimeError``)
is recorded as failed and the study goes on with the next part and model.
Everything is SI; :mod:`shimmylib.report` converts to km/h, kN and degrees.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from .analysis.bifurcation import cycle_table, equilibrium_branch
from .analysis.studies import limit_cycles, modes, stability_map
from .continuation import Branch, ContinuationError, IncompleteBranchWarning
from .gear import STUDY_PARAMETERS, Gear
from .parameters import ParameterError
from .tyres.registry import TYRES

__all__ = ["PARTS", "GearStudy", "ModelStudy", "StudyError", "StudyPart", "study"]

#: the parts of the study of one tyre model, in order: key -> title
PARTS: dict[str, str] = {
    "model": "model",
    "modes": "modes at the nominal point",
    "map_e_V": "stability map (e, V)",
    "map_e_F_z": "stability map (e, F_z)",
    "critical_speed": "critical speed at the nominal trail",
    "margins": "margins along e, V and F_z",
    "limit_cycles": "limit cycles along e at the nominal speed",
}

# the toolkit's own errors; anything else is a bug and is not caught
_STUDY_ERRORS = (ParameterError, ContinuationError, ValueError, RuntimeError)


class StudyError(RuntimeError):
    """A part of the study that has no answer in the given ranges (e.g. no Hopf point)."""


@dataclass
class StudyPart:
    """One part of the study of one tyre model.

    Attributes
    ----------
    key, title : str
        As in :data:`PARTS`.
    status : str
        ``"ok"``, ``"incomplete"`` (a result, but e.g. a cycle branch stopped
        short), ``"failed"`` (no result; see ``reason``) or ``"skipped"``.
    seconds : float
        Wall time of the part.
    result : Any
        What the part computed (see :func:`study`); None unless ok or incomplete.
    reason : str
        Why it failed, was skipped or is incomplete.
    notes : list of str
        Warnings raised while it ran (category: message).
    """

    key: str
    title: str
    status: str = "ok"
    seconds: float = 0.0
    result: Any = None
    reason: str = ""
    notes: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """True if the part has a result (complete or not)."""
        return self.status in ("ok", "incomplete")


@dataclass
class ModelStudy:
    """The study of one tyre model: its parts by key (:data:`PARTS`) and its total time."""

    tyre_model: str
    parts: dict[str, StudyPart] = field(default_factory=dict)
    seconds: float = 0.0

    def __getitem__(self, key: str) -> StudyPart:
        return self.parts[key]

    @property
    def failed(self) -> list[StudyPart]:
        """The parts that failed."""
        return [p for p in self.parts.values() if p.status == "failed"]


@dataclass
class GearStudy:
    """The result of :func:`study`.

    Attributes
    ----------
    gear : Gear
    models : dict
        Tyre model -> :class:`ModelStudy`.
    settings : dict
        The numerical settings used (grid, ntst, max_points, ...).
    seconds : float
        Total wall time.
    """

    gear: Gear
    models: dict[str, ModelStudy]
    settings: dict[str, Any]
    seconds: float = 0.0

    def __getitem__(self, tyre_model: str) -> ModelStudy:
        return self.models[tyre_model]

    def timings(self) -> pd.DataFrame:
        """One row per model and part: ``model``, ``part``, ``status``, ``seconds``, ``reason``."""
        rows = [
            {
                "model": m,
                "part": p.key,
                "title": p.title,
                "status": p.status,
                "seconds": p.seconds,
                "reason": p.reason,
            }
            for m, ms in self.models.items()
            for p in ms.parts.values()
        ]
        return pd.DataFrame(rows, columns=["model", "part", "title", "status", "seconds", "reason"])


# ----------------------------------------------------------------------------- the parts
def _critical_speed(model, gear: Gear) -> dict[str, Any]:
    # the model sits at the nominal point: straight running along V at the nominal trail
    e0 = gear.nominal["e"]
    bounds = gear.ranges["V"]
    br = equilibrium_branch(model, "V", bounds)
    hs = sorted(br.of_kind("H"), key=lambda s: s.params["V"])
    if not hs:
        lo, hi = bounds
        lam = np.linalg.eigvals(model.jac(model.equilibrium, {**model.params, "V": lo}))
        state = "unstable" if lam.real.max() > 0 else "stable"
        raise StudyError(
            f"no Hopf point along V in [{3.6 * lo:g}, {3.6 * hi:g}] km/h at e = {e0:g} m: "
            f"straight running is {state} over the whole range"
        )
    h = hs[0]
    return {
        "V": h.params["V"],
        "omega": float(h.data.get("omega", np.nan)),
        "l1": float(h.data.get("l1", np.nan)),
        "all": [s.params["V"] for s in hs],
        "branch": br,
    }


def _margins(model, gear: Gear, known: dict[str, Branch]) -> dict[str, Any]:
    """Hopf and divergence points along each study parameter through the nominal point.

    ``known`` holds branches of straight running already computed (by name), reused.
    """
    nominal = gear.nominal
    rows, points = [], []
    for name in STUDY_PARAMETERS:
        if name not in model.params:
            continue
        br = known.get(name) or equilibrium_branch(model, name, gear.ranges[name])
        row = {"parameter": name, "nominal": nominal[name]}
        for kind, kinds in (("hopf", ("H",)), ("divergence", ("BP", "LP"))):
            found = sorted(s.params[name] for k in kinds for s in br.of_kind(k))
            for k in kinds:
                for s in br.of_kind(k):
                    points.append(
                        {
                            "parameter": name,
                            "kind": k,
                            "value": s.params[name],
                            "omega": float(s.data.get("omega", np.nan)),
                            "l1": float(s.data.get("l1", np.nan)),
                        }
                    )
            if found:
                near = min(found, key=lambda v: abs(v - nominal[name]))
                row[f"nearest_{kind}"] = near
                row[f"{kind}_margin"] = near - nominal[name]
            else:
                row[f"nearest_{kind}"] = np.nan
                row[f"{kind}_margin"] = np.nan
        row["branch"] = br
        rows.append(row)
    lam = np.linalg.eigvals(model.jac(model.equilibrium))
    pts = pd.DataFrame(points, columns=["parameter", "kind", "value", "omega", "l1"])
    return {
        "table": pd.DataFrame(rows),
        "points": pts.sort_values(["parameter", "value"], ignore_index=True),
        "stable": bool(lam.real.max() < 0),
        "max_real": float(lam.real.max()),
    }


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges [i0, i1] of the contiguous True runs of a boolean array."""
    out, start = [], None
    for i, v in enumerate(mask):
        if v and start is None:
            start = i
        if not v and start is not None:
            out.append((start, i - 1))
            start = None
    if start is not None:
        out.append((start, len(mask) - 1))
    return out


def _bistable_ranges(model, branch: Branch, hopf_e: Sequence[float]) -> list[dict[str, Any]]:
    """The trail ranges where a stable cycle of ``branch`` coexists with stable straight running.

    Each end lies between a row inside the run and the row next to it; it is
    snapped to a located point (a fold LPC of the branch, a Hopf point of the
    equilibrium) in that interval, else left at the inside row (``"mesh"``).
    """
    df = branch.points
    e = df["e"].to_numpy(dtype=float)
    cyc = df["stable"].to_numpy(dtype=bool)
    x0 = model.equilibrium
    eq = np.array(
        [np.linalg.eigvals(model.jac(x0, {**model.params, "e": v})).real.max() < 0 for v in e]
    )
    exact = [(s.params["e"], "LPC") for s in branch.of_kind("LPC")]
    exact += [(v, "H") for v in hopf_e]
    out = []
    for i0, i1 in _runs(cyc & eq):
        ends = []
        for inside, outside in ((i0, i0 - 1), (i1, i1 + 1)):
            if not 0 <= outside < len(e):
                ends.append((e[inside], "branch end"))
                continue
            lo, hi = sorted((e[inside], e[outside]))
            cands = [c for c in exact if lo - 1e-12 <= c[0] <= hi + 1e-12]
            ends.append(
                min(cands, key=lambda c: abs(c[0] - e[inside])) if cands else (e[inside], "mesh")
            )
        (a, ka), (b, kb) = sorted(ends, key=lambda t: t[0])
        if b > a:
            out.append({"e_from": float(a), "from": ka, "e_to": float(b), "to": kb})
    return out


def _limit_cycles(model, gear: Gear, hopf_e: Sequence[float], **options) -> dict[str, Any]:
    branches = limit_cycles(model, "e", gear.ranges["e"], **options)
    tables, folds, bistable = [], [], []
    for k, br in enumerate(branches):
        t = cycle_table(br, ("psi",), "e")
        t.insert(0, "branch", k)
        tables.append(t)
        for s in br.of_kind("LPC"):
            folds.append(
                {
                    "branch": k,
                    "e": s.params["e"],
                    "psi_deg": float(t["psi_deg"].iloc[s.index]) if s.index >= 0 else np.nan,
                    "frequency_hz": float(t["frequency_hz"].iloc[s.index])
                    if s.index >= 0
                    else np.nan,
                }
            )
        for rng in _bistable_ranges(model, br, hopf_e):
            bistable.append({"branch": k, **rng})
    return {
        "branches": branches,
        "table": pd.concat(tables, ignore_index=True) if tables else pd.DataFrame(),
        "folds": pd.DataFrame(folds, columns=["branch", "e", "psi_deg", "frequency_hz"]),
        "bistable": pd.DataFrame(bistable, columns=["branch", "e_from", "from", "e_to", "to"]),
        "incomplete": [(k, br.stop_reason) for k, br in enumerate(branches) if not br.complete],
    }


# ----------------------------------------------------------------------------- the study
def study(
    gear: Gear,
    *,
    tyre_models: Sequence[str] | None = None,
    grid: tuple[int, int] = (25, 25),
    ntst: int = 20,
    max_points: int = 250,
    ds_max: float = 0.5,
    time_limit: float | None = 120.0,
    parts: Sequence[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> GearStudy:
    """Study the shimmy of a gear with each of its tyre models.

    Parameters
    ----------
    gear : Gear
        From :func:`shimmylib.load_gear`.
    tyre_models : sequence of str, optional
        Override the gear's list (e.g. ``("m",)`` for a quick run).
    grid : (int, int)
        Eigenvalue grid of both stability maps (trail, speed or load).
    ntst, max_points, ds_max
        Collocation mesh, branch length and largest step of the limit cycles.
    time_limit : float or None
        Wall-time limit (s) of each limit-cycle branch; a branch stopped by it
        is reported as incomplete.
    parts : sequence of str, optional
        The parts to compute (keys of :data:`PARTS`; default all). ``model``
        is always built.
    progress : callable, optional
        ``progress(message)`` before and after every part (which model, which
        part, time so far); e.g. ``print``.

    Returns
    -------
    GearStudy
        ``study[tyre_model][part].result`` is, per part: ``modes`` a
        DataFrame (:func:`shimmylib.modes`); ``map_e_V``, ``map_e_F_z`` a
        :class:`~shimmylib.StabilityMap`; ``critical_speed`` a dict (``V``,
        ``omega``, ``l1`` of the lowest Hopf point along V, ``all`` Hopf
        speeds, ``branch`` of straight running along V); ``margins`` a dict
        (``table`` of nearest Hopf and divergence points and signed margins
        per parameter, ``points`` of every one, ``stable`` at the nominal
        point); ``limit_cycles`` a dict
        (``branches``, ``table`` of amplitude and frequency, ``folds``,
        ``bistable`` ranges, ``incomplete`` branches; a closed branch between
        two Hopf points appears once, see :func:`shimmylib.limit_cycles`).
    """
    models = tuple(gear.tyre_models if tyre_models is None else tyre_models)
    wanted = set(PARTS if parts is None else parts) | {"model"}
    unknown = wanted - set(PARTS)
    if unknown:
        raise ValueError(f"unknown parts {sorted(unknown)}; the parts are {', '.join(PARTS)}")
    settings = {
        "grid": tuple(grid),
        "ntst": ntst,
        "max_points": max_points,
        "ds_max": ds_max,
        "time_limit": time_limit,
        "tyre_models": models,
    }
    say = progress or (lambda message: None)
    t_start = time.perf_counter()
    out = {tm: _study_model(gear, tm, wanted, settings, say, t_start) for tm in models}
    return GearStudy(gear, out, settings, time.perf_counter() - t_start)


def _study_model(
    gear: Gear,
    tm: str,
    wanted: set[str],
    settings: dict[str, Any],
    say: Callable[[str], None],
    t_start: float,
) -> ModelStudy:
    """Every part for one tyre model; a part that fails is recorded and the next one runs."""
    ms = ModelStudy(tm)
    t_model = time.perf_counter()
    bounds = gear.ranges
    grid = settings["grid"]

    def clock() -> str:
        return f"[{time.perf_counter() - t_start:7.1f} s] {tm}:"

    def run(key: str, fn: Callable[[], Any], skip: str = "") -> StudyPart:
        part = StudyPart(key, PARTS[key])
        ms.parts[key] = part
        if key not in wanted:
            part.status, part.reason = "skipped", "not asked for"
            return part
        if skip:
            part.status, part.reason = "skipped", skip
            say(f"{clock()} {part.title}: skipped ({skip})")
            return part
        say(f"{clock()} {part.title} ...")
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                part.result = fn()
            except _STUDY_ERRORS as exc:
                part.status = "failed"
                part.reason = f"{type(exc).__name__}: {exc}"
        part.seconds = time.perf_counter() - t0
        for w in caught:  # kept for the report, once each
            text = f"{w.category.__name__}: {w.message}"
            if text not in part.notes:
                part.notes.append(text)
            if issubclass(w.category, IncompleteBranchWarning) and part.status == "ok":
                part.status = "incomplete"
                part.reason = str(w.message)
        state = f"FAILED ({part.reason})" if part.status == "failed" else part.status
        say(f"{clock()} {part.title}: {state} in {part.seconds:.1f} s")
        return part

    built = run("model", lambda: gear.model(tm))
    model = built.result
    no_model = "" if built.ok else "the model could not be built"

    def needs(*names: str) -> str:
        if no_model:
            return no_model
        missing = [n for n in names if n not in model.params]
        return f"the {tm} tyre model does not depend on {', '.join(missing)}" if missing else ""

    run("modes", lambda: modes(model), no_model)
    run(
        "map_e_V",
        lambda: stability_map(model, ("e", *bounds["e"]), ("V", *bounds["V"]), grid=grid),
        needs("e", "V"),
    )
    run(
        "map_e_F_z",
        lambda: stability_map(model, ("e", *bounds["e"]), ("F_z", *bounds["F_z"]), grid=grid),
        needs("e", "F_z"),
    )
    speed = run("critical_speed", lambda: _critical_speed(model, gear), needs("e", "V"))
    known = {"V": speed.result["branch"]} if speed.status == "ok" else {}
    margins = run("margins", lambda: _margins(model, gear, known), no_model)
    linear = tm in TYRES and TYRES[tm].family == "string"
    skip = needs("e") or (
        f"{tm} is a linear (string) tyre model: its Hopf points start no limit cycles of "
        "bounded amplitude"
        if linear
        else ""
    )
    hopf_e: list[float] = []
    if margins.ok:
        pts = margins.result["points"]
        hopf_e = pts[(pts.parameter == "e") & (pts.kind == "H")]["value"].tolist()
    options = {k: settings[k] for k in ("ntst", "max_points", "ds_max", "time_limit")}
    run("limit_cycles", lambda: _limit_cycles(model, gear, hopf_e, **options), skip)
    ms.seconds = time.perf_counter() - t_model
    say(f"{clock()} done in {ms.seconds:.1f} s")
    return ms
