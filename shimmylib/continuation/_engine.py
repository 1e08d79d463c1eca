"""Pseudo-arclength continuation shared by every curve type.

A problem supplies G(y) = 0 with one unknown more than equations, a weighted
inner product, test functions and the constraints it knows about; this module does
prediction, Newton correction on the bordered system, step control, landing on
bounds and user values, and locating zeros of test functions along the step.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = [
    "ColumnOrder",
    "Event",
    "Options",
    "Rec",
    "Problem",
    "run",
    "correct",
    "tangent",
    "Factor",
]


@dataclass
class Event:
    """A test function: detect by sign change (or integer change) of ``detect``,
    locate as the zero of the continuous test ``locate``."""

    kind: str
    detect: str
    locate: str
    mode: str = "sign"


@dataclass
class Options:
    """The engine's working copy of the settings of one run (mutable: a start from a
    Hopf point sets its own first step).  Built by ``ContinuationSettings.options()``,
    which documents and validates every field."""

    # no defaults here: they live once, in ContinuationSettings
    ds: float
    ds_min: float
    ds_max: float
    max_points: int
    max_newton: int
    xtol: float
    loc_tol: float
    cos_min: float
    grow: float
    detect: bool
    chord: bool
    time_limit: float | None = None
    progress: Callable[[int, int, str], None] | None = None
    t_start: float | None = None  # wall clock of the run's start (both directions share it)


@dataclass
class Rec:
    """One computed point: unknowns, unit tangent, problem data, kind."""

    y: np.ndarray
    t: np.ndarray
    data: dict[str, Any]
    kind: str = ""
    nit: int = 0
    extra: dict[str, Any] = field(default_factory=dict)


class ColumnOrder:
    """A sparse LU's fill-reducing column order, kept for the next matrix of the
    same pattern (a collocation system on the same mesh).

    The minimum-degree ordering depends on the sparsity pattern alone, and
    SuperLU computes it anew for every matrix: on a cycle's collocation system
    that is a third of the factorisation (model m, 160 intervals: 1.8 -> 1.2 ms
    per matrix) to a quarter (mctr with lateral flexibility, 20 intervals: 7.3 ->
    5.6 ms in a branch); whole cycle branches run about 5 % quicker.  Any column
    order gives the same solution (rows are still pivoted), so an order kept for
    a pattern that has changed costs fill, never accuracy.
    """

    def __init__(self) -> None:
        self.shape: tuple[int, int] | None = None
        self.indptr: np.ndarray | None = None  # CSC: the entries of each column
        self.q: np.ndarray | None = None  # A[:, q] is A in the kept order

    def fits(self, A: Any) -> bool:
        """Same shape and entries per column (so, entries) as the matrix kept from."""
        same = self.q is not None and A.shape == self.shape
        return same and np.array_equal(self.indptr, A.indptr)

    def keep(self, A: Any, perm_c: np.ndarray) -> None:
        self.shape, self.indptr, self.q = A.shape, A.indptr.copy(), np.argsort(perm_c)


class Factor:
    """LU factors of the square bordered matrix [[G_y], [row]].

    ``order`` (sparse matrices only) remembers the column order from one matrix
    to the next of the same pattern; see :class:`ColumnOrder`.
    """

    def __init__(
        self, A: Any, row: np.ndarray | None = None, order: ColumnOrder | None = None
    ) -> None:
        if row is not None:
            if sp.issparse(A):  # the row's zeros kept as entries: one pattern for any row
                n = A.shape[1]
                border = sp.csr_matrix((row, (np.zeros(n, dtype=int), np.arange(n))), shape=(1, n))
                A = sp.vstack([A, border])
            else:
                A = np.vstack([A, row])
        self.sparse = sp.issparse(A)
        self.q: np.ndarray | None = None  # the columns as factorised: A[:, q]
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if self.sparse:
                A = sp.csc_matrix(A)
                if order is not None and order.fits(A):
                    self.q = order.q
                    self.lu = spla.splu(A[:, self.q], permc_spec="NATURAL")
                else:
                    # Minimum degree on A^T + A keeps the fill of the almost
                    # block-banded collocation matrix (with its dense border rows) small.
                    self.lu = spla.splu(A, permc_spec="MMD_AT_PLUS_A")
                    if order is not None:
                        order.keep(A, self.lu.perm_c)
            else:
                self.lu = sla.lu_factor(A, check_finite=False)

    def solve(self, b: np.ndarray) -> np.ndarray:
        if self.sparse:
            x = self.lu.solve(b)
            if self.q is None:
                return x
            out = np.empty_like(x)
            out[self.q] = x
            return out
        return sla.lu_solve(self.lu, b, check_finite=False)

    def det_sign(self) -> float:
        """Sign of the determinant, from the LU factors and permutation parities."""
        if self.sparse:
            d = self.lu.U.diagonal()
            sign = np.prod(np.sign(d)) * _parity(self.lu.perm_r) * _parity(self.lu.perm_c)
            if self.q is not None:  # det A[:, q] = det A * sign(q)
                sign *= _parity(self.q)
        else:
            lu, piv = self.lu
            sign = np.prod(np.sign(np.diag(lu))) * (-1.0) ** np.sum(piv != np.arange(piv.size))
        return float(sign)


def _parity(perm: np.ndarray) -> float:
    """+1 for an even permutation, -1 for an odd one.

    Counts cycles by pointer doubling: after k rounds each element carries the
    smallest index among 2^k successors on its cycle.
    """
    perm = np.asarray(perm, dtype=np.intp)
    n = perm.size
    lab = np.arange(n)
    jump = perm.copy()
    for _ in range(int(np.ceil(np.log2(max(n, 2)))) + 1):
        lab = np.minimum(lab, lab[jump])
        jump = jump[jump]
    cycles = np.count_nonzero(lab == np.arange(n))
    return -1.0 if (n - cycles) % 2 else 1.0


class Problem:
    """Interface of a continuation problem (see the module docstring)."""

    nvar: int
    weights: np.ndarray
    events: list[Event]
    # (index in y, lower, upper (scaled), parameter name)
    bounds: list[tuple[int, float, float, str]]
    # (index in y, scaled value, parameter name)
    user_points: list[tuple[int, float, str]]

    def residual(self, y: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def factor(self, y: np.ndarray, row: np.ndarray) -> Factor:
        raise NotImplementedError

    def set_reference(self, y: np.ndarray) -> None:
        """Hook before each correction (phase conditions)."""

    def point_data(self, y: np.ndarray, t: np.ndarray, prev: dict | None) -> dict:
        raise NotImplementedError

    def refine(self, kind: str, rec: Rec, opts: Options) -> Rec | None:
        """The located point made exact (or None to drop it); ``opts`` for any Newton."""
        return rec

    def skip_event(self, kind: str, a: Rec, b: Rec) -> bool:
        """True to ignore a detected sign change without locating it."""
        return False

    def after_accept(self, rec: Rec, count: int) -> Rec:
        return rec

    def stop(self, prev: Rec, new: Rec, recs: list[Rec]) -> str | None:
        return None

    def stall_coords(self, rec: Rec) -> np.ndarray | None:
        """A few numbers that a branch getting somewhere changes steadily (the first
        one a parameter); None (the default) switches stall detection off."""
        return None

    def on_stall(self, rec: Rec, opts: Options) -> tuple[Rec, str] | None:
        """A finer discretisation restarted at ``rec``, and what was done; None if
        the problem has none to offer (the branch then stops as incomplete)."""
        return None

    def describe(self, y: np.ndarray) -> str:
        return ""


STALL_WINDOW = 24  # accepted points looked back on to tell a stalled branch


def stalled(prob: Problem, recs: list[Rec]) -> bool:
    """True when the last points go back and forth over the same stretch.

    A continuation that runs to and fro (the tangent flipping at each step,
    typically a discretisation too coarse for the solution) turns back again and
    again in every coordinate of ``prob.stall_coords`` without getting anywhere;
    a fold turns once, and a branch along which only the state moves (the
    parameter constant) still gets somewhere in the state.
    """
    if len(recs) < STALL_WINDOW:
        return False
    last = recs[-STALL_WINDOW:]
    if prob.stall_coords(last[0]) is None:
        return False
    C = np.array([prob.stall_coords(r) for r in last])  # (window, k)
    d = np.diff(C, axis=0)
    path = np.sum(np.abs(d), axis=0)
    net = np.abs(C[-1] - C[0])
    d0 = d[:, 0][d[:, 0] != 0]
    turns = int(np.sum(d0[1:] * d0[:-1] < 0))
    return turns >= 6 and bool(np.all(net < 0.25 * path))


def _chord(
    prob: Problem, y0: np.ndarray, row: np.ndarray, target: float, opts: Options, fac: Factor
) -> tuple[np.ndarray, int] | None:
    """Newton-chord with a factorisation from the previous point (no new LU)."""
    y = np.array(y0, dtype=float)
    prev = np.inf
    for it in range(1, 2 * opts.max_newton + 1):
        with np.errstate(all="ignore"):
            G = prob.residual(y)
            if not np.all(np.isfinite(G)):
                return None
            dy = fac.solve(-np.append(G, row @ y - target))
        if not np.all(np.isfinite(dy)):
            return None
        y = y + dy
        step = np.max(np.abs(dy))
        if step <= opts.xtol * (1.0 + np.max(np.abs(y))):
            return y, it
        if it >= 2 and step > 0.5 * prev:  # too slow: let full Newton take over
            return None
        prev = step
    return None


def correct(
    prob: Problem, y0: np.ndarray, row: np.ndarray, target: float, opts: Options, maxit: int = 0
) -> tuple[np.ndarray, int, Factor] | None:
    """Newton on G(y) = 0, row . y = target.  None when it does not converge."""
    y = np.array(y0, dtype=float)
    prev = np.inf
    for it in range(1, (maxit or opts.max_newton) + 1):
        with np.errstate(all="ignore"):
            G = prob.residual(y)
            if not np.all(np.isfinite(G)):
                return None
            fac = prob.factor(y, row)
            dy = fac.solve(-np.append(G, row @ y - target))
        if not np.all(np.isfinite(dy)):
            return None
        y = y + dy
        step = np.max(np.abs(dy))
        if step <= opts.xtol * (1.0 + np.max(np.abs(y))):
            return y, it, fac
        if it >= 3 and step > 2.0 * prev:
            return None
        prev = step
    return None


def tangent(fac: Factor, W: np.ndarray, nvar: int) -> np.ndarray:
    """Unit tangent from the bordered factorisation (its row is the old tangent)."""
    e = np.zeros(nvar)
    e[-1] = 1.0
    t = fac.solve(e)
    return t / np.sqrt(t @ (W * t))


def _point_at(prob: Problem, a: Rec, s: float, opts: Options) -> Rec | None:
    """The branch point at arclength s from a along a's tangent."""
    row = prob.weights * a.t
    yp = a.y + s * a.t
    prob.set_reference(yp)
    sol = correct(prob, yp, row, row @ a.y + s, opts)
    if sol is None:
        return None
    y, nit, fac = sol
    t = tangent(fac, prob.weights, prob.nvar)
    return Rec(y, t, prob.point_data(y, t, a.data), nit=nit)


