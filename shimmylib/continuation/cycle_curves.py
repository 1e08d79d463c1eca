"""Two-parameter curves of period doublings (PD) and Neimark-Sacker points (NS).

Both use minimally augmented collocation systems (Doedel, Govaerts and Kuznetsov,
SIAM J. Numer. Anal. 41, 2003), next to the fold of cycles of
:class:`~.cycle_problem.LPCCurveProblem`:

* PD: the linearised collocation operator with the antiperiodic condition
  v(1) + v(0) = 0 is singular.  Bordered as [[A, b], [c^T, 0]] it gives a scalar
  g(U, T, p) that vanishes there, with gradient -w^T (dA) v.
* NS: the same operator with v(1) - exp(i theta) v(0) = 0 and the angle theta as
  one more unknown; the complex g gives two real equations.  Past a 1:1 or 1:2
  resonance (theta through 0 or pi) the torus curve turns back on itself in the
  parameters, so the curve stops there.

The unknowns are the cycle's (U, T/T0, s1, s2) and, for NS, theta; the mesh is
that of the start orbit.  Codimension-two points are located by test functions
on the multipliers other than the critical ones: fold-flip (LPPD), flip-NS
(PDNS), fold-NS (LPNS), double NS (NSNS) and the strong resonances R1-R4.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ._engine import Event, Factor, Options, Rec, both_ways, correct, tangent
from ._systems import Params
from .branch import Branch, SpecialPoint
from .collocation import Orbit
from .curves import _setup
from .cycle_linear import bordered_operator, boundary_operator, form_gradient, null_vectors
from .cycle_problem import CycleProblem, cycle_curve_branch, split_multipliers
from .ode import ODE, ContinuationError
from .settings import CYCLE_FOLD_CURVE, ContinuationSettings, resolve

__all__ = ["period_doubling_curve", "torus_curve", "PDCurveProblem", "NSCurveProblem"]


def _bordered_solve(M: sp.csc_matrix):
    """v, g, w of [[A, b], [c^T, 0]] [v; g] = e and its transpose (plain, not conjugate)."""
    m = M.shape[0] - 1
    lu = spla.splu(M)
    e = np.zeros(m + 1, dtype=M.dtype)
    e[-1] = 1.0
    vg = lu.solve(e)
    wh = lu.solve(e, trans="T")
    return vg[:m], vg[m], wh[:m]


def _others(rest: np.ndarray, critical: list[complex]) -> np.ndarray:
    """The multipliers left when the ones nearest each critical value are removed."""
    left = np.array(rest, dtype=complex)
    for mu in critical:
        if left.size:
            left = np.delete(left, int(np.argmin(np.abs(left - mu))))
    return left


def _product_tests(others: np.ndarray) -> dict[str, float]:
    """Real multipliers through +1 and -1, complex pairs through the unit circle."""
    upper = others[others.imag > 1e-8 * (1 + np.abs(others))]
    return {
        "plus_one": float(np.prod(others - 1.0).real),
        "minus_one": float(np.prod(others + 1.0).real),
        "pair_count": int(np.sum(np.abs(upper) > 1.0)),
        "pair": float(np.prod(np.abs(upper) - 1.0)) if upper.size else np.nan,
    }


class _CycleCurve(CycleProblem):
    """A cycle bifurcation in two free parameters on a fixed mesh."""

    n_extra = 0  # unknowns after the parameters

    def __init__(self, sys, pm, orb: Orbit, ups, opts: Options, borders) -> None:
        super().__init__(sys, pm, orb.col.N, orb.col.m, orb.tau, orb.T, ups, adapt=0)
        self.nvar = self.col.nu + 1 + self.npar + self.n_extra
        self.opts = opts
        self.b, self.c = borders

    def _set_weights(self) -> None:
        super()._set_weights()
        self.weights = np.concatenate([self.weights, np.ones(self.n_extra)])

    def unpack(self, y: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
        nu = self.col.nu
        U = y[:nu].reshape(self.col.nnodes, self.n)
        return U, self.T0 * y[nu], y[nu + 1 : nu + 1 + self.npar]

    def operator(self, y: np.ndarray, blk: np.ndarray | None = None) -> sp.csc_matrix:
        """The bordered singular operator at y."""
        if blk is None:
            blk = self._eval(y, True)[7]
        return bordered_operator(self.col, blk, self.critical(y), self.b, self.c)

    def critical(self, y: np.ndarray) -> complex:
        """The critical multiplier the operator is singular for."""
        raise NotImplementedError

    def _solve(self, y: np.ndarray, blk: np.ndarray | None = None):
        """v, g, w at y, remembered for the last y and borders (Newton asks for the
        residual and the matrix at the same point)."""
        key = (y.tobytes(), self.b.tobytes(), self.c.tobytes())
        if getattr(self, "_solved", None) is None or self._solved[0] != key:
            self._solved = (key, _bordered_solve(self.operator(y, blk)))
        return self._solved[1]

    def _g(self, y: np.ndarray):
        """The base Jacobian parts, and v, g, w of the bordered singular operator."""
        rows, cols, vals, blk = self._jac_parts(y)
        v, g, w = self._solve(y, blk)
        return rows, cols, vals, v, g, w

    def _gradient(self, y: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """dg/dy over (U, T/T0, s) = -w^T (dA) v (collocation rows only depend on y)."""
        col = self.col
        wc = w[: col.ncoll].reshape(-1, self.n)
        return -form_gradient(self, y, wc, v.reshape(col.nnodes, self.n))

    def residual(self, y: np.ndarray) -> np.ndarray:
        base = super().residual(y)
        return np.concatenate([base, self._g_rows(self._solve(y)[1])])

    def _g_rows(self, g: complex) -> np.ndarray:
        raise NotImplementedError

    def _extra_rows(self, y, v, w, g) -> tuple[list, list, list]:
        raise NotImplementedError

    def factor(self, y: np.ndarray, row: np.ndarray | None) -> Factor:
        rows, cols, vals, v, g, w = self._g(y)
        r2, c2, v2 = self._extra_rows(y, v, w, g)
        rows, cols, vals = rows + r2, cols + c2, vals + v2
        nv = self.nvar
        if row is not None:
            rows.append(np.full(nv, nv - 1))
            cols.append(np.arange(nv))
            vals.append(row)
        A = sp.csc_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nv, nv)
        )
        return Factor(A, order=self.column_order)

    def after_accept(self, rec: Rec, count: int) -> Rec:
        _, _, _, v, _, w = self._g(rec.y)
        # conjugates: c^T v = |v|^2 and w^T b = |w|^2 keep the border regular
        self.b = np.conj(w) / np.linalg.norm(w)
        self.c = np.conj(v) / np.linalg.norm(v)
        return rec

    def stall_coords(self, rec: Rec) -> None:
        return None

    def stop(self, prev: Rec, new: Rec, recs: list[Rec]) -> str | None:
        return None

    def _base_data(self, y, t, prev) -> dict:
        d = CycleProblem.point_data(self, y, t, prev)
        d["rest"] = split_multipliers(d["eig"])[0]
        return d


class PDCurveProblem(_CycleCurve):
    """Collocation in (U, T, s1, s2) plus g = 0 from the antiperiodic operator."""

    def __init__(self, sys, pm, orb, ups, opts, borders) -> None:
        super().__init__(sys, pm, orb, ups, opts, borders)
        self.events = [
            Event("LPPD", "plus_one", "plus_one"),
            Event("R2", "minus_one", "minus_one"),
            Event("PDNS", "pair_count", "pair", mode="count"),
        ]

    def critical(self, y: np.ndarray) -> float:
        return -1.0

    def _g_rows(self, g: complex) -> np.ndarray:
        return np.array([float(np.real(g))])

    def _extra_rows(self, y, v, w, g):
        nv, r = self.nvar, self.col.nu + 1
        return [np.full(nv, r)], [np.arange(nv)], [np.real(self._gradient(y, v, w))]

    def point_data(self, y: np.ndarray, t: np.ndarray, prev: dict | None) -> dict:
        d = self._base_data(y, t, prev)
        others = _others(d["rest"], [-1.0])
        d["tests"] = _product_tests(others)
        d["multiplier"] = complex(d["rest"][np.argmin(np.abs(d["rest"] + 1.0))]).real
        d["stable"] = bool(np.all(np.abs(others) < 1.0))
        d["residual"] = float(max(d["residual"], abs(self._solve(y)[1])))
        return d


class NSCurveProblem(_CycleCurve):
    """Collocation in (U, T, s1, s2, theta) plus Re g = Im g = 0 from the operator
    with v(1) = exp(i theta) v(0)."""

    n_extra = 1

    def __init__(self, sys, pm, orb, ups, opts, borders) -> None:
        super().__init__(sys, pm, orb, ups, opts, borders)
        # R1 and R2 are found in stop(): the defining system is singular there
        self.events = [
            Event("R3", "theta_3", "theta_3"),
            Event("R4", "theta_4", "theta_4"),
            Event("LPNS", "plus_one", "plus_one"),
            Event("PDNS", "minus_one", "minus_one"),
            Event("NSNS", "pair_count", "pair", mode="count"),
        ]

    def pack_theta(self, U: np.ndarray, T: float, s: np.ndarray, theta: float) -> np.ndarray:
        return np.concatenate([self.pack(U, T, s), [theta]])

    def critical(self, y: np.ndarray) -> complex:
        return complex(np.exp(1j * y[-1]))

    def _g_rows(self, g: complex) -> np.ndarray:
        return np.array([g.real, g.imag])

    def _extra_rows(self, y, v, w, g):
        nv, r, n, nc = self.nvar, self.col.nu + 1, self.n, self.col.ncoll
        grad = np.append(self._gradient(y, v, w), 0j)
        # dA/dtheta = -i exp(i theta) on the v(0) columns of the boundary rows
        grad[-1] = 1j * np.exp(1j * y[-1]) * np.sum(w[nc : nc + n] * v[:n])
        cols = np.arange(nv)
        return [np.full(nv, r), np.full(nv, r + 1)], [cols, cols], [grad.real, grad.imag]

    def param_value(self, idx: int, s: float) -> float:
        return self.pm.value(idx - self.col.nu - 1, s)

    def describe(self, y: np.ndarray) -> str:
        return super().describe(y) + f", theta {y[-1]:.6g}"

    def point_data(self, y: np.ndarray, t: np.ndarray, prev: dict | None) -> dict:
        d = self._base_data(y, t, prev)
        th = float(y[-1])
        mu = np.exp(1j * th)
        others = _others(d["rest"], [mu, np.conj(mu)])
        tests = _product_tests(others)
        tests.update(theta=th, theta_pi=th - np.pi, theta_3=th - 2 * np.pi / 3,
                     theta_4=th - np.pi / 2)  # fmt: skip
        d["tests"] = tests
        d["theta"], d["kappa"] = th, float(np.cos(th))
        d["multiplier"] = complex(d["rest"][np.argmin(np.abs(d["rest"] - mu))])
        d["stable"] = bool(np.all(np.abs(others) < 1.0))
        d["residual"] = float(max(d["residual"], abs(self._solve(y)[1])))
        return d

    def stop(self, prev: Rec, new: Rec, recs: list[Rec]) -> str | None:
        """End at a 1:1 or 1:2 resonance, where theta passes 0 or pi.

        Past it the curve runs back over itself in the parameters (with the
        conjugate multiplier), and at it the defining system is singular, so
        the point is not located by Newton: the parameters are even in
        theta - theta_R there, and a parabola in theta through the last three
        points gives them at theta_R.
        """
        for kind, th_r, name in (("R1", 0.0, "1:1"), ("R2", np.pi, "1:2")):
            if (prev.y[-1] - th_r) * (new.y[-1] - th_r) > 0:
                continue
            pts = (recs[-2:] if len(recs) >= 2 else recs[-1:]) + [new]
            th = np.array([r.y[-1] for r in pts]) - th_r
            S = np.array([self.unpack(r.y)[2] for r in pts])
            near = min(pts, key=lambda r: abs(r.y[-1] - th_r))
            y = near.y.copy()
            if len(pts) == 3:
                coef = np.polyfit(th, S, 2)
                y[self.col.nu + 1 : self.col.nu + 1 + self.npar] = coef[-1]
            y[-1] = th_r
            extra = {"located": "parabola in theta through the last three points; the orbit "
                     "and multipliers are those of the nearest computed point"}  # fmt: skip
            data = dict(near.data, theta=th_r, kappa=float(np.cos(th_r)))
            recs.append(Rec(y, near.t, data, kind, near.nit, extra))
            return f"reached a {name} resonance ({kind}): the torus curve ends there"
        return None


def _start(
    sys: ODE,
    start: SpecialPoint,
    names: Sequence[str],
    bounds: Mapping[str, tuple[float, float]],
    user_points,
    settings,
    overrides,
    kind: str,
) -> tuple[type[_CycleCurve], Params, Orbit, Any, Options, np.ndarray, Any]:
    opts = resolve(settings, CYCLE_FOLD_CURVE, overrides).options()
    base, names, bnds, ups = _setup(sys, start, names, bounds, user_points, kind)
    pm = Params(sys, base, names, bnds)
    orb = start.data.get("orbit")
    if not isinstance(orb, Orbit):
        raise ContinuationError(f"the {kind} point carries no orbit; recompute it with cont.cycles")
    cls = PDCurveProblem if kind == "PD" else NSCurveProblem
    probe = CycleProblem(sys, pm, orb.col.N, orb.col.m, orb.tau, orb.T, {}, adapt=0)
    y = probe.pack(orb.U, orb.T, np.zeros(2))
    blk = probe._eval(y, True)[7]
    if kind == "PD":
        theta = None
        mu: complex = -1.0
    else:
        theta = float(abs(start.data.get("theta", np.nan)))
        if not 0.0 < theta < np.pi:
            raise ContinuationError("the NS point carries no multiplier angle in (0, pi)")
        mu = complex(np.exp(1j * theta))
        y = np.append(y, theta)
    v, w = null_vectors(boundary_operator(probe.col, blk, mu))
    return cls, pm, orb, ups, opts, y, (np.conj(w), np.conj(v))


def _run_curve(sys, start, names, bounds, direction, user_points, settings, overrides, kind):
    cls, pm, orb, ups, opts, z0, borders = _start(
        sys, start, names, bounds, user_points, settings, overrides, kind
    )
    probe = cls(sys, pm, orb, ups, opts, borders)
    probe.set_reference(z0)
    e = np.zeros(probe.nvar)
    e[probe.col.nu + 2] = 1.0  # the second parameter held at its start value
    sol = correct(probe, z0, e, 0.0, opts, maxit=30)
    if sol is None:
        raise ContinuationError(
            f"Newton failed on the {kind} defining system at the start point: is it a "
            f"located {kind} point of a converged cycle branch?"
        )
    z = sol[0]
    probe.set_reference(z)
    probe.after_accept(Rec(z, z, {}), 0)
    borders = (probe.b, probe.c)
    t0 = tangent(probe.factor(z, e), probe.weights, probe.nvar)

    def make() -> _CycleCurve:
        return cls(sys, pm, orb, ups, opts, borders)

    def start_fn(prob) -> Rec:
        prob.set_reference(z)
        return Rec(z, t0, {})

    recs, why, _ = both_ways(make, start_fn, opts, direction)
    if kind == "PD":
        return cycle_curve_branch(sys, pm, recs, why, "PD curve", probe, ("multiplier",))
    return cycle_curve_branch(
        sys, pm, recs, why, "NS curve", probe, ("multiplier", "theta", "kappa")
    )


def period_doubling_curve(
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
    """Continue a period doubling of cycles (PD) in two parameters.

    The mesh is that of the start orbit (no adaptation along the curve).

    Parameters
    ----------
    sys : ODE
    start : SpecialPoint
        A period doubling ("PD") from :func:`cycles`.
    names, bounds, direction, user_points, **overrides
        As for :func:`hopf_curve`.
    settings : ContinuationSettings, optional
        Default :data:`~shimmylib.continuation.CYCLE_FOLD_CURVE` (each residual
        of the defining system needs an LU of its own).

    Returns
    -------
    Branch
        Cycle columns (``period``, ``max_<s>``, ``min_<s>``) and ``multiplier``
        (the critical one, -1 to the tolerance) for each PD point.  Special
        points: fold-flip ``LPPD`` (a second multiplier through +1), ``R2`` (a
        second one through -1) and flip-Neimark-Sacker ``PDNS`` (a complex pair
        through the unit circle), each with the multipliers in ``data``.
    """
    return _run_curve(sys, start, names, bounds, direction, user_points, settings, overrides, "PD")


def torus_curve(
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
    """Continue a Neimark-Sacker (torus) bifurcation of cycles in two parameters.

    Parameters
    ----------
    sys : ODE
    start : SpecialPoint
        A Neimark-Sacker point ("NS") from :func:`cycles`.
    names, bounds, direction, user_points, settings, **overrides
        As for :func:`period_doubling_curve`.

    Returns
    -------
    Branch
        Cycle columns and ``theta`` (the angle of the critical multipliers
        exp(+-i theta)), ``kappa`` = cos theta.  Special points: the strong
        resonances ``R1`` (theta = 0), ``R2`` (pi), ``R3`` (2 pi / 3), ``R4``
        (pi / 2), fold-NS ``LPNS``, flip-NS ``PDNS`` and double NS ``NSNS``.  At
        R1 or R2 the curve ends (the stop reason says so).
    """
    return _run_curve(sys, start, names, bounds, direction, user_points, settings, overrides, "NS")
