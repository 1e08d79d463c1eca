"""Results of a continuation: a Branch of points and its special points."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

if TYPE_CHECKING:
    from .ode import ODE

__all__ = ["Branch", "SpecialPoint", "KINDS"]

KINDS = {
    "LP": "fold (limit point)",
    "H": "Hopf",
    "BP": "branch point",
    "LPC": "fold of cycles",
    "PD": "period doubling",
    "NS": "Neimark-Sacker",
    "GH": "generalised Hopf (Bautin)",
    "BT": "Bogdanov-Takens",
    "ZH": "zero-Hopf",
    "CP": "cusp",
    "LPPD": "fold-flip (fold and period doubling of cycles)",
    "PDNS": "flip-Neimark-Sacker",
    "LPNS": "fold-Neimark-Sacker",
    "NSNS": "double Neimark-Sacker",
    "R1": "1:1 resonance",
    "R2": "1:2 resonance",
    "R3": "1:3 resonance",
    "R4": "1:4 resonance",
    "UZ": "user point",
}


@dataclass
class SpecialPoint:
    """A special point met on a branch.

    Attributes
    ----------
    kind : str
        One of ``LP, H, BP, LPC, PD, NS, GH, BT, ZH, CP, UZ`` or, on curves of
        cycle bifurcations, ``LPPD, PDNS, LPNS, NSNS, R1, R2, R3, R4`` (see
        :data:`KINDS`).
    params : dict
        All parameter values at the point (an independent copy).
    x : ndarray
        State (for cycles: the state at phase zero).
    data : dict
        Extra data: ``omega`` and ``l1`` for Hopf points, ``multipliers`` and the
        orbit for cycle points, tangent vectors and residuals.
    index : int
        Row of the point in ``Branch.points``.
    system : ODE or None
        The system the point belongs to (the ``sys`` of the function that found
        it), so that the point alone is enough to continue from it; None for a point
        made by hand.  Not part of the repr or of comparisons.
    """

    kind: str
    params: dict[str, float]
    x: np.ndarray
    data: dict[str, Any] = field(default_factory=dict)
    index: int = -1
    system: ODE | None = field(default=None, repr=False, compare=False)

    def describe(self, names: tuple[str, ...] = ()) -> str:
        """One line: kind, parameter values and the headline data."""
        ps = ", ".join(f"{k} = {self.params[k]:.10g}" for k in names if k in self.params)
        extra = []
        for key in ("omega", "l1", "period", "residual"):
            if key in self.data and self.data[key] is not None:
                extra.append(f"{key} = {self.data[key]:.6g}")
        if "multiplier" in self.data:
            extra.append(f"multiplier = {self.data['multiplier']:.6g}")
        return f"{self.kind:>3}  {ps}" + ("  (" + ", ".join(extra) + ")" if extra else "")

    def __repr__(self) -> str:
        ps = ", ".join(f"{k}={v:.6g}" for k, v in list(self.params.items())[:4])
        return f"SpecialPoint(kind={self.kind!r}, {ps}, index={self.index})"


class IncompleteBranchWarning(UserWarning):
    """A branch stopped before it reached a bound or the point it was expected to end at.

    Its ``stop_reason`` begins with ``incomplete:`` and says what to try.
    """


class Branch:
    """A computed branch: points, special points and why it stopped.

    Attributes
    ----------
    points : pandas.DataFrame
        One row per point: every parameter, every state, ``stable``, ``residual``,
        ``special`` (kind or ""), and for cycles ``period``, ``max_<s>``, ``min_<s>``.
    special : list of SpecialPoint
        In the order the branch met them.
    stop_reason : str
        Why the branch ended.
    curve : str
        "equilibria", "cycles", "Hopf curve", "fold curve", "LPC curve",
        "PD curve" or "NS curve".
    parameters : tuple of str
        The continuation parameter(s).
    eigenvalues : list of ndarray
        Per point: eigenvalues (equilibria, curves) or Floquet multipliers (cycles).
    states : list of str
        The state names of the system.
    system : ODE or None
        The system the branch was computed for (None for a branch made by hand);
        each of its special points carries the same ``system``.
    hopf_ends : list of dict
        Cycle branches: the parameter values of each Hopf point the branch ran
        into (its amplitude back at zero), one per direction that did; empty
        otherwise.
    notes : list of str
        What the run changed on its way, with where: e.g. a cycle branch that
        stalled on a coarse mesh and went on with twice the mesh intervals.
    """

    def __init__(
        self,
        curve: str,
        parameters: tuple[str, ...],
        points: pd.DataFrame,
        special: list[SpecialPoint],
        stop_reason: str,
        eigenvalues: list[np.ndarray] | None = None,
        orbits: list[Any] | None = None,
        states: list[str] | None = None,
        system: ODE | None = None,
    ) -> None:
        self.curve = curve
        self.parameters = tuple(parameters)
        self.points = points
        self.special = special
        if "incomplete: " in stop_reason and not stop_reason.startswith("incomplete: "):
            # one direction of a two-way run stopped short: the branch is incomplete
            stop_reason = "incomplete: " + stop_reason.replace("incomplete: ", "")
        self.stop_reason = stop_reason
        self.eigenvalues = eigenvalues or []
        self._orbits = orbits or []
        self.states = list(states or [])
        self.system = system
        self.hopf_ends: list[dict[str, float]] = []
        self.notes: list[str] = []

    def __len__(self) -> int:
        return len(self.points)

    @property
    def complete(self) -> bool:
        """False when the stop reason says the branch is incomplete (``incomplete: ...``)."""
        return not self.stop_reason.startswith("incomplete:")

    def of_kind(self, kind: str) -> list[SpecialPoint]:
        """The special points of one kind, in branch order."""
        return [s for s in self.special if s.kind == kind]

    @property
    def orbits(self) -> list[Any]:
        """Cycle branches: the periodic orbit of every row (``Orbit`` objects with
        ``T``, ``tau``, ``U``, ``sample()`` and ``orbit(t)`` evaluating the states at
        times ``t`` from the collocation polynomials)."""
        return list(self._orbits)

    def orbit(self, i: int, n_per_interval: int = 8) -> tuple[np.ndarray, np.ndarray]:
        """Time samples and states ``(t, X)`` of the cycle at row ``i`` (cycles only).

        ``X`` has shape ``(len(t), n)`` and covers one period from ``t = 0``.
        """
        if not self._orbits:
            raise ValueError("orbit() is only available on cycle branches")
        return self._orbits[i].sample(n_per_interval)

    def summary(self) -> str:
        """A readable multi-line summary."""
        lines = [f"Branch of {self.curve} in {', '.join(self.parameters)}"]
        df = self.points
        for name in self.parameters:
            if len(df) and name in df:
                lines.append(
                    f"  {name} from {df[name].iloc[0]:.8g} to {df[name].iloc[-1]:.8g} "
                    f"(range [{df[name].min():.8g}, {df[name].max():.8g}])"
                )
        lines.append(f"  {len(df)} points; stopped: {self.stop_reason}")
        lines += [f"  note: {n}" for n in self.notes]
        if self.special:
            lines.append("  special points:")
            for k, s in enumerate(self.special):
                lines.append(f"   [{k}] " + s.describe(self.parameters) + f"  row {s.index}")
        else:
            lines.append("  no special points")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()

    def __repr__(self) -> str:
        return self.summary()
