"""Branches of periodic orbits by orthogonal collocation, with Floquet multipliers.

This module starts a branch (from a Hopf point, a point of a cycle branch or a
sampled orbit) and assembles the result; the collocation problem itself, with its
Floquet multipliers, is :class:`~.cycle_problem.CycleProblem`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ._engine import Options, Rec, both_ways, correct, tangent
from ._systems import Params, check_bounds, check_user_points
from .branch import Branch, SpecialPoint
from .collocation import Orbit
from .cycle_problem import CycleProblem, cycle_row
from .cycle_switch import branch_point_direction, period_doubled_start, switch_record
from .ode import ODE, ContinuationError
from .settings import CYCLES, ContinuationSettings, resolve

# CycleProblem moved to .cycle_problem; it is still importable from here.
__all__ = ["cycles", "CycleProblem"]


def _limit(prob: CycleProblem, max_period: float | None, made: list) -> CycleProblem:
    if max_period is not None:
        prob.max_period = float(max_period)
    made.append(prob)  # every problem of the run, for the Hopf points the branch ends at
    return prob


def _orbit_input(sys: ODE, orbit: Any) -> tuple[np.ndarray, np.ndarray]:
    try:
        t, X = orbit
    except (TypeError, ValueError):
        raise ContinuationError(
            "start must be a Hopf SpecialPoint, a cycle SpecialPoint, or a pair (t, X) "
            "covering one period"
        ) from None
    t = np.asarray(t, dtype=float)
    X = np.asarray(X, dtype=float)
    n = sys.n if sys.n is not None else (X.shape[1] if X.shape[0] == t.size else X.shape[0])
    if X.shape == (n, t.size) and X.shape != (t.size, n):
        X = X.T
    if X.shape != (t.size, n):
        raise ContinuationError(f"orbit X has shape {X.shape}; expected ({t.size}, {n})")
    sys.check_state(X[0], "the orbit's state")
    if t.size < 8 or not np.all(np.diff(t) > 0):
        raise ContinuationError("orbit times must be increasing, with at least 8 samples")
    if not np.all(np.isfinite(X)):
        raise ContinuationError("the orbit X contains non-finite values")
    swing = np.ptp(X, axis=0)
    if not np.any(swing > 1e-12 * max(1.0, float(np.abs(X).max()))):
        raise ContinuationError(
            "the orbit X is constant (an equilibrium, not a cycle): start from a Hopf point "
            "or from one period of an oscillation"
        )
    return t, X


def cycles(
    sys: ODE,
    start: SpecialPoint | tuple[np.ndarray, np.ndarray],
    name: str,
    bounds: tuple[float, float],
    *,
    amplitude: float | None = None,
    max_period: float | None = None,
    direction: str | None = None,
    user_points: Mapping[str, Sequence[float]] | None = None,
    switch: bool = True,
    settings: ContinuationSettings | None = None,
    **overrides: Any,
) -> Branch:
    """Continue a branch of periodic orbits in one parameter.

    Parameters
    ----------
    sys : ODE
    start : SpecialPoint or (t, X)
        A Hopf point ("H") of an equilibrium branch; a point of a cycle branch; or a
        user orbit sampled over one period, ``t`` (m,) and ``X`` (m, n), e.g. from a
        simulation, at ``sys.params``.  From a period doubling ("PD") of a cycle
        branch the period-doubled branch starts (period twice that at the point,
        on twice its mesh intervals, along the critical Floquet eigenfunction);
        from a branch point of cycles ("BP") the other branch through it starts,
        both ways.
    name : str
        The continuation parameter.
    bounds : (lo, hi)
        Inclusive parameter bounds.
    amplitude : float, optional
        Initial step from a Hopf point (default ``ds``), in state units.
    max_period : float, optional
        Stop when the period exceeds this.  Independently, the branch stops when the
        period keeps growing while the parameter stays fixed (a homoclinic orbit).
    direction : {"both", "+", "-"}, optional
        From a Hopf point the branch runs away from it; otherwise both ways.
    user_points : dict, optional
        ``{name: [v, ...]}`` parameter values to land on (kind "UZ").
    switch : bool, optional
        False continues the family of the PD or BP point itself instead of
        switching to the branch it starts.
    settings : ContinuationSettings, optional
        Step control, Newton, detection and the collocation mesh (``ntst``
        intervals of ``ncol`` collocation points, re-distributed every ``adapt``
        points).  Default :data:`~shimmylib.continuation.CYCLES`.
    **overrides
        Any setting by name (``ntst=80, max_points=50, ds_max=0.5, ...``), taking
        precedence over ``settings``.

    Returns
    -------
    Branch
        ``points`` has ``period`` and ``max_<s>``/``min_<s>`` for each state;
        ``eigenvalues`` holds the Floquet multipliers; ``orbit(i)`` samples a cycle;
        ``system`` is ``sys``.
    """
    cfg = resolve(settings, CYCLES, overrides, mesh=True)
    opts = cfg.options()
    ntst, ncol, adapt = cfg.ntst, cfg.ncol, cfg.adapt
    sys.check_param(name)
    if isinstance(start, SpecialPoint):
        base = dict(start.params)
    else:
        base = dict(sys.params)
    bnds = check_bounds(sys, [name], {name: bounds}, base)
    ups = check_user_points(user_points, [name])
    pm = Params(sys, base, [name], bnds)
    tau0 = np.linspace(0.0, 1.0, ntst + 1)
    made: list[CycleProblem] = []

    if isinstance(start, SpecialPoint) and start.kind == "H":
        x = sys.check_state(start.x, "the Hopf point's x")
        if "q" not in start.data or "omega" not in start.data:
            raise ContinuationError("the Hopf point carries no eigenvector; recompute it")
        fx = sys.f(x, base)
        if np.max(np.abs(fx)) > 1e-6 * (1 + np.max(np.abs(sys.jac(x, base)))) * (
            1 + np.max(np.abs(x))
        ):
            raise ContinuationError("the start point is not an equilibrium at its parameters")
        omega, q = float(start.data["omega"]), np.asarray(start.data["q"])
        T0 = 2 * np.pi / omega

        def make() -> CycleProblem:
            return _limit(
                CycleProblem(sys, pm, ntst, ncol, tau0, T0, ups, adapt, True), max_period, made
            )

        def start_fn(prob: CycleProblem) -> Rec:
            col = prob.col
            th = 2 * np.pi * col.nodes_tau(prob.tau)
            prof = np.real(q[None, :] * np.exp(1j * th)[:, None])
            y0 = prob.pack(np.tile(x, (col.nnodes, 1)), T0, [0.0])
            t0 = np.concatenate([prof.ravel(), [0.0], [0.0]])
            t0 /= np.sqrt(t0 @ (prob.weights * t0))
            return Rec(y0, t0, {})

        if amplitude is not None:
            opts.ds = float(amplitude)
        direction = direction or "+"
        recs, why, prob = both_ways(make, start_fn, opts, direction)
        return _branch(sys, pm, recs, why, made)

    if not isinstance(switch, bool):
        raise ContinuationError(f"switch must be True or False, got {switch!r}")
    if isinstance(start, SpecialPoint) and start.kind == "PD" and switch:
        tau2, U2, V2, T2 = period_doubled_start(sys, pm, start)
        m_pd = start.data["orbit"].col.m
        if ncol != m_pd:
            raise ContinuationError(
                f"a period-doubled branch keeps the PD orbit's ncol = {m_pd}; got ncol = {ncol}"
            )

        def make_pd() -> CycleProblem:
            N2 = tau2.size - 1
            return _limit(CycleProblem(sys, pm, N2, ncol, tau2, T2, ups, adapt), max_period, made)

        def start_pd(prob: CycleProblem) -> Rec:
            y0 = prob.pack(U2, T2, np.zeros(1))
            t0 = np.concatenate([V2.ravel(), [0.0, 0.0]])
            return switch_record(prob, y0, t0, "PD")

        if amplitude is not None:
            opts.ds = float(amplitude)
        recs, why, prob = both_ways(make_pd, start_pd, opts, direction or "+")
        return _branch(sys, pm, recs, why, made)

    if isinstance(start, SpecialPoint) and start.kind == "BP" and switch:
        y_bp, phi = branch_point_direction(sys, pm, start)
        orb_bp = start.data["orbit"]

        def make_bp() -> CycleProblem:
            prob = CycleProblem(sys, pm, orb_bp.col.N, orb_bp.col.m, orb_bp.tau, orb_bp.T, ups,
                                adapt)  # fmt: skip
            return _limit(prob, max_period, made)

        def start_bp(prob: CycleProblem) -> Rec:
            prob.set_reference(y_bp)
            return switch_record(prob, y_bp, phi, "BP")

        if amplitude is not None:
            opts.ds = float(amplitude)
        recs, why, prob = both_ways(make_bp, start_bp, opts, direction or "both")
        return _branch(sys, pm, recs, why, made)

    if isinstance(start, SpecialPoint):
        orb = start.data.get("orbit")
        if not isinstance(orb, Orbit):
            raise ContinuationError(
                f"cannot start cycles from a {start.kind!r} point: it has no orbit"
            )
        t_s, X = orb.sample(4)
    else:
        t_s, X = _orbit_input(sys, start)
    T0 = float(t_s[-1] - t_s[0])
    tt = (t_s - t_s[0]) / T0

    def make() -> CycleProblem:
        return _limit(CycleProblem(sys, pm, ntst, ncol, tau0, T0, ups, adapt), max_period, [])

    probe = make()
    y_start = _correct_orbit(probe, tt, X, opts)
    tau_start = probe.tau.copy()

    def make2() -> CycleProblem:
        return _limit(
            CycleProblem(sys, pm, ntst, ncol, tau_start, T0, ups, adapt), max_period, made
        )

    def start_fn(prob: CycleProblem) -> Rec:
        e = np.zeros(prob.nvar)
        e[-1] = 1.0
        prob.set_reference(y_start)
        t0 = tangent(prob.factor(y_start, e), prob.weights, prob.nvar)
        if t0[-1] < 0:
            t0 = -t0
        return Rec(y_start, t0, {})

    p0, (lo, hi) = base[name], bnds[name]
    if direction is None:
        direction = "+" if p0 == lo else "-" if p0 == hi else "both"
    recs, why, prob = both_ways(make2, start_fn, opts, direction)
    return _branch(sys, pm, recs, why, made)


def _correct_orbit(prob: CycleProblem, tt: np.ndarray, X: np.ndarray, opts: Options) -> np.ndarray:
    """Interpolate a sampled orbit onto the mesh and solve at fixed parameter."""
    col = prob.col
    pts = col.nodes_tau(prob.tau)
    ext_t = np.concatenate([tt - 1.0, tt, tt + 1.0])
    U = np.column_stack([np.interp(pts, ext_t, np.tile(X[:, k], 3)) for k in range(prob.n)])
    U[-1] = U[0]
    y = prob.pack(U, prob.T0, [0.0])
    e = np.zeros(prob.nvar)
    e[-1] = 1.0
    for _ in range(3):
        prob.set_reference(y)
        sol = correct(prob, y, e, 0.0, opts, maxit=30)
        if sol is None:
            raise ContinuationError(
                "the given orbit is not close to a periodic orbit at the start parameters "
                "(Newton did not converge)"
            )
        y = sol[0]
        Uc, T, s = prob.unpack(y)
        if np.max(np.abs(Uc - Uc.mean(0))) < 1e-8 * (1 + np.max(np.abs(Uc))):
            raise ContinuationError("the given orbit collapsed to an equilibrium")
        if not prob.adapt:
            break
        new_tau = col.adapt_mesh(Uc, prob.tau)
        Un = col.evaluate(Uc, prob.tau, col.nodes_tau(new_tau))
        Un[-1] = Un[0]
        prob.tau = new_tau
        prob._set_weights()
        y = prob.pack(Un, T, s)
    prob.set_reference(y)
    sol = correct(prob, y, e, 0.0, opts, maxit=30)
    if sol is None:
        raise ContinuationError("Newton did not converge on the given orbit")
    return sol[0]


def _branch(sys: ODE, pm: Params, recs: list[Rec], why: str, made=()) -> Branch:
    rows, special, eigs, orbits = [], [], [], []
    k = len(pm.names)
    for i, r in enumerate(recs):
        d = r.data
        orb = d["orbit"]
        s = r.y[-k:]
        p = pm.values(s)
        row = cycle_row(sys.states, p, d)
        row["newton_iterations"] = r.nit
        row["trivial_multiplier_error"] = d["trivial"]
        row["special"] = r.kind
        rows.append(row)
        eigs.append(d["eig"])
        orbits.append(orb)
        if r.kind:
            data = {kk: v for kk, v in r.extra.items() if kk not in ("ds", "fac")}
            data.update(
                period=d["period"],
                multipliers=d["eig"],
                orbit=orb,
                residual=d["residual"],
                tangent=r.t.copy(),
            )
            special.append(SpecialPoint(r.kind, dict(p), orb.U[0].copy(), data, i, system=sys))
    df = pd.DataFrame(rows)
    br = Branch("cycles", tuple(pm.names), df, special, why, eigs, orbits, sys.states, system=sys)
    br.hopf_ends = [dict(p.hopf_end) for p in made if p.hopf_end is not None]
    # what the run changed on its way (a mesh refined where the branch stalled)
    br.notes = [
        f"{r.extra['note']} at "
        + ", ".join(f"{n} = {pm.values(r.y[-k:])[n]:.6g}" for n in pm.names)
        for r in recs
        if "note" in r.extra
    ] + [a for p in made for a in p.artefacts]
    return br
