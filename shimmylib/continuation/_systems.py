"""Parameter scaling, derivative helpers, Hopf/fold defining systems, l1."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .ode import ODE, ContinuationError

_H_DIR = 1e-6  # central differences of jac for the Newton matrices


class ParamPoint(dict):
    """The parameters of one continuation step by name, with the system's own vector of them.

    A system that reads its parameters as a vector (the generated models:
    ``param_vector``, ``param_names``) takes ``vector`` from here instead of
    building it from the names at every evaluation; ``owner`` is that system and
    ``checked`` whether it has validated the vector. Read-only, so that the names
    and the vector cannot part: ``dict(p)`` is a plain copy to change.
    """

    __slots__ = ("vector", "owner", "checked")

    def __init__(self, values: dict[str, float], vector: np.ndarray, owner: object) -> None:
        super().__init__(values)
        vector.setflags(write=False)
        self.vector, self.owner, self.checked = vector, owner, False

    def _read_only(self, *args, **kwargs):
        raise TypeError("a ParamPoint is read-only; change a copy, dict(p)")

    def __reduce__(self):
        # pickled and copied as the plain dict of its values (the vector is the
        # system's business, and the system may not pickle)
        return (dict, (dict(self),))

    __setitem__ = __delitem__ = __ior__ = _read_only  # type: ignore[assignment]
    update = pop = popitem = setdefault = clear = _read_only  # type: ignore[assignment]


class Params:
    """Continuation parameters in scaled form p = p0 + scale * s.

    The scale is the width of the bounds (or |p0|), so that a parameter in metres
    and one in newtons move by comparable amounts per unit arclength.
    """

    def __init__(
        self,
        sys: ODE,
        base: Mapping[str, float],
        names: Sequence[str],
        bounds: Mapping[str, tuple[float, float]],
    ) -> None:
        self.sys = sys
        self.base = {k: float(v) for k, v in base.items()}
        self.names = list(names)
        self.p0 = np.array([self.base[k] for k in self.names])
        self.lo = np.array([bounds[k][0] for k in self.names], dtype=float)
        self.hi = np.array([bounds[k][1] for k in self.names], dtype=float)
        sc = []
        for k in range(len(self.names)):
            lo, hi = self.lo[k], self.hi[k]
            width = hi - lo
            if np.isfinite(width) and width > 0:
                sc.append(width)
            else:
                sc.append(max(abs(self.p0[k]), 1.0))
        self.scale = np.array(sc)

        # Scaled values of bounds and user points map back to the exact user values.
        self._exact: list[dict[float, float]] = [{0.0: float(v)} for v in self.p0]
        # a system with a parameter vector gets it with the names (ParamPoint)
        self._vector = None
        order = getattr(sys, "param_names", None)
        if callable(getattr(sys, "param_vector", None)) and order is not None:
            order = list(order)
            if all(n in order for n in self.names) and all(n in self.base for n in order):
                P0 = np.array([self.base[n] for n in order], dtype=float)
                self._vector = (P0, [order.index(n) for n in self.names])

    def values(self, s: np.ndarray) -> dict[str, float]:
        p = dict(self.base)
        for k, name in enumerate(self.names):
            p[name] = self.value(k, s[k])
        if self._vector is None:
            return p
        P0, index = self._vector
        P = P0.copy()
        P[index] = [p[n] for n in self.names]
        return ParamPoint(p, P, self.sys)

    def scaled(self, k: int, value: float) -> float:
        sv = float((value - self.p0[k]) / self.scale[k])
        if np.isfinite(sv):
            self._exact[k][sv] = float(value)
        return sv

    def value(self, k: int, s: float) -> float:
        s = float(s)
        hit = self._exact[k].get(s)
        return hit if hit is not None else float(self.p0[k] + self.scale[k] * s)


def check_bounds(
    sys: ODE, names: Sequence[str], bounds: Mapping[str, tuple[float, float]], base: Mapping
) -> dict[str, tuple[float, float]]:
    """Validate names and bounds; the start must lie inside (bounds are inclusive)."""
    out = {}
    for name in names:
        sys.check_param(name)
        if name not in bounds:
            raise ContinuationError(f"no bounds given for parameter {name!r}")
        try:
            lo, hi = (float(v) for v in bounds[name])
        except (TypeError, ValueError):
            raise ContinuationError(f"bounds for {name!r} must be a pair (lo, hi)") from None
        if not lo < hi:
            raise ContinuationError(f"bounds for {name!r} must have lo < hi, got ({lo}, {hi})")
        v = base[name]
        if not lo <= v <= hi:
            raise ContinuationError(
                f"the start value {name} = {v:.10g} lies outside the bounds [{lo:g}, {hi:g}]"
            )
        out[name] = (lo, hi)
    return out


def check_user_points(user_points, names: Sequence[str]) -> dict[str, list[float]]:
    if not user_points:
        return {}
    if not isinstance(user_points, Mapping):
        raise ContinuationError("user_points must be a mapping name -> list of values")
    out = {}
    for k, v in user_points.items():
        if k not in names:
            raise ContinuationError(
                f"user_points given for {k!r}, but the branch is continued in {', '.join(names)}"
            )
        out[k] = [float(z) for z in np.atleast_1d(v)]
    return out


def newton_square(res, jacf, z0: np.ndarray, tol: float = 1e-10, maxit: int = 30):
    """Plain Newton for a square system; None on failure."""
    z = np.array(z0, dtype=float)
    for _ in range(maxit):
        with np.errstate(all="ignore"):
            r = res(z)
            try:
                dz = np.linalg.solve(jacf(z), -r)
            except np.linalg.LinAlgError:
                return None
        if not np.all(np.isfinite(dz)):
            return None
        z = z + dz
        if np.max(np.abs(dz)) <= tol * (1 + np.max(np.abs(z))):
            return z
    return None


def jac_dirs(sys: ODE, x: np.ndarray, p: Mapping, vs: Sequence[np.ndarray]) -> list[np.ndarray]:
    """For each v: the matrix M with M[:, k] = d/dx_k (J(x) v) (central differences)."""
    n = x.size
    h = _H_DIR * (1.0 + np.max(np.abs(x)))
    out = [np.empty((n, n)) for _ in vs]
    if sys.has_batch or not sys.has_jac:
        X = np.concatenate([x[:, None] + h * np.eye(n), x[:, None] - h * np.eye(n)], axis=1)
        Js = sys.jac_batch(X, p)
        for k in range(n):
            D = (Js[k] - Js[n + k]) / (2 * h)
            for M, v in zip(out, vs, strict=True):
                M[:, k] = D @ v
        return out
    for k in range(n):
        xp, xm = x.copy(), x.copy()
        xp[k] += h
        xm[k] -= h
        D = (sys.jac(xp, p) - sys.jac(xm, p)) / (2 * h)
        for M, v in zip(out, vs, strict=True):
            M[:, k] = D @ v
    return out


def _param_step(value: float) -> float:
    """The step of the central differences in a parameter."""
    return 1e-6 * max(1.0, abs(value))


def jac_pdir(sys: ODE, x: np.ndarray, p: Mapping, name: str) -> np.ndarray:
    """dJ/dp[name] by central differences."""
    h = _param_step(p[name])
    qp, qm = dict(p), dict(p)
    qp[name] += h
    qm[name] -= h
    return (sys.jac(x, qp) - sys.jac(x, qm)) / (2 * h)


def second_derivatives(
    sys: ODE, x: np.ndarray, p: Mapping, vs: Sequence[np.ndarray], names: Sequence[str]
) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray]]:
    """What a Newton matrix of a Hopf or fold curve needs beyond J, by central differences.

    Returns ``(jac_dirs(sys, x, p, vs), [dJ/dp[name]], [df/dp[name]])``.  A system
    whose ``jac_batch`` takes one parameter vector per column (shimmylib's generated
    models: ``param_vector``) gets the state and the parameter steps in one batch,
    and every df/dp from one ``jac_params``; others go name by name.
    """
    names = list(names)
    by_columns = sys.has_batch and callable(getattr(sys, "param_vector", None))
    if not by_columns:
        return (
            jac_dirs(sys, x, p, vs),
            [jac_pdir(sys, x, p, nm) for nm in names],
            [sys.jac_p(x, p, nm) for nm in names],
        )
    n, k = x.size, len(names)
    h = _H_DIR * (1.0 + np.max(np.abs(x)))
    X = np.concatenate(
        [x[:, None] + h * np.eye(n), x[:, None] - h * np.eye(n), np.repeat(x[:, None], 2 * k, 1)],
        axis=1,
    )
    P0 = sys.param_vector(p)
    P = np.repeat(P0[:, None], 2 * n + 2 * k, axis=1)
    where = {nm: i for i, nm in enumerate(sys.param_names)}
    index = [where[nm] for nm in names]
    hp = [_param_step(p[nm]) for nm in names]
    for j, (i, hj) in enumerate(zip(index, hp, strict=True)):
        P[i, 2 * n + 2 * j] = P0[i] + hj
        P[i, 2 * n + 2 * j + 1] = P0[i] - hj
    Js = sys.jac_batch(X, P)
    out = [np.empty((n, n)) for _ in vs]
    for c in range(n):
        D = (Js[c] - Js[n + c]) / (2 * h)
        for M, v in zip(out, vs, strict=True):
            M[:, c] = D @ v
    dJ = [(Js[2 * n + 2 * j] - Js[2 * n + 2 * j + 1]) / (2 * hp[j]) for j in range(k)]
    JP = sys.jac_params(x, p)
    return out, dJ, [JP[:, i] for i in index]


class _LastJacobian:
    """The state Jacobian of the latest (x, p), kept: a Newton step asks for it in the
    residual and again in the Newton matrix at the same point, and so does point_data."""

    sys: ODE
    _last: tuple | None = None

    def f_jac_at(self, x: np.ndarray, p: Mapping) -> tuple[np.ndarray, np.ndarray]:
        """f and J at (x, p), from one evaluation where the system has one."""
        pk = p.vector.tobytes() if type(p) is ParamPoint else tuple(p.items())
        key = (x.tobytes(), pk)
        if self._last is None or self._last[0] != key:
            f, J = self.sys.f_and_jac(x, p)
            f, J = np.array(f, dtype=float), np.array(J, dtype=float)
            f.setflags(write=False)  # shared by their callers: none may change them
            J.setflags(write=False)
            self._last = (key, f, J)
        return self._last[1], self._last[2]

    def jac_at(self, x: np.ndarray, p: Mapping) -> np.ndarray:
        return self.f_jac_at(x, p)[1]


class HopfSystem(_LastJacobian):
    """f = 0, J q = i omega q, normalisation conj(c) . q = 1, in real form.

    Unknowns z = [x, qr, qi, omega, s_1..s_k] (scaled parameters last).
    """

    def __init__(self, pm: Params, c: np.ndarray) -> None:
        self.pm = pm
        self.sys = pm.sys
        self.n = self.sys.n
        self.c = np.asarray(c, dtype=complex)

    def split(self, z: np.ndarray):
        n = self.n
        return z[:n], z[n : 2 * n], z[2 * n : 3 * n], z[3 * n], z[3 * n + 1 :]

    def residual(self, z: np.ndarray) -> np.ndarray:
        x, qr, qi, w, s = self.split(z)
        p = self.pm.values(s)
        f, J = self.f_jac_at(x, p)
        cr, ci = self.c.real, self.c.imag
        return np.concatenate(
            [
                f,
                J @ qr + w * qi,
                J @ qi - w * qr,
                [cr @ qr + ci @ qi - 1.0, cr @ qi - ci @ qr],
            ]
        )

    def jacobian(self, z: np.ndarray) -> np.ndarray:
        n = self.n
        x, qr, qi, w, s = self.split(z)
        p = self.pm.values(s)
        J = self.jac_at(x, p)
        (Hr, Hi), dJs, fps = second_derivatives(self.sys, x, p, [qr, qi], self.pm.names)
        k = len(self.pm.names)
        M = np.zeros((3 * n + 2, 3 * n + 1 + k))
        eye = np.eye(n)
        M[:n, :n] = J
        M[n : 2 * n, :n] = Hr
        M[n : 2 * n, n : 2 * n] = J
        M[n : 2 * n, 2 * n : 3 * n] = w * eye
        M[n : 2 * n, 3 * n] = qi
        M[2 * n : 3 * n, :n] = Hi
        M[2 * n : 3 * n, n : 2 * n] = -w * eye
        M[2 * n : 3 * n, 2 * n : 3 * n] = J
        M[2 * n : 3 * n, 3 * n] = -qr
        cr, ci = self.c.real, self.c.imag
        M[3 * n, n : 2 * n] = cr
        M[3 * n, 2 * n : 3 * n] = ci
        M[3 * n + 1, n : 2 * n] = -ci
        M[3 * n + 1, 2 * n : 3 * n] = cr
        for j in range(k):
            sc = self.pm.scale[j]
            col = 3 * n + 1 + j
            M[:n, col] = fps[j] * sc
            dJ = dJs[j] * sc
            M[n : 2 * n, col] = dJ @ qr
            M[2 * n : 3 * n, col] = dJ @ qi
        return M


class FoldSystem(_LastJacobian):
    """f = 0, J v = 0, c . v = 1.  Unknowns z = [x, v, s_1..s_k]."""

    def __init__(self, pm: Params, c: np.ndarray) -> None:
        self.pm = pm
        self.sys = pm.sys
        self.n = self.sys.n
        self.c = np.asarray(c, dtype=float)

    def split(self, z: np.ndarray):
        n = self.n
        return z[:n], z[n : 2 * n], z[2 * n :]

    def residual(self, z: np.ndarray) -> np.ndarray:
        x, v, s = self.split(z)
        p = self.pm.values(s)
        f, J = self.f_jac_at(x, p)
        return np.concatenate([f, J @ v, [self.c @ v - 1.0]])

    def jacobian(self, z: np.ndarray) -> np.ndarray:
        n = self.n
        x, v, s = self.split(z)
        p = self.pm.values(s)
        J = self.jac_at(x, p)
        (Hv,), dJs, fps = second_derivatives(self.sys, x, p, [v], self.pm.names)
        k = len(self.pm.names)
        M = np.zeros((2 * n + 1, 2 * n + k))
        M[:n, :n] = J
        M[n : 2 * n, :n] = Hv
        M[n : 2 * n, n : 2 * n] = J
        M[2 * n, n : 2 * n] = self.c
        for j in range(k):
            sc = self.pm.scale[j]
            M[:n, 2 * n + j] = fps[j] * sc
            M[n : 2 * n, 2 * n + j] = (dJs[j] * sc) @ v
        return M


def hopf_eigen(J: np.ndarray) -> tuple[float, np.ndarray] | None:
    """omega > 0 and eigenvector of the complex pair nearest the imaginary axis."""
    lam, V = np.linalg.eig(J)
    mask = lam.imag > 1e-12 * (1 + np.abs(lam))
    if not np.any(mask):
        return None
    idx = np.flatnonzero(mask)
    k = idx[np.argmin(np.abs(lam[idx].real))]
    q = V[:, k]
    return float(lam[k].imag), q / np.linalg.norm(q)


def left_vector(A: np.ndarray, lam: complex) -> np.ndarray:
    """p with A^T p = lam p (smallest singular vector)."""
    M = A.T - lam * np.eye(A.shape[0])
    _, _, Vh = np.linalg.svd(M)
    return Vh[-1].conj()


def first_lyapunov(
    sys: ODE, x: np.ndarray, p: Mapping, omega: float, q: np.ndarray, noise: list | None = None
) -> tuple[float, np.ndarray]:
    """First Lyapunov coefficient in Kuznetsov's normalisation (negative: supercritical).

    l1 = Re[<p, C(q,q,qb)> - 2 <p, B(q, A^-1 B(q,qb))> + <p, B(qb, (2iw - A)^-1 B(q,q))>]/(2w)
    with A q = i w q, A^T p = -i w p, <p, q> = 1.  B and C are obtained as
    directional derivatives of the Jacobian, so only real vectors reach jac.  If
    ``noise`` is a list, an estimate of the differencing error is appended to it.
    """
    n = x.size
    q = q / np.linalg.norm(q)
    a, b = q.real, q.imag
    scale = 1.0 + np.max(np.abs(x))
    h1, h2 = 1e-5 * scale, 1e-3 * scale
    # the 13 Jacobians the differences need in one call (ODE.jac_batch: batched where
    # the system can, else one by one); the centre comes from the same call, so that
    # every difference is of one route
    vec = {"a": a, "b": b}
    steps = [(0.0, "a")] + [(sg * h, u) for h in (h1, h2, 2 * h2) for u in vec for sg in (1, -1)]
    X = np.stack([x + h * vec[u] for h, u in steps], axis=1)
    Js = np.asarray(sys.jac_batch(X, p), dtype=float)
    J_at = dict(zip(steps, Js, strict=True))
    A = Js[0]
    pv = left_vector(A, -1j * omega)
    pv = pv / np.conj(np.vdot(pv, q))

    def jd(u: str) -> np.ndarray:
        return (J_at[h1, u] - J_at[-h1, u]) / (2 * h1)

    def j2(u: str) -> np.ndarray:
        # Second difference with one Richardson step: error O(h^4) + roundoff eps/h^2.
        def d2(h: float) -> np.ndarray:
            return (J_at[h, u] - 2 * A + J_at[-h, u]) / h**2

        return (4.0 * d2(h2) - d2(2 * h2)) / 3.0

    Da, Db = jd("a"), jd("b")
    D2a, D2b = j2("a"), j2("b")
    Bqqb = Da @ a + Db @ b
    Bqq = Da @ a - Db @ b + 2j * (Da @ b)
    Cqqqb = D2a @ a + D2b @ a + 1j * (D2a @ b + D2b @ b)
    r = np.linalg.solve(A, Bqqb)
    Bqr = Da @ r + 1j * (Db @ r)
    sv = np.linalg.solve(2j * omega * np.eye(n) - A, Bqq)
    sr, si = sv.real, sv.imag
    Bqbs = Da @ sr + Db @ si + 1j * (Da @ si - Db @ sr)
    terms = (np.vdot(pv, Cqqqb), -2 * np.vdot(pv, Bqr), np.vdot(pv, Bqbs))
    val = sum(terms)
    if noise is not None:
        noise.append(_l1_noise(J_at, A, (h1, h2), (Da, Db), (D2a, D2b), (r, sv), q, omega, pv))
    return float(val.real / (2 * omega)), pv


def _l1_noise(J_at, A, hs, Ds, D2s, rs, q, omega: float, pv: np.ndarray) -> float:
    """Differencing error of l1, from the rounding measured in the Jacobians themselves.

    The second difference at the small step h1 would be h1^2 D2 up to O(h1^4); what
    is left over is the rounding of the Jacobian evaluations, entry by entry.  That
    rounding over h1 and h2^2 is the error of the difference matrices; it is carried
    through each term of l1 entry by entry (a rounding in a large entry of J weighs
    what the eigenvectors give it), with a safety factor of 3.
    """
    h1, h2 = hs
    rnd = np.zeros_like(A)
    for u, d2 in zip(("a", "b"), D2s, strict=True):  # d2: the Richardson second difference
        left = J_at[h1, u] - 2 * A + J_at[-h1, u] - h1**2 * d2
        rnd = np.maximum(rnd, np.abs(left) / 4.0)
    e1, e2 = rnd / h1, 3.0 * rnd / h2**2  # entrywise errors of D and of the second difference
    w = np.abs(pv)
    v = np.abs(q.real) + np.abs(q.imag)
    dd = np.abs(Ds[0]) + np.abs(Ds[1])
    r, sv = rs
    dr = np.abs(np.linalg.inv(A)) @ (e1 @ v)
    ds = np.abs(np.linalg.inv(2j * omega * np.eye(A.shape[0]) - A)) @ (2 * e1 @ v)
    err = 2 * w @ e2 @ v  # <p, C(q, q, qb)>
    err += 2 * (2 * w @ e1 @ np.abs(r) + w @ dd @ dr)  # 2 <p, B(q, A^-1 B(q, qb))>
    err += 2 * w @ e1 @ np.abs(sv) + w @ dd @ ds  # <p, B(qb, (2iw - A)^-1 B(q, q))>
    return float(3.0 * err / (2 * omega))
