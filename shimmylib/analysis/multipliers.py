"""Floquet multipliers along a branch of limit cycles: how near each came to a bifurcation.

A cycle loses its stability, or changes its kind, when a non-trivial Floquet
multiplier crosses the unit circle. Where it crosses says what follows:

* a real multiplier through +1: a fold of cycles (LPC) or a branch point;
* a real multiplier through -1: a period doubling (PD), a cycle of twice the
  period is born;
* a complex pair across the circle at angle ``+-theta``: a Neimark-Sacker
  (NS) point, a torus is born and the motion gains a second frequency
  ``theta / (2 pi T)`` (quasi-periodic, or locked when ``theta / 2 pi`` is
  rational).

The continuation (:func:`shimmylib.continuation.cycles`) detects PD and NS
points where a test function changes sign between two points of the branch.
:func:`closest_approach` answers the complementary question for a branch on
which none was found: how close did the multipliers of each kind come to the
circle, where, and with which multiplier. A small distance on a coarse branch
is a reason to look again with finer steps; a large one says the crossing is
not there.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import continuation as cont
from ..continuation.cycle_problem import split_multipliers

__all__ = [
    "CROSSINGS",
    "Approach",
    "MultiplierApproach",
    "closest_approach",
    "crossing_kind",
    "hopf_limit_multipliers",
    "multipliers_on_mesh",
    "nontrivial_multipliers",
]

#: the kinds of crossing of the unit circle, by where the multiplier crosses
CROSSINGS = {
    "fold": "real multiplier through +1: fold of cycles (LPC) or branch point",
    "PD": "real multiplier through -1: period doubling",
    "NS": "complex pair across the unit circle: Neimark-Sacker (torus)",
}


def nontrivial_multipliers(branch: cont.Branch) -> list[np.ndarray]:
    """The Floquet multipliers of every row of a cycle branch, the trivial one removed.

    Parameters
    ----------
    branch : Branch
        A cycle branch (``branch.curve == "cycles"``).

    Returns
    -------
    list of ndarray
        Per row, the ``n - 1`` multipliers left when the one nearest +1 (the
        trivial multiplier, the phase shift along the orbit) is taken out.
    """
    if branch.curve != "cycles":
        raise ValueError(f"a cycle branch is needed, not a branch of {branch.curve}")
    if len(branch.eigenvalues) != len(branch.points):
        raise ValueError(
            f"the branch has {len(branch.points)} rows but {len(branch.eigenvalues)} sets of "
            "multipliers"
        )
    return [split_multipliers(np.asarray(m, dtype=complex))[0] for m in branch.eigenvalues]


def crossing_kind(multiplier: complex, angle_tol: float = 1e-3) -> str:
    """The crossing a multiplier would make on the unit circle: ``"fold"``, ``"PD"`` or ``"NS"``.

    Parameters
    ----------
    multiplier : complex
    angle_tol : float
        A multiplier within this angle (rad) of the positive real axis counts
        as real positive (``"fold"``), within it of the negative real axis as
        real negative (``"PD"``). The tolerance absorbs the tiny imaginary
        parts that rounding gives a double multiplier at +1 (a cycle near its
        Hopf point, or a fold); a true Neimark-Sacker pair that close to the
        real axis would be a strong resonance, not a torus.

    Returns
    -------
    str
        A key of :data:`CROSSINGS`.
    """
    theta = abs(float(np.angle(complex(multiplier))))
    if theta <= angle_tol:
        return "fold"
    if theta >= np.pi - angle_tol:
        return "PD"
    return "NS"


@dataclass(frozen=True)
class Approach:
    """The multiplier of one kind that came nearest the unit circle on a branch.

    Attributes
    ----------
    kind : str
        ``"fold"``, ``"PD"`` or ``"NS"`` (:data:`CROSSINGS`).
    row : int
        Row of ``branch.points``.
    params : dict
        The branch's continuation parameter(s) at that row.
    multiplier : complex
        The multiplier (for NS the one of the pair with positive imaginary part).
    modulus, angle : float
        ``|multiplier|`` and its argument in (-pi, pi] (rad).
    distance : float
        ``| |multiplier| - 1 |``, the distance to the unit circle.
    period : float
        Period of the cycle at that row (s).
    """

    kind: str
    row: int
    params: dict[str, float]
    multiplier: complex
    modulus: float
    angle: float
    distance: float
    period: float

    @property
    def second_frequency(self) -> float:
        """For NS: the frequency ``|angle| / (2 pi T)`` the torus would add (Hz, modulo
        ``1/T``); NaN for the other kinds."""
        if self.kind != "NS":
            return float("nan")
        return abs(self.angle) / (2 * np.pi * self.period)


@dataclass(frozen=True)
class MultiplierApproach:
    """How near the non-trivial Floquet multipliers of a branch came to the unit circle.

    Attributes
    ----------
    closest : Approach or None
        The nearest approach of any kind (None for a branch without rows or
        without non-trivial multipliers).
    by_kind : dict
        ``{"fold" | "PD" | "NS": Approach}``, the nearest approach of each kind
        that occurs on the branch (a kind with no multiplier on any row is
        absent).
    special : list of SpecialPoint
        The PD and NS points the continuation detected on the branch.
    rows : int
        Number of rows examined.
    """

    closest: Approach | None
    by_kind: dict[str, Approach]
    special: list[cont.SpecialPoint] = field(default_factory=list)
    rows: int = 0

    @property
    def found(self) -> bool:
        """True when the branch holds a detected PD or NS point."""
        return bool(self.special)

    def distance(self, kind: str) -> float:
        """The nearest distance to the circle of the multipliers of ``kind`` (inf if none)."""
        if kind not in CROSSINGS:
            raise ValueError(f"kind must be one of {', '.join(CROSSINGS)}, not {kind!r}")
        a = self.by_kind.get(kind)
        return float("inf") if a is None else a.distance


def closest_approach(
    branch: cont.Branch,
    *,
    rows: slice | list[int] | np.ndarray | None = None,
    angle_tol: float = 1e-3,
) -> MultiplierApproach:
    """The non-trivial Floquet multipliers nearest the unit circle along a cycle branch.

    Parameters
    ----------
    branch : Branch
        A cycle branch from :func:`shimmylib.continuation.cycles`; its
        ``eigenvalues`` hold the Floquet multipliers of each row.
    rows : slice, sequence of int or bool array, optional
        Only these rows (default all), e.g. to leave out the cycles of
        vanishing amplitude next to a Hopf point.
    angle_tol : float
        How near the real axis (rad) a multiplier counts as real
        (:func:`crossing_kind`).

    Returns
    -------
    MultiplierApproach
        The nearest approach overall and per kind of crossing, and the PD and
        NS points the continuation found on the branch.

    Notes
    -----
    The trivial multiplier (nearest +1) is removed on every row first. Near a
    Hopf point the cycle's amplitude vanishes and a second multiplier tends
    to +1, and at a fold of cycles one passes through +1: the ``"fold"``
    approach of such a branch is close to zero by construction, while its
    ``"PD"`` and ``"NS"`` approaches measure how far period doubling and
    torus bifurcations are.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> from shimmylib import continuation as cont
    >>> pts = pd.DataFrame({"mu": [0.0, 0.1], "period": [1.0, 1.0]})
    >>> mult = [np.array([1.0, 0.5, -0.8]), np.array([1.0, 0.4, -0.95])]
    >>> br = cont.Branch("cycles", ("mu",), pts, [], "done", mult)
    >>> a = closest_approach(br)
    >>> a.closest.kind, a.closest.row, round(a.closest.distance, 2)
    ('PD', 1, 0.05)
    """
    mus = nontrivial_multipliers(branch)
    idx = np.arange(len(mus))
    if rows is not None:
        idx = idx[rows]
    pts = branch.points
    names = [p for p in branch.parameters if p in pts]
    by_kind: dict[str, Approach] = {}
    for i in idx:
        i = int(i)
        period = float(pts["period"].iloc[i]) if "period" in pts else float("nan")
        for mu in mus[i]:
            # a pair is reported by its member in the upper half plane (the other
            # member of a pair split by rounding may be the trivial one removed)
            mu = complex(mu.real, abs(mu.imag))
            kind = crossing_kind(mu, angle_tol)
            d = abs(abs(mu) - 1.0)
            best = by_kind.get(kind)
            if best is None or d < best.distance:
                by_kind[kind] = Approach(
                    kind,
                    i,
                    {n: float(pts[n].iloc[i]) for n in names},
                    complex(mu),
                    float(abs(mu)),
                    float(np.angle(mu)),
                    float(d),
                    period,
                )
    closest = min(by_kind.values(), key=lambda a: a.distance) if by_kind else None
    special = [s for s in branch.special if s.kind in ("PD", "NS")]
    return MultiplierApproach(closest, dict(sorted(by_kind.items())), special, int(idx.size))


def hopf_limit_multipliers(hopf: cont.SpecialPoint) -> np.ndarray:
    """The non-trivial Floquet multipliers of the cycle of vanishing amplitude at a Hopf point.

    At the Hopf point the cycle shrinks to the equilibrium and its period to
    ``T = 2 pi / omega``; its multipliers tend to ``exp(lambda T)`` for the
    eigenvalues ``lambda`` of the Jacobian there. The critical pair
    ``+- i omega`` gives two multipliers at +1: one is the trivial multiplier
    (removed), the other the one that leaves +1 as the amplitude grows. A
    check of a cycle branch's multipliers next to its Hopf point that needs no
    periodic orbit, and so is independent of the collocation mesh.

    Parameters
    ----------
    hopf : SpecialPoint
        A Hopf point (kind ``"H"``) carrying its system and ``omega``.

    Returns
    -------
    ndarray
        The ``n - 1`` multipliers, largest modulus first.
    """
    if hopf.kind != "H" or hopf.system is None or "omega" not in hopf.data:
        raise ValueError("a Hopf point with its system and omega is needed")
    lam = np.linalg.eigvals(hopf.system.jac(np.asarray(hopf.x, float), hopf.params))
    mu = np.exp(lam * (2 * np.pi / float(hopf.data["omega"])))
    rest, _ = split_multipliers(mu)
    return rest[np.argsort(-np.abs(rest), kind="stable")]


def multipliers_on_mesh(
    branch: cont.Branch, row: int, *, ntst: int, ncol: int = 4, **options: Any
) -> np.ndarray:
    """The non-trivial multipliers of one cycle of a branch, solved again on another mesh.

    The orbit of ``row`` is corrected by collocation on ``ntst`` intervals of
    ``ncol`` points (Newton at the row's parameter values) and its Floquet
    multipliers are computed there. Comparing them with the branch's tells
    whether the branch's mesh resolves them: a fast, well-damped mode that the
    mesh does not resolve keeps a spurious multiplier of modulus near 1 (the
    Gauss collocation maps such a mode almost onto the unit circle), which a
    finer mesh moves towards zero.

    Parameters
    ----------
    branch : Branch
        A cycle branch carrying its system.
    row : int
        Row of ``branch.points``; its cycle must have a non-zero amplitude
        (not the Hopf point itself: use :func:`hopf_limit_multipliers`).
    ntst, ncol : int
        The other mesh.
    **options
        Other settings of :func:`shimmylib.continuation.cycles`, e.g.
        ``adapt=0`` for a uniform mesh (by default the mesh is adapted to the
        orbit).

    Returns
    -------
    ndarray
        The non-trivial multipliers on that mesh, largest modulus first.
    """
    if branch.system is None:
        raise ValueError("the branch carries no system (made by hand?)")
    pts = branch.points
    values = {n: float(pts[n].iloc[row]) for n in branch.parameters}
    sys = branch.system.replace(**values)
    t, X = branch.orbit(row, n_per_interval=8)
    name = branch.parameters[0]
    v = values[name]
    h = 1e-6 * (1.0 + abs(v))
    one = cont.cycles(sys, (t, X), name, (v, v + h), ntst=ntst, ncol=ncol, max_points=2,
                      direction="+", **options)  # fmt: skip
    rest = nontrivial_multipliers(one)[0]
    return rest[np.argsort(-np.abs(rest), kind="stable")]