def _land(prob: Problem, a: Rec, b: Rec, idx: int, value: float, opts: Options) -> Rec | None:
    """The branch point between a and b where y[idx] == value exactly."""
    den = b.y[idx] - a.y[idx]
    frac = 0.5 if den == 0 else (value - a.y[idx]) / den
    y0 = a.y + frac * (b.y - a.y)
    y0[idx] = value  # exactly: a bound may be the edge of the system's domain
    row = np.zeros(prob.nvar)
    row[idx] = 1.0
    prob.set_reference(y0)
    sol = correct(prob, y0, row, value, opts)
    if sol is None:
        return None
    y = sol[0]
    y[idx] = value
    fac = prob.factor(y, prob.weights * a.t)
    t = tangent(fac, prob.weights, prob.nvar)
    if t @ (prob.weights * a.t) < 0:
        t = -t
    return Rec(y, t, prob.point_data(y, t, a.data), nit=sol[1])


def _locate(prob: Problem, a: Rec, b: Rec, key: str, opts: Options) -> Rec | None:
    """Zero of test ``key`` between a and b by the Illinois method in arclength."""
    fa, fb = a.data["tests"][key], b.data["tests"][key]
    if not (np.isfinite(fa) and np.isfinite(fb)) or fa * fb > 0:
        return None
    if fa == 0:
        return a
    if fb == 0:
        return b
    row = prob.weights * a.t
    sa, sb = 0.0, float(row @ (b.y - a.y))
    span = abs(sb)
    best = b
    for _ in range(60):
        s = sb - fb * (sb - sa) / (fb - fa)
        if not (min(sa, sb) < s < max(sa, sb)):
            s = 0.5 * (sa + sb)
        rec = _point_at(prob, a, s, opts)
        if rec is None:
            return None
        fs = rec.data["tests"][key]
        best = rec
        if fs == 0 or not np.isfinite(fs):
            break
        if fs * fb < 0:
            sa, fa = sb, fb
        else:
            fa *= 0.5
        sb, fb = s, fs
        if abs(sb - sa) <= opts.loc_tol * (1.0 + span):
            break
    return best


