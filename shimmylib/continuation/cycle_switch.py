"""Branch switching on cycle branches: period doubling (PD) and branch points (BP).

At a PD point the cycle of period T has a Floquet multiplier -1 with an
eigenfunction v(t) that changes sign over one period, v(t + T) = -v(t).  Traversed
twice, the cycle is a cycle of period 2T with v periodic on it: there the
period-doubled branch crosses the doubled original transversally, along v with no
first-order change of period or parameter, so the new branch starts from the
doubled orbit along (v, 0, 0) -- as a branch of cycles starts from a Hopf point
along the critical eigenvector.

At a branch point of cycles the Jacobian of the periodic problem loses rank: its
null space holds the tangent of the branch computed and one more direction.  The
other branch starts along the null vector orthogonal to the first tangent (AUTO
and MatCont do the same); the arclength step along it meets the other branch and
not the first one, which leaves the start to second order.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._engine import Rec
from ._systems import Params
from .branch import SpecialPoint
from .collocation import Orbit
from .cycle_linear import boundary_operator, null_vectors
from .cycle_problem import CycleProblem, split_multipliers
from .ode import ODE, ContinuationError

__all__ = ["period_doubled_start", "branch_point_direction"]


def _problem_at(sys: ODE, pm: Params, orb: Orbit) -> tuple[CycleProblem, np.ndarray]:
    prob = CycleProblem(sys, pm, orb.col.N, orb.col.m, orb.tau, orb.T, {}, adapt=0)
    y = prob.pack(orb.U, orb.T, np.zeros(prob.npar))
    prob.set_reference(y)
    return prob, y


def period_doubled_start(
    sys: ODE, pm: Params, point: SpecialPoint
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The doubled orbit of a PD point and its direction into the new branch.

    Returns
    -------
    tau, U, V, T2
        The mesh (2 N intervals: the point's mesh once for each period), the
        nodal values of the cycle traversed twice, those of the PD eigenfunction
        over both periods (v, then -v), and the period 2 T.
    """
    orb = point.data.get("orbit")
    if not isinstance(orb, Orbit):
        raise ContinuationError("the PD point carries no orbit; recompute it with cont.cycles")
    rest, _ = split_multipliers(np.asarray(point.data.get("multipliers", [])))
    if rest.size == 0 or np.min(np.abs(rest + 1.0)) > 1e-3:
        near = rest[np.argmin(np.abs(rest + 1.0))] if rest.size else None
        raise ContinuationError(
            f"the point is not a period doubling: its multiplier nearest -1 is {near!r}"
        )
    prob, y = _problem_at(sys, pm, orb)
    blk = prob._eval(y, True)[7]
    v, _ = null_vectors(boundary_operator(prob.col, blk, -1.0))
    V = v.reshape(prob.col.nnodes, prob.n)
    tau2 = np.concatenate([0.5 * orb.tau, 0.5 + 0.5 * orb.tau[1:]])
    U2 = np.concatenate([orb.U, orb.U[1:]])
    V2 = np.concatenate([V, -V[1:]])
    U2[-1], V2[-1] = U2[0], V2[0]
    return tau2, U2, V2, 2.0 * orb.T


def branch_point_direction(
    sys: ODE, pm: Params, point: SpecialPoint
) -> tuple[np.ndarray, np.ndarray]:
    """The unknowns at a BP of cycles (on its orbit's mesh) and the other branch's
    direction."""
    orb = point.data.get("orbit")
    d: dict[str, Any] | None = point.data.get("direction")
    if not isinstance(orb, Orbit) or d is None:
        raise ContinuationError(
            "the BP point carries no orbit or tangent: a branch point of cycles from "
            "cont.cycles is needed"
        )
    if d["name"] != pm.names[0]:
        raise ContinuationError(
            f"the branch point was found in {d['name']!r}: switch branches in that "
            f"parameter, not {pm.names[0]!r}"
        )
    prob, y = _problem_at(sys, pm, orb)
    # the first branch's tangent in this problem's scaled unknowns
    t1 = np.concatenate([np.ravel(d["U"]), [d["T"] / prob.T0], [d["p"] / pm.scale[0]]])
    fac = prob.factor(y, prob.weights * t1)
    rng = np.random.default_rng(0)
    phi = rng.standard_normal(prob.nvar)
    for _ in range(3):  # inverse iteration: [[G_y], [W t1]] is singular at the point
        phi = fac.solve(phi)
        phi /= np.sqrt(phi @ (prob.weights * phi))
    return y, phi


def switch_record(prob: CycleProblem, y: np.ndarray, t: np.ndarray, kind: str) -> Rec:
    """The start of a switched branch (its own branch point is not reported again)."""
    t = t / np.sqrt(t @ (prob.weights * t))
    return Rec(y, t, {}, extra={"switch": kind})
