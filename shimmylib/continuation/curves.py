"""Two-parameter curves: Hopf points, folds (LP) and folds of cycles (LPC).

Hopf and fold curves use the standard augmented systems (f = 0, J q = i w q, or
J v = 0, with a linear normalisation), with Jacobians from analytic first
derivatives and central differences of ``jac`` for the second-order blocks.  The
LPC curve uses a minimally augmented collocation system: the bordered
derivative [[D, b], [c^T, 0]] of the periodic problem in (U, T) gives a scalar g
that vanishes at folds, with gradient -w^T (dD) v (that system,
:class:`~.cycle_problem.LPCCurveProblem`, lives with the cycle problem it extends).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ._engine import Event, Factor, Options, Problem, Rec, _locate, both_ways, correct, tangent
from ._systems import (
    FoldSystem,
    HopfSystem,
    Params,
    check_bounds,
    check_user_points,
    first_lyapunov,
    hopf_eigen,
)
from .branch import Branch, SpecialPoint
from .collocation import Orbit
from .cycle_problem import LPCCurveProblem, cycle_curve_branch
from .ode import ODE, ContinuationError
from .settings import CURVES, CYCLE_FOLD_CURVE, ContinuationSettings, resolve

__all__ = ["hopf_curve", "fold_curve", "cycle_fold_curve"]


def _setup(sys: ODE, start: SpecialPoint, names, bounds, user_points, kind: str):
    if not isinstance(start, SpecialPoint):
        raise ContinuationError(f"start must be a SpecialPoint of kind {kind!r}")
    if start.kind != kind:
        raise ContinuationError(f"start must be a {kind!r} point, got {start.kind!r}")
    names = tuple(names)
    if len(names) != 2 or names[0] == names[1]:
        raise ContinuationError("give two different parameter names, e.g. ('mu', 'nu')")
    if not isinstance(bounds, Mapping):
        raise ContinuationError("bounds must be a mapping name -> (lo, hi)")
    base = dict(start.params)
    for nm in names:
        sys.check_param(nm)
    bnds = check_bounds(sys, names, bounds, base)
    ups = check_user_points(user_points, names)
    return base, names, bnds, ups


class _AugmentedCurve(Problem):
    """Dense augmented system in z = [..., s1, s2] with the last two scaled parameters."""

    def __init__(self, system, pm: Params, ups, weights: np.ndarray, opts: Options):
        self.system = system
        self.pm = pm
        self.sys = pm.sys
        self.n = self.sys.n
        self.nvar = weights.size
        self.weights = weights
        self.opts = opts
        i0 = self.nvar - 2
        self.bounds = [
            (i0 + k, pm.scaled(k, pm.lo[k]), pm.scaled(k, pm.hi[k]), nm)
            for k, nm in enumerate(pm.names)
        ]
        self.user_points = [
            (i0 + k, pm.scaled(k, v), nm) for k, nm in enumerate(pm.names) for v in ups.get(nm, [])
        ]

    def residual(self, y: np.ndarray) -> np.ndarray:
        return self.system.residual(y)

    def factor(self, y: np.ndarray, row: np.ndarray) -> Factor:
        return Factor(self.system.jacobian(y), row)

    def param_value(self, idx: int, s: float) -> float:
        return self.pm.value(idx - (self.nvar - 2), s)

    def describe(self, y: np.ndarray) -> str:
        s = y[-2:]
        return ", ".join(
            f"{k} = {self.pm.value(i, s[i]):.10g}" for i, k in enumerate(self.pm.names)
        )


class HopfCurveProblem(_AugmentedCurve):
    def __init__(self, pm: Params, c: np.ndarray, ups, opts: Options):
        n = pm.sys.n
        w = np.concatenate([np.ones(n), np.zeros(2 * n + 1), np.ones(2)])
        super().__init__(HopfSystem(pm, c), pm, ups, w, opts)
        self.events = [
            Event("GH", "l1", "l1"),
            Event("ZH", "zh", "zh"),
        ]

    def point_data(self, y: np.ndarray, t: np.ndarray, prev: dict | None) -> dict:
        x, qr, qi, w, s = self.system.split(y)
        p = self.pm.values(s)
        J = self.system.jac_at(x, p)
        lam = np.linalg.eigvals(J)
        q = qr + 1j * qi
        noise: list[float] = []
        l1 = first_lyapunov(self.sys, x, p, abs(w), q, noise)[0] if w > 0 else np.nan
        l1_test = 0.0 if noise and abs(l1) <= noise[0] else l1  # no GH from noise
        crit = np.argsort(np.abs(lam - 1j * w))[0], np.argsort(np.abs(lam + 1j * w))[0]
        others = np.delete(lam, list(set(crit)))
        det = float(np.prod(others).real) if others.size else 1.0
        res = float(np.max(np.abs(self.system.residual(y))))
        return {
            "tests": {"l1": l1_test, "zh": det, "bt": float(w)},
            "eig": lam,
            "stable": bool(others.size == 0 or np.max(others.real) < 0),
            "residual": res,
            "omega": float(w),
            "l1": l1,
        }

    def set_reference(self, y: np.ndarray) -> None:
        pass

    def after_accept(self, rec: Rec, count: int) -> Rec:
        # Re-anchor the eigenvector normalisation so it stays well conditioned.
        x, qr, qi, w, s = self.system.split(rec.y)
        q = qr + 1j * qi
        self.system.c = q / np.vdot(q, q)
        return rec

    def stop(self, prev: Rec, new: Rec, recs: list[Rec]) -> str | None:
        if prev.data["omega"] > 0 >= new.data["omega"]:
            bt = _locate(self, prev, new, "bt", self.opts)
            if bt is not None:
                bt.kind = "BT"
                recs.append(bt)
            return "reached a Bogdanov-Takens point (omega -> 0)"
        return None


class FoldCurveProblem(_AugmentedCurve):
    def __init__(self, pm: Params, c: np.ndarray, ups, opts: Options):
        n = pm.sys.n
        w = np.concatenate([np.ones(n), np.zeros(n), np.ones(2)])
        super().__init__(FoldSystem(pm, c), pm, ups, w, opts)
        self.events = [
            Event("CP", "cp", "cp"),
            Event("BT", "bt", "bt"),
            Event("ZH", "zh_count", "zh", mode="count"),
        ]

    def point_data(self, y: np.ndarray, t: np.ndarray, prev: dict | None) -> dict:
        x, v, s = self.system.split(y)
        p = self.pm.values(s)
        J = self.system.jac_at(x, p)
        lam = np.linalg.eigvals(J)
        U, S, Vh = np.linalg.svd(J)
        wl = U[:, -1]
        ref = prev.get("w") if prev else None
        if ref is not None and wl @ ref < 0 or ref is None and wl @ v < 0:
            wl = -wl
        vn = v / np.linalg.norm(v)
        h = 1e-5 * (1 + np.max(np.abs(x)))
        Bvv = (self.sys.jac(x + h * vn, p) - self.sys.jac(x - h * vn, p)) @ vn / (2 * h)
        k0 = int(np.argmin(np.abs(lam)))
        others = np.delete(lam, k0)
        upper = others[others.imag > 1e-8 * (1 + np.abs(others))]
        res = float(np.max(np.abs(self.system.residual(y))))
        return {
            "tests": {
                "cp": float(wl @ Bvv),
                "bt": float(wl @ vn),
                "zh_count": int(np.sum(upper.real > 0)),
                "zh": float(np.prod(upper.real)) if upper.size else np.nan,
            },
            "eig": lam,
            "stable": bool(others.size == 0 or np.max(others.real) < 0),
            "residual": res,
            "w": wl,
            "a": float(0.5 * (wl @ Bvv) / (wl @ vn)) if abs(wl @ vn) > 1e-14 else np.nan,
        }

    def after_accept(self, rec: Rec, count: int) -> Rec:
        x, v, s = self.system.split(rec.y)
        self.system.c = v / (v @ v)
        return rec


def _curve_branch(sys, pm, recs, why, curve, extra_cols) -> Branch:
    n = sys.n
    rows, special, eigs = [], [], []
    for i, r in enumerate(recs):
        p = pm.values(r.y[-2:])
        row = dict(p)
        row.update(zip(sys.states, r.y[:n], strict=True))
        for c in extra_cols:
            row[c] = r.data[c]
        row["stable"] = r.data["stable"]
        row["residual"] = r.data["residual"]
        row["newton_iterations"] = r.nit
        row["special"] = r.kind
        rows.append(row)
        eigs.append(r.data["eig"])
        if r.kind:
            data = {c: r.data[c] for c in extra_cols}
            data.update(residual=r.data["residual"], eigenvalues=r.data["eig"])
            special.append(SpecialPoint(r.kind, dict(p), r.y[:n].copy(), data, i, system=sys))
    df = pd.DataFrame(rows)
    return Branch(curve, tuple(pm.names), df, special, why, eigs, states=sys.states, system=sys)


def _start_both(prob_factory, z0: np.ndarray, opts: Options, direction: str):
    probe = prob_factory()
    nv = probe.nvar
    # Newton with the second parameter fixed (refines the start on the defining system).
    e = np.zeros(nv)
    e[-1] = 1.0
    sol = correct(probe, z0, e, z0[-1], opts, maxit=30)
    if sol is None:
        raise ContinuationError(
            "the start point does not satisfy the defining system (Newton failed)"
        )
    z = sol[0]
    A = probe.system.jacobian(z)
    _, _, Vh = np.linalg.svd(A)
    t0 = Vh[-1]
    t0 = t0 / np.sqrt(t0 @ (probe.weights * t0))
    if t0[-1] < 0 or (t0[-1] == 0 and t0[-2] < 0):
        t0 = -t0

    def start_fn(prob) -> Rec:
        return Rec(z, t0, {})

    if direction == "both":
        # A start on a bound runs inward only.
        keep = []
        for sgn, d in ((1, "+"), (-1, "-")):
            out = any(
                (z[i] <= lo and sgn * t0[i] < 0) or (z[i] >= hi and sgn * t0[i] > 0)
                for i, lo, hi, _ in probe.bounds
            )
            if not out:
                keep.append(d)
        direction = "both" if len(keep) != 1 else keep[0]
    return both_ways(prob_factory, start_fn, opts, direction)


def hopf_curve(
    sys: ODE,
    start: SpecialPoint,
    names: Sequence[str],
    bounds: Mapping[str, tuple[float, float]],
    *,
    direction: str = "both",
    user_points: Mapping[str, Sequence[float]] | None = None,
    settings: ContinuationSettings | None = None,
    **overrides: Any,
) -> Branch:
    """Continue a Hopf point in two parameters.

    Parameters
    ----------
    sys : ODE
    start : SpecialPoint
        A Hopf point ("H") from :func:`equilibria`.
    names : (str, str)
        The two free parameters.
    bounds : dict
        ``{name: (lo, hi)}`` for both.
    direction, user_points
        As for :func:`equilibria`; runs both ways by default.
    settings : ContinuationSettings, optional
        Step control, Newton and detection; default
        :data:`~shimmylib.continuation.CURVES`.
    **overrides
        Any setting by name except the mesh ones (``ds_max=0.01, max_points=50, ...``),
        taking precedence over ``settings``.

    Returns
    -------
    Branch
        Columns ``omega`` and ``l1``; special points "GH" (l1 = 0), "ZH" (a real
        eigenvalue crosses zero) and "BT" (omega -> 0, ends the curve).  ``system``
        is ``sys``.
    """
    opts = resolve(settings, CURVES, overrides).options()
    base, names, bnds, ups = _setup(sys, start, names, bounds, user_points, "H")
    pm = Params(sys, base, names, bnds)
    x = sys.check_state(start.x, "the Hopf point's x")
    if "q" in start.data:
        q, w = np.asarray(start.data["q"]), float(start.data["omega"])
    else:
        he = hopf_eigen(sys.jac(x, base))
        if he is None:
            raise ContinuationError("the start point has no complex eigenvalue pair")
        w, q = he
    c = q / np.vdot(q, q)
    z0 = np.concatenate([x, q.real, q.imag, [w], [0.0, 0.0]])

    def make() -> HopfCurveProblem:
        return HopfCurveProblem(pm, c, ups, opts)

    recs, why, _ = _start_both(make, z0, opts, direction)
    # The augmented system degenerates as omega -> 0: a curve that ends with a
    # vanishing frequency has run into a Bogdanov-Takens point.
    wmax = max(abs(r.data["omega"]) for r in recs)
    for end in {0, len(recs) - 1}:
        r = recs[end]
        if not r.kind and abs(r.data["omega"]) < 1e-3 * wmax:
            r.kind = "BT"
            why += f"; the curve ends at a Bogdanov-Takens point ({pm.names[0]}, {pm.names[1]}) = "
            why += f"({pm.value(0, r.y[-2]):.6g}, {pm.value(1, r.y[-1]):.6g})"
    return _curve_branch(sys, pm, recs, why, "Hopf curve", ["omega", "l1"])


def fold_curve(
    sys: ODE,
    start: SpecialPoint,
    names: Sequence[str],
    bounds: Mapping[str, tuple[float, float]],
    *,
    direction: str = "both",
    user_points: Mapping[str, Sequence[float]] | None = None,
    settings: ContinuationSettings | None = None,
    **overrides: Any,
) -> Branch:
    """Continue a fold (LP) of equilibria in two parameters.

    Parameters
    ----------
    sys : ODE
    start : SpecialPoint
        A fold ("LP") from :func:`equilibria`.
    names, bounds, direction, user_points, settings, **overrides
        As for :func:`hopf_curve` (default settings
        :data:`~shimmylib.continuation.CURVES`).

    Returns
    -------
    Branch
        Column ``a`` (the fold's quadratic normal-form coefficient); special points
        "CP" (cusp, a = 0), "BT" and "ZH".  ``system`` is ``sys``.
    """
    opts = resolve(settings, CURVES, overrides).options()
    base, names, bnds, ups = _setup(sys, start, names, bounds, user_points, "LP")
    pm = Params(sys, base, names, bnds)
    x = sys.check_state(start.x, "the fold point's x")
    v = start.data.get("v")
    if v is None:
        _, _, Vh = np.linalg.svd(sys.jac(x, base))
        v = Vh[-1]
    v = np.asarray(v, dtype=float)
    z0 = np.concatenate([x, v, [0.0, 0.0]])

    def make() -> FoldCurveProblem:
        return FoldCurveProblem(pm, v / (v @ v), ups, opts)

    recs, why, _ = _start_both(make, z0, opts, direction)
    return _curve_branch(sys, pm, recs, why, "fold curve", ["a"])


def cycle_fold_curve(
    sys: ODE,
    start: SpecialPoint,
    names: Sequence[str],
    bounds: Mapping[str, tuple[float, float]],
    *,
    direction: str = "both",
    user_points: Mapping[str, Sequence[float]] | None = None,
    settings: ContinuationSettings | None = None,
    **overrides: Any,
) -> Branch:
    """Continue a fold of cycles (LPC) in two parameters.

    The mesh is that of the start orbit (no adaptation along the curve), so the
    mesh settings ``ntst, ncol, adapt`` do not apply.

    Parameters
    ----------
    sys : ODE
    start : SpecialPoint
        A fold of cycles ("LPC") from :func:`cycles`.
    names, bounds, direction, user_points, **overrides
        As for :func:`hopf_curve`.
    settings : ContinuationSettings, optional
        Default :data:`~shimmylib.continuation.CYCLE_FOLD_CURVE` (no chord steps:
        each residual of the LPC system needs an LU of its own).

    Returns
    -------
    Branch
        Cycle columns (``period``, ``max_<s>``, ``min_<s>``) for each LPC point;
        ``system`` is ``sys``.
    """
    opts = resolve(settings, CYCLE_FOLD_CURVE, overrides).options()
    base, names, bnds, ups = _setup(sys, start, names, bounds, user_points, "LPC")
    pm = Params(sys, base, names, bnds)
    orb = start.data.get("orbit")
    if not isinstance(orb, Orbit):
        raise ContinuationError("the LPC point carries no orbit")
    col = orb.col
    tvec = start.data.get("tangent")
    nu = col.nu
    vU = np.asarray(tvec[: nu + 1]) if tvec is not None else np.ones(nu + 1)
    vU = vU / np.linalg.norm(vU)
    bc = (vU.copy(), vU.copy())
    z0 = np.concatenate([orb.U.ravel(), [1.0], [0.0, 0.0]])

    def make() -> LPCCurveProblem:
        return LPCCurveProblem(sys, pm, col.N, col.m, orb.tau, orb.T, ups, opts, bc)

    probe = make()
    probe.set_reference(z0)
    e = np.zeros(probe.nvar)
    e[-1] = 1.0
    sol = correct(probe, z0, e, 0.0, opts, maxit=30)
    if sol is None:
        raise ContinuationError("Newton failed on the LPC defining system at the start point")
    z = sol[0]
    probe.set_reference(z)
    probe.after_accept(Rec(z, z, {}), 0)
    bc = (probe.b, probe.c)
    t0 = tangent(probe.factor(z, e), probe.weights, probe.nvar)

    def make2() -> LPCCurveProblem:
        return LPCCurveProblem(sys, pm, col.N, col.m, orb.tau, orb.T, ups, opts, bc)

    def start_fn(prob) -> Rec:
        prob.set_reference(z)
        return Rec(z, t0, {})

    recs, why, _ = both_ways(make2, start_fn, opts, direction)
    return cycle_curve_branch(sys, pm, recs, why, "LPC curve", probe)