def _events(prob: Problem, a: Rec, b: Rec, opts: Options) -> list[tuple[float, Rec]]:
    found: list[tuple[float, Rec]] = []
    row = prob.weights * a.t
    if opts.detect:
        for ev in prob.events:
            da, db = a.data["tests"].get(ev.detect), b.data["tests"].get(ev.detect)
            if da is None or db is None:
                continue
            if ev.mode == "sign":
                hit = np.isfinite(da) and np.isfinite(db) and da * db < 0
            else:
                hit = da != db
            if not hit or prob.skip_event(ev.kind, a, b):
                continue
            rec = _locate(prob, a, b, ev.locate, opts)
            if rec is None:
                continue
            if a.kind and abs(row @ (rec.y - a.y)) < 1e-6 * abs(row @ (b.y - a.y)) + 1e-9:
                continue  # the start point itself (e.g. a BP we switched at)
            rec = prob.refine(ev.kind, rec, opts)
            if rec is None:
                continue
            rec.kind = ev.kind
            found.append((float(row @ (rec.y - a.y)), rec))
    for idx, value, _name in prob.user_points:
        if (a.y[idx] - value) * (b.y[idx] - value) < 0 or (b.y[idx] == value):
            rec = _land(prob, a, b, idx, value, opts)
            if rec is not None:
                rec.kind = "UZ"
                found.append((float(row @ (rec.y - a.y)), rec))
    found.sort(key=lambda z: z[0])
    return found


