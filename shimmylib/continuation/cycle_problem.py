"""The periodic-orbit problem: collocation, Floquet multipliers and the LPC system.

Unknowns y = [U (nodal values), T / T0, s]; equations: collocation
u' = T f(u, p) at the Gauss points, periodicity u(0) = u(1), and the integral
phase condition int (u - u_ref) . u_ref' dtau = 0 against the predicted orbit.
The Jacobian is assembled as one sparse matrix from vectorised blocks and
factorised by SuperLU; the Floquet multipliers come from condensing the same
blocks interval by interval into the monodromy matrix.

The LPC curve uses a minimally augmented collocation system: the bordered
derivative [[D, b], [c^T, 0]] of the periodic problem in (U, T) gives a scalar g
that vanishes at folds, with gradient -w^T (dD) v.  It lives here, next to the
cycle problem it extends, because refining an LPC point of a cycle branch needs it
too: :mod:`.cycles` and :mod:`.curves` both import from this module, and this
module imports neither.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ._engine import ColumnOrder, Event, Factor, Options, Problem, Rec, correct, tangent
from ._systems import Params
from .branch import Branch, SpecialPoint
from .collocation import Collocation, Orbit
from .cycle_linear import form_gradient
from .ode import ODE

__all__ = [
    "CycleProblem",
    "LPCCurveProblem",
    "transfer_matrices",
    "monodromy",
    "floquet_multipliers",
    "split_multipliers",
    "cycle_row",
    "cycle_curve_branch",
]


def transfer_matrices(col: Collocation, blk: np.ndarray) -> np.ndarray:
    """Per-interval maps u_j(0) -> u_j(1) of the linearised collocation, (N, n, n)."""
    N, m, n = col.N, col.m, col.n
    B = blk.reshape(N, m * n, (m + 1) * n)
    # Solve each square block for the other nodes given the left end.
    return -np.linalg.solve(B[:, :, n:], B[:, :, :n])[:, -n:, :]


def _ordered_product(P: np.ndarray) -> np.ndarray:
    """P[-1] @ ... @ P[0], by pairwise (vectorised) multiplication."""
    n = P.shape[-1]
    while P.shape[0] > 1:
        if P.shape[0] % 2:
            P = np.concatenate([P, np.eye(n)[None]], axis=0)
        P = P[1::2] @ P[0::2]
    return P[0]


def monodromy(col: Collocation, blk: np.ndarray) -> np.ndarray:
    """Monodromy matrix from the collocation blocks (N, m, n, m+1, n)."""
    return _ordered_product(transfer_matrices(col, blk))


def floquet_multipliers(col: Collocation, blk: np.ndarray, growth: float = 3.0) -> np.ndarray:
    """Floquet multipliers, accurate over a wide dynamic range.

    Eigenvalues of the monodromy matrix carry absolute errors of about eps |M|: fine
    while |M| is moderate (the usual case, taken directly).  For strongly unstable
    or nearly homoclinic orbits the small multipliers, the trivial one included,
    would drown; then consecutive intervals are grouped into K products P_k that
    each grow by at most about 10**growth, and the cyclic block matrix with the P_k
    below its diagonal is solved instead.  Its eigenvalues are the K-th roots of the
    multipliers, all of moderate size.
    """
    Phi = transfer_matrices(col, blk)
    N, n = Phi.shape[0], Phi.shape[1]
    M = _ordered_product(Phi)
    if not np.all(np.isfinite(M)) or np.linalg.norm(M, 2) <= 1e6:
        return np.linalg.eigvals(M)
    # Growth of the running product decides the groups.
    run = np.eye(n)
    level = np.empty(N)
    for j in range(N):
        run = Phi[j] @ run
        nr = np.linalg.norm(run, 2)
        level[j] = np.log10(max(nr, 1e-300))
        run /= nr
        if j:
            level[j] += level[j - 1]
    edges = np.flatnonzero(np.diff(np.floor(level / growth)) > 0) + 1
    edges = np.concatenate([[0], edges, [N]])
    K = edges.size - 1
    if K == 1:
        return np.linalg.eigvals(M)
    C = np.zeros((K * n, K * n))
    for k in range(K):
        r = ((k + 1) % K) * n
        C[r : r + n, k * n : (k + 1) * n] = _ordered_product(Phi[edges[k] : edges[k + 1]])
    C[np.abs(C) < 1e-200 * np.max(np.abs(C))] = 0.0  # no subnormal arithmetic
    cand = np.linalg.eigvals(C) ** K
    # Each multiplier appears K times, once per K-th root: group by relative
    # distance, largest first, and average each group.
    out = []
    left = np.arange(cand.size)
    for _ in range(n):
        c0 = cand[left[np.argmax(np.abs(cand[left]))]]
        d = np.abs(cand[left] - c0) / max(abs(c0), 1e-300)
        pick = left[np.argsort(d)[:K]]
        out.append(np.mean(cand[pick]))
        left = np.setdiff1d(left, pick)
    mu = np.array(out)
    return np.where(np.abs(mu.imag) <= 1e-12 * np.abs(mu), mu.real, mu)


def _n_above_one(mult: np.ndarray) -> int:
    """Nontrivial real multipliers greater than 1."""
    rest, _ = split_multipliers(mult)
    real = np.abs(rest.imag) <= 1e-8 * np.abs(rest)
    return int(np.sum(real & (rest.real > 1.0)))


def cycle_row(states: list[str], params: dict, d: dict) -> dict:
    """A branch table row of a cycle from its point data: parameters, the state at
    phase zero, period, extrema of each state, stability and residual."""
    orb = d["orbit"]
    row = dict(params)
    row.update(zip(states, orb.U[0], strict=True))
    row["period"] = d["period"]
    for j, st in enumerate(states):
        row[f"max_{st}"] = d["max"][j]
        row[f"min_{st}"] = d["min"][j]
    row["stable"] = d["stable"]
    row["residual"] = d["residual"]
    return row


def cycle_curve_branch(sys, pm, recs, why, curve, prob, extra=()) -> Branch:
    """The Branch of a two-parameter curve of cycle bifurcations (LPC, PD, NS): one
    cycle row per point, with the point data named in ``extra``."""
    rows, special, eigs, orbits = [], [], [], []
    for i, r in enumerate(recs):
        d = r.data
        orb = d["orbit"]
        p = pm.values(prob.unpack(r.y)[2])
        row = cycle_row(sys.states, p, d)
        row.update({c: d[c] for c in extra})
        row["newton_iterations"] = r.nit
        row["special"] = r.kind
        rows.append(row)
        eigs.append(d["eig"])
        orbits.append(orb)
        if r.kind:
            data = {c: d[c] for c in extra}
            data.update(period=d["period"], multipliers=d["eig"], orbit=orb)
            special.append(SpecialPoint(r.kind, dict(p), orb.U[0].copy(), data, i, system=sys))
    return Branch(
        curve, tuple(pm.names), pd.DataFrame(rows), special, why, eigs, orbits, sys.states,
        system=sys,
    )  # fmt: skip


def split_multipliers(mu: np.ndarray) -> tuple[np.ndarray, float]:
    """Remove the trivial multiplier (nearest 1); return the rest and its distance to 1."""
    k = int(np.argmin(np.abs(mu - 1.0)))
    return np.delete(mu, k), float(abs(mu[k] - 1.0))


def _halved(orb: Orbit) -> tuple[Collocation, np.ndarray, np.ndarray]:
    """The orbit's mesh with every interval halved, and its nodal values there."""
    tau = np.sort(np.concatenate([orb.tau, 0.5 * (orb.tau[1:] + orb.tau[:-1])]))
    col = Collocation(orb.col.n, 2 * orb.col.N, orb.col.m)
    U = orb.col.evaluate(orb.U, orb.tau, col.nodes_tau(tau))
    U[-1] = U[0]
    return col, tau, U


