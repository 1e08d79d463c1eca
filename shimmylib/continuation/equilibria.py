"""Branches of equilibria: pseudo-arclength continuation with LP, H and BP detection."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ._engine import Event, Factor, Options, Problem, Rec, both_ways, correct, tangent
from ._systems import (
    FoldSystem,
    HopfSystem,
    Params,
    check_bounds,
    check_user_points,
    first_lyapunov,
    hopf_eigen,
    newton_square,
)
from .branch import Branch, SpecialPoint
from .ode import ODE, ContinuationError
from .settings import EQUILIBRIA, ContinuationSettings, resolve

__all__ = ["equilibria"]


def _imag_tol(lam: np.ndarray) -> np.ndarray:
    return 1e-8 * (1.0 + np.abs(lam))


class EquilibriumProblem(Problem):
    """Unknowns y = [x, s] with the parameter p = p0 + scale * s."""

    def __init__(self, sys: ODE, pm: Params, user_points: dict[str, list[float]], tol: float):
        self.sys = sys
        self.pm = pm
        self.n = sys.n
        self.nvar = self.n + 1
        self.weights = np.ones(self.nvar)
        self.refine_tol = tol
        name = pm.names[0]
        self.bounds = [(self.n, pm.scaled(0, pm.lo[0]), pm.scaled(0, pm.hi[0]), name)]
        self.user_points = [(self.n, pm.scaled(0, v), name) for v in user_points.get(name, [])]
        self.events = [
            Event("BP", "bp_sign", "bp"),
            Event("LP", "lp", "lp"),
            Event("H", "h_count", "h", mode="count"),
        ]

    def p(self, y: np.ndarray) -> dict[str, float]:
        return self.pm.values(y[self.n :])

    def param_value(self, idx: int, s: float) -> float:
        return self.pm.value(0, s)

    def describe(self, y: np.ndarray) -> str:
        return f"{self.pm.names[0]} = {self.pm.value(0, y[-1]):.10g}"

    def residual(self, y: np.ndarray) -> np.ndarray:
        return self.sys.f(y[: self.n], self.p(y))

    def full_jac(self, y: np.ndarray) -> np.ndarray:
        x, p = y[: self.n], self.p(y)
        J = self.sys.jac(x, p)
        Jp = self.sys.jac_p(x, p, self.pm.names[0]) * self.pm.scale[0]
        return np.column_stack([J, Jp])

    def factor(self, y: np.ndarray, row: np.ndarray) -> Factor:
        return Factor(self.full_jac(y), row)

    def point_data(self, y: np.ndarray, t: np.ndarray, prev: dict | None) -> dict:
        A = self.full_jac(y)
        lam = np.linalg.eigvals(A[:, : self.n])
        aug = np.vstack([A, t])
        sign, _ = np.linalg.slogdet(aug)
        smin = np.linalg.svd(aug, compute_uv=False)[-1]
        upper = lam[lam.imag > _imag_tol(lam)]
        tests = {
            "bp_sign": float(sign),
            "bp": float(sign * smin),
            "lp": float(t[self.n]),
            "h_count": int(np.sum(upper.real > 0)),
            "h": float(np.prod(upper.real)) if upper.size else np.nan,
        }
        res = float(np.max(np.abs(self.residual(y)))) if self.n else 0.0
        return {"tests": tests, "eig": lam, "stable": bool(np.max(lam.real) < 0), "residual": res}

    # ------------------------------------------------------------ special points
    def refine(self, kind: str, rec: Rec, opts: Options) -> Rec | None:
        n = self.n
        if kind == "H":
            he = hopf_eigen(self.full_jac(rec.y)[:, :n])
            if he is None:
                return None
            omega, q = he
            hs = HopfSystem(self.pm, q / np.vdot(q, q))
            z0 = np.concatenate([rec.y[:n], q.real, q.imag, [omega], rec.y[n:]])
            z = newton_square(hs.residual, hs.jacobian, z0, tol=self.refine_tol)
            if z is None:
                rec.extra["refined"] = False
            else:
                x, qr, qi, omega, s = hs.split(z)
                if omega <= 0 or abs(s[0] - rec.y[n]) > 0.05:
                    return None
                q = qr + 1j * qi
                rec = self._redo(rec, np.concatenate([x, s]))
                rec.extra["refined"] = True
            p = self.p(rec.y)
            x = rec.y[:n]
            lam = np.linalg.eigvals(self.sys.jac(x, p))
            if np.min(np.abs(lam.real)) > 1e-6 * (1 + np.max(np.abs(lam))):
                return None
            noise: list[float] = []
            l1, pv = first_lyapunov(self.sys, x, p, omega, q, noise)
            rec.extra.update(omega=float(omega), l1=l1, q=q / np.linalg.norm(q), p=pv)
            rec.extra["l1_error"] = noise[0]
            rec.extra["residual_defining"] = (
                float(
                    np.max(
                        np.abs(hs.residual(np.concatenate([x, q.real, q.imag, [omega], rec.y[n:]])))
                    )
                )
                if z is not None
                else np.nan
            )
            return rec
        if kind == "LP":
            _, _, Vh = np.linalg.svd(self.full_jac(rec.y)[:, :n])
            v = Vh[-1]
            fs = FoldSystem(self.pm, v / (v @ v))
            z0 = np.concatenate([rec.y[:n], v, rec.y[n:]])
            z = newton_square(fs.residual, fs.jacobian, z0, tol=self.refine_tol)
            if z is not None:
                x, v, s = fs.split(z)
                if abs(s[0] - rec.y[n]) < 0.05:
                    rec = self._redo(rec, np.concatenate([x, s]))
                    rec.extra["refined"] = True
                    rec.extra["residual_defining"] = float(np.max(np.abs(fs.residual(z))))
            rec.extra["v"] = v / np.linalg.norm(v)
            return rec
        if kind == "BP":
            rec.extra["tangent"] = rec.t.copy()
            return rec
        return rec

    def _redo(self, rec: Rec, y: np.ndarray) -> Rec:
        fac = self.factor(y, self.weights * rec.t)
        t = tangent(fac, self.weights, self.nvar)
        return Rec(y, t, self.point_data(y, t, rec.data), nit=rec.nit, extra=dict(rec.extra))

    # ------------------------------------------------------------ branch switching
    def switch_tangent(self, y: np.ndarray, t1: np.ndarray) -> np.ndarray:
        """Tangent of the other branch through a simple branch point (ABE)."""
        A = self.full_jac(y)
        U, S, Vh = np.linalg.svd(A)
        null = Vh[-2:]
        phi = U[:, -1]
        t1 = null.T @ (null @ t1)
        t1 /= np.linalg.norm(t1)
        t2 = null[0] - (null[0] @ t1) * t1
        if np.linalg.norm(t2) < 0.5:
            t2 = null[1] - (null[1] @ t1) * t1
        t2 /= np.linalg.norm(t2)
        h = 1e-5 * (1.0 + np.max(np.abs(y)))

        def B(u: np.ndarray, v: np.ndarray) -> float:
            return float(
                phi @ ((self.full_jac(y + h * u) - self.full_jac(y - h * u)) @ v) / (2 * h)
            )

        a11, a12, a22 = B(t1, t1), B(t1, t2), B(t2, t2)
        R = np.hypot(0.5 * (a11 - a22), a12)
        mean = 0.5 * (a11 + a22)
        if R == 0 or abs(mean) > R * (1 + 1e-9):
            raise ContinuationError("not a simple branch point: no second branch found")
        ph = np.arctan2(a12, 0.5 * (a11 - a22))
        ac = np.arccos(np.clip(-mean / R, -1, 1))
        thetas = [0.5 * (ph + ac), 0.5 * (ph - ac)]
        th = max(thetas, key=lambda z: abs(np.sin(z)))
        t = np.cos(th) * t1 + np.sin(th) * t2
        return t / np.linalg.norm(t)


def equilibria(
    sys: ODE,
    x0: Sequence[float] | np.ndarray | SpecialPoint,
    name: str,
    bounds: tuple[float, float],
    *,
    direction: str | None = None,
    user_points: Mapping[str, Sequence[float]] | None = None,
    tol: float = 1e-10,
    settings: ContinuationSettings | None = None,
    **overrides: Any,
) -> Branch:
    """Continue a branch of equilibria in one parameter.

    Parameters
    ----------
    sys : ODE
        The system.
    x0 : array_like or SpecialPoint
        A state close to an equilibrium at ``sys.params[name]``; or a special point
        of another branch to start from (a ``BP`` switches to the other branch).
    name : str
        The continuation parameter.
    bounds : (lo, hi)
        Inclusive bounds on the parameter; the branch lands exactly on them.
    direction : {"both", "+", "-"}, optional
        Increasing (+) or decreasing (-) parameter.  Default: inward from a bound,
        both ways from an interior start (from a BP: both ways along the new branch).
    user_points : dict, optional
        ``{name: [v1, ...]}``: land on these values and report them as "UZ".
    tol : float
        Tolerance for refining special points on their defining systems.
    settings : ContinuationSettings, optional
        Step control (``ds`` is a fraction of the bounds' width), Newton, detection
        (``detect=False``: no special points).  Default
        :data:`~shimmylib.continuation.EQUILIBRIA`.
    **overrides
        Any setting by name except the mesh ones (``ds=0.001, max_points=50, ...``),
        taking precedence over ``settings``.

    Returns
    -------
    Branch
        Its ``system`` and that of its special points is ``sys``.
    """
    opts = resolve(settings, EQUILIBRIA, overrides).options()
    start_kind = ""
    if isinstance(x0, SpecialPoint):
        base = dict(x0.params)
        xs = sys.check_state(x0.x, "the start point's x")
        start_kind = x0.kind
    else:
        base = dict(sys.params)
        xs = sys.check_state(x0)
    sys.check_param(name)
    bnds = check_bounds(sys, [name], {name: bounds}, base)
    ups = check_user_points(user_points, [name])
    fx = np.asarray(sys.f(xs, base))
    if fx.shape != xs.shape:
        raise ContinuationError(f"f returned shape {fx.shape}, expected ({xs.size},)")
    pm = Params(sys, base, [name], bnds)
    n = xs.size

    def make() -> EquilibriumProblem:
        return EquilibriumProblem(sys, pm, ups, tol)

    prob = make()
    e = np.zeros(n + 1)
    e[-1] = 1.0
    sol = correct(prob, np.append(xs, 0.0), e, 0.0, opts, maxit=40)
    if sol is None:
        raise ContinuationError(
            f"x0 is not close to an equilibrium at {name} = {base[name]:.10g}: Newton did not "
            f"converge (max |f(x0)| = {np.max(np.abs(fx)):.3g})"
        )
    y0 = sol[0]
    if start_kind == "BP":
        t0 = x0.data.get("tangent")
        if t0 is None or len(t0) != n + 1:
            t0 = _null_tangent(prob, y0)
        t0 = prob.switch_tangent(y0, np.asarray(t0, dtype=float))
        direction = direction or "both"
    else:
        try:
            t0 = tangent(prob.factor(y0, e), prob.weights, prob.nvar)
        except (np.linalg.LinAlgError, RuntimeError, ValueError):
            t0 = _null_tangent(prob, y0)
        if not np.all(np.isfinite(t0)) or abs(t0[-1]) > 1 + 1e-12:
            t0 = _null_tangent(prob, y0)
        if t0[-1] < 0:
            t0 = -t0
    direction = _direction(direction, base[name], bnds[name], t0[-1])
    if start_kind == "BP" and direction == "-":
        t0, direction = -t0, "+"

    def start_fn(prob: EquilibriumProblem) -> Rec:
        return Rec(y0, t0, {}, kind="BP" if start_kind == "BP" else "")

    recs, why, prob = both_ways(make, start_fn, opts, direction)
    return _branch(sys, pm, recs, why, "equilibria")


def _direction(direction: str | None, p0: float, bnds: tuple[float, float], tpar: float) -> str:
    lo, hi = bnds
    if direction is None:
        direction = "+" if p0 == lo else "-" if p0 == hi else "both"
    if direction not in ("both", "+", "-"):
        raise ContinuationError(f"direction must be 'both', '+' or '-', got {direction!r}")
    if direction == "both" and p0 == lo:
        direction = "+"
    if direction == "both" and p0 == hi:
        direction = "-"
    return direction


def _null_tangent(prob: EquilibriumProblem, y: np.ndarray) -> np.ndarray:
    _, _, Vh = np.linalg.svd(prob.full_jac(y))
    t = Vh[-1]
    return t if t[-1] >= 0 else -t


def _branch(sys: ODE, pm: Params, recs: list[Rec], why: str, curve: str) -> Branch:
    n = sys.n
    rows, special, eigs = [], [], []
    for i, r in enumerate(recs):
        p = pm.values(r.y[n:])
        row = dict(p)
        row.update(zip(sys.states, r.y[:n], strict=True))
        row["stable"] = r.data["stable"]
        row["residual"] = r.data["residual"]
        row["newton_iterations"] = r.nit
        row["special"] = r.kind
        rows.append(row)
        eigs.append(r.data["eig"])
        if r.kind:
            data = {k: v for k, v in r.extra.items() if k not in ("ds", "fac")}
            data["residual"] = r.data["residual"]
            data["eigenvalues"] = r.data["eig"]
            data.setdefault("tangent", r.t.copy())
            special.append(SpecialPoint(r.kind, dict(p), r.y[:n].copy(), data, i, system=sys))
    df = pd.DataFrame(rows)
    return Branch(curve, tuple(pm.names), df, special, why, eigs, states=sys.states, system=sys)