def _cap_at_bounds(prob: Problem, a: Rec, ds: float) -> float:
    """Shorten a step whose prediction would pass a bound by more than a small margin.

    The last step of a branch lands on its bound from a point beyond it; that
    point must stay where the model is defined. The margin is 5% of the range,
    and never more than half the bound's own size, so that a positive bound
    (a speed, a load, a stiffness) is never predicted past zero.
    """
    for idx, lo, hi, _name in prob.bounds:
        ti = a.t[idx]
        width = hi - lo
        if ti == 0 or not (np.isfinite(width) and width > 0):
            continue
        unit = (prob.param_value(idx, hi) - prob.param_value(idx, lo)) / width
        for bound, sign in ((lo, -1.0), (hi, 1.0)):
            bval = prob.param_value(idx, bound)
            margin = 0.05 * width
            if bval != 0 and unit > 0:
                margin = min(margin, 0.5 * abs(bval) / unit)
            target = bound + sign * margin
            pred = a.y[idx] + ds * ti
            inside = a.y[idx] >= lo if sign < 0 else a.y[idx] <= hi
            if inside and sign * (pred - target) > 0:
                ds = (target - a.y[idx]) / ti
    return ds


def _domain_errors(prob: Problem) -> tuple[type[BaseException], ...]:
    """The exceptions of the problem's system that mean "outside its domain"."""
    system = getattr(prob, "sys", None) or getattr(prob, "system", None)
    return tuple(getattr(system, "domain_errors", ()))