# what on_stall changes, restored when the finer mesh does not converge
# the factor of a point's tangent is within its last Newton step of the point: at most
# the Newton tolerance (default 1e-10, relative), with a margin
_SAME_POINT = 1e-8

_MESH_STATE = (
    "col", "tau", "nvar", "bounds", "user_points", "weights",
    "_jcache", "_last_factor", "ref_u", "ref_du",
)  # fmt: skip


class CycleProblem(Problem):
    """Collocation problem with ``len(pm.names)`` free parameters (1 for a branch)."""

    def __init__(
        self,
        sys: ODE,
        pm: Params,
        ntst: int,
        ncol: int,
        tau: np.ndarray,
        T0: float,
        user_points: dict[str, list[float]],
        adapt: int = 3,
        hopf_start: bool = False,
    ) -> None:
        self.sys, self.pm = sys, pm
        self.n = n = sys.n
        self.col = Collocation(n, ntst, ncol)
        self.tau = np.array(tau, dtype=float)
        self.T0 = float(T0)
        self.npar = len(pm.names)
        self.nvar = self.col.nu + 1 + self.npar
        self.adapt = adapt
        self.hopf_start = hopf_start
        # each state enters the arclength relative to its amplitude on the current
        # cycle (never below 1 in its own unit), so that a large state (a yaw rate of
        # 30 rad/s) does not hold the step to a sliver of the parameter range
        self.state_scale = np.ones(n)
        self._set_weights()
        self._user_values = user_points
        self._index_params()
        # a branch that stalls doubles its mesh, up to this many intervals
        self.max_ntst = max(4 * ntst, 160)
        self.events = [
            Event("BP", "bp_sign", "bp_sign"),
            Event("LPC", "lpc", "lpc"),
            Event("PD", "pd", "pd"),
            Event("NS", "ns_count", "ns", mode="count"),
        ]
        self.ref_u = None
        self.ref_du = None
        self._jcache = None
        # the sparse LU's column order, kept while the mesh keeps its intervals
        self.column_order = ColumnOrder()
        self.max_period = np.inf
        # parameters of the Hopf point the branch ran into, when it did (see stop)
        self.hopf_end: dict[str, float] | None = None
        # PD and NS crossings a finer mesh did not confirm (see refine)
        self.artefacts: list[str] = []

    # ------------------------------------------------------------ layout
    def _index_params(self) -> None:
        """Where the parameters sit in y (after the mesh values and the period)."""
        pm, nu = self.pm, self.col.nu
        self.bounds = [
            (nu + 1 + k, pm.scaled(k, pm.lo[k]), pm.scaled(k, pm.hi[k]), name)
            for k, name in enumerate(pm.names)
        ]
        self.user_points = [
            (nu + 1 + k, pm.scaled(k, v), name)
            for k, name in enumerate(pm.names)
            for v in self._user_values.get(name, [])
        ]

    def _set_weights(self) -> None:
        wn = self.col.node_weights(self.tau)
        states = np.outer(wn, 1.0 / self.state_scale**2).ravel()
        self.weights = np.concatenate([states, np.ones(1 + self.npar)])

    def unpack(self, y: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
        nu = self.col.nu
        return y[:nu].reshape(self.col.nnodes, self.n), self.T0 * y[nu], y[nu + 1 :]

    def pack(self, U: np.ndarray, T: float, s: np.ndarray) -> np.ndarray:
        return np.concatenate([U.ravel(), [T / self.T0], np.atleast_1d(s)])

    def param_value(self, idx: int, s: float) -> float:
        return self.pm.value(idx - self.col.nu - 1, s)

    def describe(self, y: np.ndarray) -> str:
        _, T, s = self.unpack(y)
        ps = ", ".join(f"{k} = {self.pm.value(i, s[i]):.10g}" for i, k in enumerate(self.pm.names))
        return f"{ps}, period {T:.6g}"

    def set_reference(self, y: np.ndarray) -> None:
        U, _, _ = self.unpack(y)
        self.ref_u, self.ref_du = self.col.at_collocation(U, self.tau)

    # ------------------------------------------------------------ equations
    def _eval(self, y: np.ndarray, jac: bool):
        col, n = self.col, self.n
        U, T, s = self.unpack(y)
        p = self.pm.values(s)
        u, du = col.at_collocation(U, self.tau)
        X = u.reshape(-1, n).T
        F = self.sys.f_batch(X, p).T.reshape(col.N, col.m, n)
        if not jac:
            return U, T, s, p, u, du, F, None, X
        Jc = self._jac_batch(X, p, s).reshape(col.N, col.m, n, 1, n)
        h = np.diff(self.tau)
        eye = np.eye(n)[None, None, :, None, :]
        D = col.Dc[None, :, None, :, None] / h[:, None, None, None, None]
        blk = D * eye - T * col.Lc[None, :, None, :, None] * Jc
        return U, T, s, p, u, du, F, blk, X

    def _jac_batch(self, X: np.ndarray, p: dict, s: np.ndarray) -> np.ndarray:
        """jac_batch, remembering the last call (the tangent factor and the Floquet
        multipliers of a point need the same Jacobians)."""
        key = (X.tobytes(), np.asarray(s).tobytes())
        if self._jcache is not None and self._jcache[0] == key:
            return self._jcache[1]
        J = self.sys.jac_batch(X, p)
        self._jcache = (key, J)
        return J

    def residual(self, y: np.ndarray) -> np.ndarray:
        U, T, s, p, u, du, F, _, _ = self._eval(y, False)
        h = np.diff(self.tau)
        rc = (du - T * F).ravel()
        rp = U[0] - U[-1]
        ph = np.sum(h[:, None] * self.col.w[None, :] * np.sum((u - self.ref_u) * self.ref_du, -1))
        return np.concatenate([rc, rp, [ph]])

    def _jac_parts(self, y: np.ndarray):
        """COO parts of the Jacobian of [collocation; periodicity; phase]."""
        col, n = self.col, self.n
        U, T, s, p, u, du, F, blk, X = self._eval(y, True)
        h = np.diff(self.tau)
        nc, nu = col.ncoll, col.nu
        rows = [col.blk_rows]
        cols = [col.blk_cols]
        vals = [blk.ravel()]
        ar = np.arange(nc)
        rows.append(ar)
        cols.append(np.full(nc, nu))
        vals.append(-self.T0 * F.ravel())
        for k, name in enumerate(self.pm.names):
            Fp = self.sys.jac_p_batch(X, p, name).T.ravel()
            rows.append(ar)
            cols.append(np.full(nc, nu + 1 + k))
            vals.append(-T * self.pm.scale[k] * Fp)
        ia = np.arange(n)
        rows += [nc + ia, nc + ia]
        cols += [ia, (col.nnodes - 1) * n + ia]
        vals += [np.ones(n), -np.ones(n)]
        phi = np.einsum("j,i,ik,jin->jkn", h, col.w, col.Lc, self.ref_du).ravel()
        rows.append(np.full(phi.size, nc + n))
        cols.append(col.node_cols)
        vals.append(phi)
        return rows, cols, vals, blk

    def factor(self, y: np.ndarray, row: np.ndarray) -> Factor:
        rows, cols, vals, _ = self._jac_parts(y)
        r = self.nvar - 1
        rows.append(np.full(self.nvar, r))
        cols.append(np.arange(self.nvar))
        vals.append(row)
        A = sp.csc_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(self.nvar, self.nvar),
        )
        fac = Factor(A, order=self.column_order)
        self._last_factor = (y.copy(), fac)
        return fac

    def _bp_sign(self, y: np.ndarray, t: np.ndarray) -> float:
        """Sign of det [[G_y], [w t]]: flips at branch points of cycles.

        The factor just used for the tangent at y has the previous tangent as its
        border; det is linear in the border row and vanishes for rows orthogonal to
        t, so its sign agrees as long as the two tangents point the same way.  That
        factor was made before the last Newton correction (a step below the Newton
        tolerance), so it is taken for y when it lies that close: a sign can only
        differ within such a step of the branch point itself.
        """
        last = getattr(self, "_last_factor", None)
        if last is not None and np.max(np.abs(y - last[0])) <= _SAME_POINT * (
            1 + np.max(np.abs(y))
        ):
            return last[1].det_sign()
        if self.ref_du is None:
            self.set_reference(y)
        try:
            return self.factor(y, self.weights * t).det_sign()
        except RuntimeError:  # exactly singular: at the branch point itself (a switch)
            return np.nan

    # ------------------------------------------------------------ data per point
    def point_data(self, y: np.ndarray, t: np.ndarray, prev: dict | None) -> dict:
        U, T, s, p, u, du, F, blk, X = self._eval(y, True)
        mult = floquet_multipliers(self.col, blk)
        rest, triv = split_multipliers(mult)
        amax, amin = self.col.extrema(U, self.tau)
        res = float(max(np.max(np.abs(du - T * F)), np.max(np.abs(U[0] - U[-1]))))
        upper = rest[rest.imag > 1e-8 * (1 + np.abs(rest))]
        tests = {
            "lpc": float(t[self.col.nu + 1]),
            "pd": float(np.prod(1.0 + mult).real),
            "ns_count": int(np.sum(np.abs(upper) > 1.0)),
            "ns": float(np.prod(np.abs(upper) - 1.0)) if upper.size else np.nan,
        }
        zero = np.max(amax - amin) <= 1e-12 * (1 + np.max(np.abs(amax)))
        if any(ev.kind == "BP" for ev in self.events):
            # Undefined on the zero-amplitude orbit at a Hopf point (no phase condition).
            tests["bp_sign"] = np.nan if zero else self._bp_sign(y, t)
        # The zero-amplitude orbit at a Hopf point is the equilibrium: exp(+-i omega T) = 1
        # is a double multiplier, and the one left after the trivial one is 1 up to
        # rounding. Its stability is that of the other modes, not of rounding.
        decide = split_multipliers(rest)[0] if zero and rest.size else rest
        stable = bool(decide.size == 0 or np.max(np.abs(decide)) < 1.0)
        return {
            "tests": tests,
            "eig": mult,
            "stable": stable,
            "residual": res,
            "period": T,
            "max": amax,
            "min": amin,
            "trivial": triv,
            "orbit": Orbit(self.col, self.tau, U, T),
            "amp": float(np.max(amax - amin) / 2.0),
        }

    def skip_event(self, kind: str, a: Rec, b: Rec) -> bool:
        if kind in ("BP", "LPC") and a.extra.get("switch"):
            # The first step of a switched branch leaves the point it started at,
            # where the parameter is stationary along the new branch (a pitchfork).
            return True
        # A fold needs the parameter to turn; on a branch that is vertical to
        # rounding (a homoclinic approach, an undamped family) the sign is noise.
        if kind == "LPC":
            return max(abs(a.data["tests"]["lpc"]), abs(b.data["tests"]["lpc"])) < 1e-7
        if kind == "BP":
            # A branch point of cycles moves one real multiplier through +1; without
            # that, a flip of the determinant's sign is rounding (large multipliers).
            return _n_above_one(a.data["eig"]) == _n_above_one(b.data["eig"])
        return False

    def refine_lpc(self, rec: Rec, tol: float = 1e-10) -> Rec:
        """Newton on the minimally augmented LPC system (collocation + g = 0)."""
        nu = self.col.nu
        v = rec.t[: nu + 1] / np.linalg.norm(rec.t[: nu + 1])
        lp = LPCCurveProblem(
            self.sys, self.pm, self.col.N, self.col.m, self.tau, self.T0, {}, None, (v, v)
        )
        lp.set_reference(rec.y)
        y = rec.y.copy()
        for _ in range(15):
            with np.errstate(all="ignore"):
                dy = lp.factor(y, None).solve(-lp.residual(y))
            if not np.all(np.isfinite(dy)):
                return rec
            y = y + dy
            if np.max(np.abs(dy)) <= tol * (1 + np.max(np.abs(y))):
                break
        else:
            return rec
        if abs(y[-1] - rec.y[-1]) > 1e-3 or np.max(np.abs(y - rec.y)) > 1e-2 * (
            1 + np.max(np.abs(rec.y))
        ):
            return rec  # Newton went elsewhere: keep the located point
        self.set_reference(y)
        fac = self.factor(y, self.weights * rec.t)
        t = tangent(fac, self.weights, self.nvar)
        out = Rec(y, t, self.point_data(y, t, rec.data), nit=rec.nit, extra=dict(rec.extra))
        out.extra["refined"] = True
        out.extra["residual_defining"] = float(np.max(np.abs(lp.residual(y))))
        return out

    def refine(self, kind: str, rec: Rec, opts: Options) -> Rec | None:
        if kind == "LPC" and self.npar == 1:
            out = self.refine_lpc(rec)
            rest, _ = split_multipliers(out.data["eig"])
            if rest.size:  # the second multiplier at +1
                out.extra["multiplier"] = float(rest[np.argmin(np.abs(rest - 1.0))].real)
            return out
        mult = rec.data["eig"]
        rest, _ = split_multipliers(mult)
        if kind == "PD":
            k = int(np.argmin(np.abs(rest + 1.0)))
            if abs(rest[k] + 1.0) > 1e-4:
                return None
            rec.extra["multiplier"] = float(rest[k].real)
            if not self._persists_on_finer_mesh(rec, kind, opts):
                return None
        elif kind == "BP":
            k = int(np.argmin(np.abs(rest - 1.0)))
            if abs(rest[k] - 1.0) > 1e-4:
                return None  # no second multiplier at +1: not a branch point of cycles
            rec.extra["multiplier"] = float(rest[k].real)
            if self.npar == 1:
                # the branch's direction in physical units, for switching at the point
                tU, _, _ = self.unpack(rec.t)
                nu = self.col.nu
                rec.extra["direction"] = {
                    "name": self.pm.names[0],
                    "U": tU.copy(),
                    "T": self.T0 * float(rec.t[nu]),
                    "p": float(self.pm.scale[0] * rec.t[nu + 1]),
                }
        elif kind == "NS":
            up = rest[rest.imag > 1e-6]
            if not up.size:
                return None
            k = int(np.argmin(np.abs(np.abs(up) - 1.0)))
            if abs(abs(up[k]) - 1.0) > 1e-4:
                return None
            rec.extra["multiplier"] = complex(up[k])
            rec.extra["theta"] = float(np.angle(up[k]))
            if not self._persists_on_finer_mesh(rec, kind, opts):
                return None
        return rec

    def _persists_on_finer_mesh(
        self, rec: Rec, kind: str, opts: Options, tol: float = 1e-2
    ) -> bool:
        """Solve the located cycle again on twice the mesh intervals: does its critical
        multiplier stay on the unit circle?

        A fast mode the mesh does not resolve (a contact patch's lateral mode, more
        than a hundred oscillations per shimmy period) is mapped by Gauss collocation
        almost onto the unit circle instead of near zero, and can seem to cross it. A
        crossing that moves away by more than ``tol`` on the finer mesh is such an
        artefact: it is not reported, and the branch's notes say where it was.
        """
        if self.npar != 1:
            return True
        N, k = self.col.N, self.npar
        col, tau, U = _halved(rec.data["orbit"])
        fine = CycleProblem(self.sys, self.pm, col.N, col.m, tau, self.T0, {}, adapt=0)
        fine.state_scale = self.state_scale
        fine._set_weights()
        y = fine.pack(U, rec.data["orbit"].T, rec.y[-k:])
        e = np.zeros(fine.nvar)
        e[-1] = 1.0  # at the located parameter
        fine.set_reference(y)
        sol = correct(fine, y, e, y[-1], opts, maxit=30)
        if sol is None:
            return True  # no verdict: keep the point
        y = sol[0]
        blk = fine._eval(y, True)[7]
        rest, _ = split_multipliers(floquet_multipliers(fine.col, blk))
        if kind == "PD":
            gap = float(np.min(np.abs(rest + 1.0)))
        else:
            up = rest[rest.imag > 1e-6]
            gap = float(np.min(np.abs(np.abs(up) - 1.0))) if up.size else np.inf
        rec.extra["finer_mesh_gap"] = gap
        if gap <= tol:
            return True
        self.artefacts.append(
            f"{kind} point on {N} mesh intervals at {self.describe(rec.y)} not reported: "
            f"on {2 * N} intervals its multiplier lies {gap:.3g} off the unit circle "
            "(an unresolved fast mode); a finer mesh (ntst) shows the branch as it is"
        )
        return False

    def after_accept(self, rec: Rec, count: int) -> Rec:
        rec = self._rescale(rec)
        if not self.adapt or count % self.adapt:
            return rec
        U, T, s = self.unpack(rec.y)
        new_tau = self.col.adapt_mesh(U, self.tau)
        if np.max(np.abs(new_tau - self.tau)) < 1e-3 / self.col.N:
            return rec
        pts = self.col.nodes_tau(new_tau)
        Un = self.col.evaluate(U, self.tau, pts)
        Un[-1] = Un[0]
        tU, _, _ = self.unpack(rec.t)
        tn = self.col.evaluate(tU, self.tau, pts)
        tn[-1] = tn[0]
        self.tau = new_tau
        self._set_weights()
        y = self.pack(Un, T, s)
        t = np.concatenate([tn.ravel(), rec.t[self.col.nu :]])
        t /= np.sqrt(t @ (self.weights * t))
        return Rec(y, t, rec.data, rec.kind, rec.nit, rec.extra)

    def stall_coords(self, rec: Rec) -> np.ndarray:
        # the parameter, the amplitude and the period
        return np.array([rec.y[-self.npar], rec.data["amp"], rec.data["period"]])

    def on_stall(self, rec: Rec, opts: Options) -> tuple[Rec, str] | None:
        """Twice the mesh intervals, restarted from the orbit of ``rec``."""
        N = self.col.N
        if 2 * N > self.max_ntst:
            return None
        k = self.npar
        T, s = self.T0 * rec.y[-1 - k], rec.y[-k:]
        col, tau, U = _halved(rec.data["orbit"])  # from the mesh it was computed on
        keep = {a: getattr(self, a, None) for a in _MESH_STATE}
        self.col, self.tau = col, tau
        self.nvar = col.nu + 1 + k
        self._index_params()
        self._set_weights()
        self._jcache = None
        self._last_factor = None
        y = self.pack(U, T, s)
        e = np.zeros(self.nvar)
        e[-1] = 1.0
        self.set_reference(y)
        sol = correct(self, y, e, y[-1], opts, maxit=30)  # at the same parameter
        if sol is None:
            for a, v in keep.items():  # as it was: the caller stops the branch here
                setattr(self, a, v)
            return None
        y, nit, _ = sol
        self.set_reference(y)
        t = tangent(self.factor(y, e), self.weights, self.nvar)
        if t[-1] * rec.t[-1] < 0:  # keep going the way the branch went
            t = -t
        new = Rec(y, t, self.point_data(y, t, rec.data), rec.kind, nit, dict(rec.extra))
        return new, f"mesh refined from {N} to {2 * N} intervals"

    def _rescale(self, rec: Rec) -> Rec:
        """New state scales when an amplitude has moved by more than half its scale."""
        U, _, _ = self.unpack(rec.y)
        target = np.maximum(1.0, 0.5 * np.ptp(U, axis=0))
        ratio = target / self.state_scale
        if np.all((ratio < 1.5) & (ratio > 1 / 1.5)):
            return rec
        self.state_scale = target
        self._set_weights()
        t = rec.t / np.sqrt(rec.t @ (self.weights * rec.t))
        return Rec(rec.y, t, rec.data, rec.kind, rec.nit, rec.extra)

    def stop(self, prev: Rec, new: Rec, recs: list[Rec]) -> str | None:
        """Stop at zero amplitude (a Hopf point) or where the period grows without
        bound at a fixed parameter (a homoclinic orbit)."""
        Ua, _, sa = self.unpack(prev.y)
        Ub, Tb, sb = self.unpack(new.y)
        if Tb > self.max_period:
            return f"the period exceeds max_period = {self.max_period:g} at {self.describe(new.y)}"
        k = 25
        if len(recs) > k:
            last = recs[-k:]
            spread = np.ptp([r.y[-self.npar :] for r in last] + [sb], axis=0)
            periods = np.array([r.data["period"] for r in last] + [Tb])
            if (
                np.max(spread) < 1e-7
                and np.all(np.diff(periods) > 0)
                and (periods[-1] > 1.05 * periods[0])
            ):
                return (
                    f"the period grows without bound at {self.describe(new.y)}: "
                    "the branch approaches a homoclinic orbit"
                )
        if prev.data["amp"] == 0.0 or len(recs) < 2:
            return None
        w = self.weights[: self.col.nu].reshape(-1, self.n)
        ca, cb = Ua - np.sum(w * Ua, 0), Ub - np.sum(w * Ub, 0)
        corr = np.sum(w * ca * cb)
        if corr < 0:
            # Parameters are even in the signed amplitude near a Hopf point: fit
            # p(A) through the last three points and evaluate at A = 0.
            amps = [prev.data["amp"], -new.data["amp"]]
            ss = [sa, sb]
            if len(recs) >= 2 and recs[-2].data.get("amp", 0) > 0:
                amps.insert(0, recs[-2].data["amp"])
                ss.insert(0, self.unpack(recs[-2].y)[2])
            vals = []
            for i in range(self.npar):
                coef = np.polyfit(amps, [z[i] for z in ss], len(amps) - 1)
                vals.append(self.pm.value(i, np.polyval(coef, 0.0)))
            self.hopf_end = dict(zip(self.pm.names, vals, strict=True))
            ps = ", ".join(f"{k} = {v:.8g}" for k, v in self.hopf_end.items())
            return f"reached zero amplitude: the branch ends at a Hopf point near {ps}"
        return None


