"""Period doubling and torus bifurcations along the shimmy cycles: the settings of the page.

The page *Period doubling and torus bifurcations in shimmy?* follows the
Floquet multipliers of limit cycle branches of the trailing wheel with lateral
flexibility and asks whether one of them crosses the unit circle at -1
(period doubling, PD) or as a complex pair (Neimark-Sacker, NS). This module
holds what is particular to that question:

* :data:`FIG_6_15` and :data:`SWEEP`, the branches: the trail branches of
  Fig. 6.15 at 150 km/h (models mct and mctr, ``k_psi`` = 20 kN m/rad, 2 %
  structural damping), and branches through the cycle of Fig. 6.17
  (``e`` = 0.1 m) in the speed, up to twice the thesis's highest, and in the
  yaw stiffness, into the cycles of large amplitude;
* the collocation meshes (:attr:`Case.ntst`, :data:`MESH`): coarse, uniform
  and checked, by :func:`hopf_limit_check` on every branch and by
  :func:`mesh_check` where the multipliers come nearest the circle;
* :func:`run_case`, the cycle branches of one case from its Hopf points, with
  :func:`shimmylib.analysis.multipliers.closest_approach` of each;
* :func:`half_period_symmetry`, the test that the cycles are symmetric
  (``x(t + T/2) = -x(t)``), which decides which crossings are generic.

The numerics are the toolkit's (:mod:`shimmylib.continuation`,
:mod:`shimmylib.analysis.multipliers`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import continuation as cont
from ..analysis.multipliers import (
    MultiplierApproach,
    closest_approach,
    crossing_kind,
    hopf_limit_multipliers,
    multipliers_on_mesh,
    nontrivial_multipliers,
)
from .chapter5 import hopf_points, limit_cycle_branch, shimmy_model

__all__ = [
    "FIG_6_15",
    "MESH",
    "SWEEP",
    "Case",
    "CaseResult",
    "half_period_symmetry",
    "hopf_limit_check",
    "mesh_check",
    "run_case",
    "unstable_pairs",
]

KMH = 1 / 3.6

#: the collocation settings of every branch of the page besides its number
#: of intervals: 4 Gauss points per interval on a uniform mesh (no adaptation:
#: the cycles are nearly harmonic) and long steps. The mesh has to damp the
#: contact patch's lateral mode (near 1.7 kHz, more than a hundred
#: oscillations per shimmy period): on a mesh that does not resolve it, the
#: Gauss collocation maps that mode almost onto the unit circle (its stability
#: function tends to modulus 1 far out along the imaginary axis) and a
#: spurious multiplier appears near the circle.
MESH: dict[str, Any] = {"ncol": 4, "adapt": 0, "ds": 0.1, "cos_min": 0.5, "grow": 2.0}


@dataclass(frozen=True)
class Case:
    """One family of cycle branches: a model, a continuation parameter and its range.

    Attributes
    ----------
    key : str
        Short name (table rows, figure panels).
    label : str
        What it is, for the page.
    tyre : {"mct", "mctr"}
        Tyre model, on the suspension with lateral flexibility.
    parameter : str
        Continuation parameter (``"e"``, ``"V"`` or ``"k_psi"``).
    bounds : (float, float)
        Its range, SI.
    values : dict
        The other parameters that differ from the thesis baseline, SI.
    ntst : int
        Mesh intervals. 30 keep the spurious multiplier of the contact mode
        of mct below the physical ones at moderate amplitudes, 20 that of
        mctr (whose contact mode is better damped); the cycles of large
        amplitude (the yaw stiffness branch) need 48.
    ds_max, max_points
        Largest step (a fraction of the range, see
        :func:`shimmylib.continuation.cycles`) and most points per branch.
    options : dict
        Other continuation settings, over :data:`MESH`.
    """

    key: str
    label: str
    tyre: str
    parameter: str
    bounds: tuple[float, float]
    values: dict[str, float] = field(default_factory=dict)
    ntst: int = 30
    ds_max: float = 0.25
    max_points: int = 60
    options: dict[str, Any] = field(default_factory=dict)


_BASE = {"zeta_s": 0.02, "k_psi": 20e3}
_LONG = {"ds": 0.2, "cos_min": 0.3, "grow": 3.0}  # the trail branches take longer steps

#: the trail branches of Fig. 6.15 at 150 km/h, where the thesis finds the
#: belt's effect largest (e from 0 to 0.45 m, k_psi = 20 kN m/rad)
FIG_6_15 = (
    Case("mct-e", "mct along e at 150 km/h (Fig. 6.15)", "mct", "e", (0.0, 0.45),
         {**_BASE, "V": 150 * KMH}, ntst=30, ds_max=2.0, options=_LONG),
    Case("mctr-e", "mctr along e at 150 km/h (Fig. 6.15)", "mctr", "e", (0.0, 0.45),
         {**_BASE, "V": 150 * KMH}, ntst=20, ds_max=2.0, options=_LONG),
)  # fmt: skip

#: branches through the cycle of Fig. 6.17 (e = 0.1 m, k_psi = 20 kN m/rad):
#: the speed up to 300 km/h, and the yaw stiffness at 150 km/h down to
#: 17 kN m/rad, where the yaw amplitude approaches 10 deg
SWEEP = (
    Case("mct-V", "mct along V to 300 km/h, e = 0.1 m", "mct", "V", (50 * KMH, 300 * KMH),
         {**_BASE, "e": 0.1}, ntst=30),
    Case("mct-k", "mct along k_psi, e = 0.1 m, 150 km/h", "mct", "k_psi", (17e3, 40e3),
         {**_BASE, "e": 0.1, "V": 150 * KMH}, ntst=48, max_points=80),
)  # fmt: skip


@dataclass
class CaseResult:
    """The cycle branches of a case and how near their multipliers came to the circle.

    Attributes
    ----------
    case : Case
    model : TrailingWheel
    hopf : list of SpecialPoint
        The Hopf points of straight running in the case's range.
    branches : list of Branch
        One per Hopf point not already reached as the end of an earlier branch.
    approaches : list of MultiplierApproach
        :func:`~shimmylib.analysis.multipliers.closest_approach` of each branch.
    starts : list of SpecialPoint
        The Hopf point each branch starts from.
    """

    case: Case
    model: Any
    hopf: list[cont.SpecialPoint]
    branches: list[cont.Branch]
    approaches: list[MultiplierApproach]
    starts: list[cont.SpecialPoint]


def run_case(case: Case) -> CaseResult:
    """The Hopf points of a case and the cycle branches born at them.

    Each branch starts at a Hopf point and runs until it returns to straight
    running at another Hopf point or reaches the range's bound; a Hopf point
    reached as the end of an earlier branch starts no new one.

    Parameters
    ----------
    case : Case

    Returns
    -------
    CaseResult
    """
    name, (lo, hi) = case.parameter, case.bounds
    values = dict(case.values)
    values[name] = lo
    model = shimmy_model(case.tyre, lateral=True, **values)
    hs = hopf_points(model, name, case.bounds)
    branches, approaches, starts, ends = [], [], [], []
    tol = 1e-4 * (hi - lo)
    for h in hs:
        if any(abs(h.params[name] - x) < tol for x in ends):
            continue
        opts = {**MESH, **case.options, "ds_max": case.ds_max, "max_points": case.max_points}
        br = limit_cycle_branch(model, h, name, case.bounds, ntst=case.ntst, **opts)
        ends.append(br.hopf_ends[-1][name] if br.hopf_ends else br.points[name].iloc[-1])
        branches.append(br)
        approaches.append(closest_approach(br))
        starts.append(h)
    return CaseResult(case, model, hs, branches, approaches, starts)


def hopf_limit_check(branch: cont.Branch, hopf: cont.SpecialPoint) -> tuple[float, float]:
    """The branch's leading multiplier at its Hopf point against the exact limit.

    Row 0 of a branch started at ``hopf`` is the cycle of zero amplitude, whose
    multipliers are ``exp(lambda T)`` exactly
    (:func:`~shimmylib.analysis.multipliers.hopf_limit_multipliers`). After
    the one at +1, the largest modulus of both is compared: a mesh that
    leaves a fast mode unresolved shows it as a spurious modulus above the
    physical one.

    Returns
    -------
    (float, float)
        The exact and the computed modulus.
    """
    exact = np.sort(np.abs(hopf_limit_multipliers(hopf)))[::-1]
    comp = np.sort(np.abs(nontrivial_multipliers(branch)[0]))[::-1]
    # the multiplier at +1 of the critical pair leads both lists
    return float(exact[1]), float(comp[1])


def _nearest(mu: np.ndarray, kind: str | None) -> complex:
    """The multiplier nearest the unit circle among those of ``kind`` (all but +1 if None)."""
    mu = mu[np.abs(mu - 1.0) > 1e-3]
    if kind is not None:
        mu = np.array([m for m in mu if crossing_kind(m) == kind], dtype=complex)
    if not mu.size:
        return complex("nan")
    m = complex(mu[np.argmin(np.abs(np.abs(mu) - 1.0))])
    return complex(m.real, abs(m.imag))


def mesh_check(
    branch: cont.Branch, row: int, factor: float = 2, kind: str | None = "NS", **options: Any
) -> tuple[complex, complex]:
    """The multiplier nearest the unit circle at one row, on the branch's mesh and another.

    Parameters
    ----------
    branch : Branch
        A cycle branch of :func:`run_case`.
    row : int
        A row with a cycle of non-zero amplitude.
    factor : float
        The other mesh has ``factor`` times the branch's intervals (adapted to
        the orbit unless ``options`` say otherwise); ``factor < 1`` gives a
        coarser one.
    kind : {"NS", "PD", "fold"} or None
        Compare the multipliers of this kind of crossing
        (:func:`~shimmylib.analysis.multipliers.crossing_kind`); None: all but
        those at +1.
    **options
        Passed to :func:`~shimmylib.analysis.multipliers.multipliers_on_mesh`.

    Returns
    -------
    (complex, complex)
        The multiplier of that kind nearest the circle (upper half plane), on
        the branch's mesh and on the other one.
    """
    col = branch.orbits[row].col
    other = multipliers_on_mesh(
        branch, row, ntst=max(4, int(round(factor * col.N))), ncol=col.m, **options
    )
    return _nearest(nontrivial_multipliers(branch)[row], kind), _nearest(other, kind)


def half_period_symmetry(branch: cont.Branch, row: int, n: int = 64) -> float:
    """``max |x(t + T/2) + x(t)|``, relative to each state's amplitude, over one cycle.

    Zero for a cycle that is symmetric under the left-right reflection of the
    trailing wheel (every state changes sign) half a period later. For such a
    cycle the monodromy matrix is the square of the half-period map followed
    by the reflection, so every multiplier is the square of one of that map's
    eigenvalues: a single real multiplier cannot be negative, and period
    doubling needs a pair of that map's eigenvalues at +-i, two conditions at
    once, while a Neimark-Sacker pair or a multiplier through +1 (a fold, or
    the pitchfork that breaks the symmetry) needs one.

    Parameters
    ----------
    branch : Branch
    row : int
    n : int
        Samples over the period.

    Returns
    -------
    float
    """
    orb = branch.orbits[row]
    t = np.linspace(0.0, orb.T, n, endpoint=False)
    a = orb(t)
    b = orb((t + orb.T / 2) % orb.T)
    scale = np.max(np.abs(a), axis=0)
    scale = np.where(scale > 0, scale, 1.0)
    return float(np.max(np.abs(a + b) / scale))


def unstable_pairs(
    tyre: str, e: np.ndarray, speeds: np.ndarray, k_psi: np.ndarray, **values: float
) -> np.ndarray:
    """The number of oscillatory modes of straight running that are unstable, on a grid.

    A torus bifurcation of shimmy is typically organised by a double Hopf point, where
    two oscillatory modes lose stability together; near one, both modes are
    unstable over a region of the parameters. This counts them.

    Parameters
    ----------
    tyre : {"mct", "mctr"}
        On the suspension with lateral flexibility.
    e, speeds, k_psi : ndarray
        Grid values (m, m/s, N m/rad).
    **values : float
        Other parameters (default 2 % structural damping).

    Returns
    -------
    ndarray of int, shape (len(speeds), len(k_psi), len(e))
        Eigenvalue pairs with positive real part.
    """
    values.setdefault("zeta_s", 0.02)
    model = shimmy_model(tyre, lateral=True, **values)
    names = list(getattr(model, "param_names", model.params))
    base = np.array([model.params[n] for n in names])
    e = np.asarray(e, dtype=float)
    X = np.repeat(model.equilibrium[:, None], e.size, axis=1)
    out = np.zeros((len(speeds), len(k_psi), e.size), dtype=int)
    for i, v in enumerate(speeds):
        for j, k in enumerate(k_psi):
            P = np.repeat(base[:, None], e.size, axis=1)
            P[names.index("e")] = e
            P[names.index("V")] = v
            P[names.index("k_psi")] = k
            lam = np.linalg.eigvals(model.jac_batch(X, P))
            out[i, j] = np.sum((lam.real > 0) & (lam.imag > 0), axis=1)
    return out