def _step(prob: Problem, a: Rec, yp: np.ndarray, row: np.ndarray, ds: float, a_fac, opts):
    """Correct the prediction yp onto the branch: chord steps with the previous
    factorisation when they converge, full Newton otherwise. (sol, chord)."""
    prob.set_reference(yp)
    sol, chord = None, False
    if opts.chord and a_fac is not None:
        ch = _chord(prob, yp, row, row @ a.y + ds, opts, a_fac)
        if ch is not None:
            # The tangent needs the exact Jacobian at the new point: one LU, which
            # also gives a final (quadratically convergent) Newton polish.
            yc, tgt = ch[0], row @ a.y + ds
            fac = prob.factor(yc, row)
            with np.errstate(all="ignore"):
                yc = yc + fac.solve(-np.append(prob.residual(yc), row @ yc - tgt))
            if np.all(np.isfinite(yc)):
                sol, chord = (yc, ch[1] + 1, fac), True
    if sol is None:
        sol = correct(prob, yp, row, row @ a.y + ds, opts)
    return sol, chord


def _land_from_prediction(
    prob: Problem, a: Rec, yp: np.ndarray, opts: Options
) -> tuple[Rec, str] | None:
    """The point on the first bound that the prediction yp passes, and the stop
    reason; None if it passes none or the landing fails."""
    hit = None
    for idx, lo, hi, _name in prob.bounds:
        for val, out in ((lo, yp[idx] < lo), (hi, yp[idx] > hi)):
            if out and yp[idx] != a.y[idx]:
                frac = (val - a.y[idx]) / (yp[idx] - a.y[idx])
                if hit is None or frac < hit[0]:
                    hit = (frac, idx, val)
    if hit is None:
        return None
    try:
        b = _land(prob, a, Rec(yp, a.t, {}), hit[1], hit[2], opts)
    except _domain_errors(prob):
        return None
    name = next(n for i, _lo, _hi, n in prob.bounds if i == hit[1])
    return (b, f"reached the bound {name} = {prob.param_value(hit[1], hit[2]):.10g}") if b else None