class LPCCurveProblem(CycleProblem):
    """Collocation in (U, T, s1, s2) plus g = 0 from the bordered (U, T) derivative."""

    def __init__(self, sys, pm, ntst, ncol, tau, T0, ups, opts, bc):
        super().__init__(sys, pm, ntst, ncol, tau, T0, ups, adapt=0)
        self.events = []
        self.opts = opts
        self.b, self.c = bc

    def _bordered(self, rows, cols, vals):
        """LU of [[D, b], [c^T, 0]] with D the (U, T) block."""
        nu = self.col.nu
        r = np.concatenate(rows)
        cc = np.concatenate(cols)
        v = np.concatenate(vals)
        keep = cc <= nu
        m = nu + 2
        r2 = np.concatenate([r[keep], np.arange(nu + 1), np.full(nu + 1, nu + 1)])
        c2 = np.concatenate([cc[keep], np.full(nu + 1, nu + 1), np.arange(nu + 1)])
        v2 = np.concatenate([v[keep], self.b, self.c])
        return spla.splu(sp.csc_matrix((v2, (r2, c2)), shape=(m, m)))

    def _g(self, y):
        rows, cols, vals, blk = self._jac_parts(y)
        lu = self._bordered(rows, cols, vals)
        e = np.zeros(self.col.nu + 2)
        e[-1] = 1.0
        vg = lu.solve(e)
        wg = lu.solve(e, trans="T")
        return rows, cols, vals, vg[:-1], vg[-1], wg[:-1]

    def residual(self, y: np.ndarray) -> np.ndarray:
        base = super().residual(y)
        g = self._g(y)[4]
        return np.append(base, g)

    def _grad_g(self, y, v, w):
        """-w^T (d/dy D) v: the collocation blocks' part, and D's period column -T0 F."""
        col, n = self.col, self.n
        wc = w[: col.ncoll].reshape(-1, n)  # collocation rows (N m, n)
        vT = v[col.nu]
        grad = form_gradient(self, y, wc, v[: col.nu].reshape(col.nnodes, n))
        U, T, s = self.unpack(y)
        p = self.pm.values(s)
        u, _ = col.at_collocation(U, self.tau)
        X = u.reshape(-1, n).T
        Jtw = np.einsum("ma,mab->mb", wc, self.sys.jac_batch(X, p))
        G = (-self.T0 * vT * Jtw).reshape(col.N, col.m, n)
        gU = np.zeros((col.nnodes, n))
        np.add.at(gU, col.idx, np.einsum("ik,jin->jkn", col.Lc, G))
        grad[: col.nu] += gU.ravel()
        for k, name in enumerate(self.pm.names):
            Fp = self.sys.jac_p_batch(X, p, name).T
            grad[col.nu + 1 + k] -= self.T0 * vT * np.sum(wc * Fp) * self.pm.scale[k]
        return -grad

    def factor(self, y: np.ndarray, row: np.ndarray | None) -> Factor:
        """The Newton matrix; with ``row`` None (one free parameter) it is square."""
        rows, cols, vals, v, g, w = self._g(y)
        grad = self._grad_g(y, v, w)
        nv = self.nvar
        rows = rows + [np.full(nv, self.col.nu + 1)]
        cols = cols + [np.arange(nv)]
        vals = vals + [grad]
        if row is not None:
            rows.append(np.full(nv, self.col.nu + 2))
            cols.append(np.arange(nv))
            vals.append(row)
        A = sp.csc_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nv, nv)
        )
        return Factor(A, order=self.column_order)

    def point_data(self, y: np.ndarray, t: np.ndarray, prev: dict | None) -> dict:
        d = super().point_data(y, t, prev)
        rest, _ = split_multipliers(d["eig"])
        rest2, _ = split_multipliers(rest)  # the second multiplier 1 of the fold
        d["stable"] = bool(rest2.size == 0 or np.max(np.abs(rest2)) < 1.0)
        d["residual"] = float(max(d["residual"], abs(self._g(y)[4])))
        d["tests"] = {}
        return d

    def after_accept(self, rec: Rec, count: int) -> Rec:
        _, _, _, v, _, w = self._g(rec.y)
        self.b = w / np.linalg.norm(w)
        self.c = v / np.linalg.norm(v)
        return rec

    def stop(self, prev: Rec, new: Rec, recs: list[Rec]) -> str | None:
        return None

    def on_stall(self, rec: Rec, opts: Options) -> None:
        return None  # the borders b, c live on this mesh: stop as incomplete instead

    def param_value(self, idx: int, s: float) -> float:
        return self.pm.value(idx - self.col.nu - 1, s)