def run(prob: Problem, start: Rec, opts: Options) -> tuple[list[Rec], str]:
    """Continue from ``start`` along ``start.t``; return the points and the stop reason."""
    for idx, value, _name in prob.user_points:
        if abs(start.y[idx] - value) <= 1e-13 * (1 + abs(value)) and not start.kind:
            start.kind = "UZ"
    recs = [start]
    a = start
    a_fac = None
    ds = opts.ds
    if opts.t_start is None:
        opts.t_start = time.monotonic()
    W0 = prob.weights
    while True:
        if len(recs) >= opts.max_points:
            return recs, f"reached max_points = {opts.max_points}"
        if opts.time_limit is not None and time.monotonic() - opts.t_start > opts.time_limit:
            return recs, (
                f"incomplete: wall-time limit of {opts.time_limit:g} s reached after "
                f"{len(recs)} points at {prob.describe(a.y)}"
            )
        row = prob.weights * a.t
        ds = _cap_at_bounds(prob, a, ds)
        yp = a.y + ds * a.t
        sol, chord, outside = None, False, None
        try:
            sol, chord = _step(prob, a, yp, row, ds, a_fac, opts)
        except _domain_errors(prob) as exc:  # the step left the system's domain
            outside = str(exc)
        b = None
        if sol is not None:
            y, nit, fac = sol
            t = tangent(fac, prob.weights, prob.nvar)
            if t @ row >= opts.cos_min or ds <= 2 * opts.ds_min:
                b = Rec(y, t, prob.point_data(y, t, a.data), nit=nit)
        edge = None
        if b is None and outside is not None:
            # a bound at the edge of the domain: land on it from a directly
            landed = _land_from_prediction(prob, a, yp, opts)
            if landed is not None:
                b, edge = landed
                nit, fac = b.nit, None
        if b is None:
            ds *= 0.5
            if ds < opts.ds_min:
                why = (
                    f"the step left the system's domain: {outside}"
                    if outside is not None
                    else "Newton did not converge"
                    if sol is None
                    else "the tangent turned too fast"
                )
                return recs, (
                    f"step size fell below ds_min = {opts.ds_min:g} ({why}) at {prob.describe(a.y)}"
                )
            continue
        # Bounds: land exactly on the first bound crossed, then stop.
        hit = None
        for idx, lo, hi, name in prob.bounds:
            for val, out in ((lo, b.y[idx] < lo), (hi, b.y[idx] > hi)):
                if out:
                    frac = (val - a.y[idx]) / (b.y[idx] - a.y[idx])
                    if hit is None or frac < hit[0]:
                        hit = (frac, idx, val, name)
        stop = edge
        if hit is not None:
            land = _land(prob, a, b, hit[1], hit[2], opts)
            if land is None:
                return recs, f"could not land on the {hit[3]} bound"
            b = land
            stop = f"reached the bound {hit[3]} = {prob.param_value(hit[1], hit[2]):.10g}"
        why = prob.stop(a, b, recs)
        if why is not None:
            return recs, why
        if stalled(prob, recs + [b]):
            # go back to where the to and fro began and try a finer discretisation
            k = len(recs) - STALL_WINDOW + 1
            back = recs[k]
            new = prob.on_stall(back, opts)
            if new is None:
                return recs, (
                    f"incomplete: the branch stalled, going back and forth near "
                    f"{prob.describe(a.y)}; a finer discretisation may get past it"
                )
            del recs[k:]  # the to and fro goes; back comes again, refined
            a, note = new
            a.extra.setdefault("note", note)
            recs.append(a)
            a_fac, ds = None, opts.ds
            continue
        for _s, rec in _events(prob, a, b, opts):
            if np.max(np.abs(rec.y - b.y)) == 0 and rec.kind == "UZ":
                b.kind = b.kind or "UZ"
                continue
            recs.append(rec)
        recs.append(b)
        if opts.progress is not None:  # every accepted point, the last one too
            opts.progress(len(recs), opts.max_points, prob.describe(b.y))
        if stop is not None:
            return recs, stop
        # Closed curve: the last chord passes next to the start point.
        if len(recs) > 5:
            d = b.y - a.y
            w = prob.weights
            if w.shape == W0.shape and start.y.shape == a.y.shape:
                lam = np.clip(((start.y - a.y) @ (w * d)) / max(d @ (w * d), 1e-300), 0, 1)
                e = a.y + lam * d - start.y
                travelled = sum(abs(r.extra.get("ds", 0.0)) for r in recs)
                if np.sqrt(e @ (w * e)) < 0.1 * abs(ds) and travelled > 4 * abs(ds):
                    return recs, "closed on itself (a closed curve)"
        b.extra["ds"] = ds
        b2 = prob.after_accept(b, len(recs))
        # Same discretisation: this factorisation serves the next chord iterations.
        a_fac = fac if (b2 is b and hit is None) else None
        recs[-1] = b2
        a = b2
        fast, slow = (6, 11) if chord else (3, 6)
        if nit <= fast:
            ds = min(ds * opts.grow, opts.ds_max)
        elif nit >= slow:
            ds = max(ds * 0.7, opts.ds_min)


def both_ways(make, start_fn, opts: Options, direction: str) -> tuple[list[Rec], str, Problem]:
    """Run forward (+), backward (-) or both; 'both' returns one ordered list."""
    parts = []
    reasons = []
    dirs = {"both": (-1, 1), "+": (1,), "-": (-1,)}[direction]
    for sgn in dirs:
        prob = make()
        start = start_fn(prob)
        start = Rec(
            start.y,
            sgn * start.t,
            prob.point_data(start.y, sgn * start.t, None),
            kind=start.kind,
            extra=dict(start.extra),
        )
        recs, why = run(prob, start, opts)
        parts.append((sgn, recs, prob))
        reasons.append(why if len(dirs) == 1 else f"{'forward' if sgn > 0 else 'backward'}: {why}")
        if why.startswith("closed on itself"):
            break
    if len(parts) == 1:
        return parts[0][1], reasons[0], parts[0][2]
    (s0, r0, p0) = parts[0]
    if len(parts) == 2:
        (s1, r1, p1) = parts[1]
        merged = list(reversed(r0)) + r1[1:]
        return merged, "; ".join(reasons), p1
    return r0, reasons[0], p0
