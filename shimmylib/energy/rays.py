"""Roots of the shimmy energy along rays of the polar plane.

A ray is ``xi = const``, ``0 <= eta <= eta_max``. Along it the energy
``W(eta)`` is a smooth function (a parabola for a linear tyre); its zeros are
the points of the zero-energy boundary. The search here knows nothing about
tyres: it is handed a ``solve`` callable that returns ``W`` for a batch of
``(eta, xi)`` points, warm-started from given solutions, and

1. samples every ray at ``n_eta`` points, marching outwards from the common
   origin ``eta = 0`` (each solve warm-started from the previous point of
   its ray, which is what makes it cheap);
2. looks for missed double crossings: where ``|W|`` has a sampled interior
   minimum, a parabola through the three samples predicts whether the curve
   dips through zero in between, and if so the predicted vertex is sampled;
3. refines every bracket (a sign change between neighbouring samples) by the
   Illinois variant of regula falsi, for all brackets at once, starting from
   the root of the parabola through the bracket and its nearest neighbour.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["RayRoots", "ray_roots"]

#: solve(eta (m,), xi (m,), warm (m, ...) or None) -> (W (m,), states (m, ...))
Solver = Callable[[np.ndarray, np.ndarray, np.ndarray | None], tuple[np.ndarray, np.ndarray]]
#: tangent(eta (m,), xi (m,), states (m, ...)) -> (d states / d eta (m, ...), dW / d eta (m,))
Tangent = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class RayRoots:
    """Zeros of ``W`` along each ray.

    Attributes
    ----------
    eta : numpy.ndarray
        ``(n_xi, k)`` sorted zeros per ray (m/rad), ``nan``-padded.
    W_origin : float
        ``W`` at ``eta = 0`` (J).
    evaluations : int
        Points solved.
    failures : int
        Points where no periodic response was found (their rays may miss a
        crossing).
    samples : tuple of (numpy.ndarray, numpy.ndarray)
        Per ray, the sampled ``(eta, W)`` (for checks and plots).
    roots : tuple of (numpy.ndarray, numpy.ndarray, numpy.ndarray or None)
        Every root found, flat: ray index, ``eta`` and the solver's states
        there (for a posteriori checks).
    """

    eta: np.ndarray
    W_origin: float
    evaluations: int
    failures: int
    samples: tuple[tuple[np.ndarray, np.ndarray], ...]
    roots: tuple[np.ndarray, np.ndarray, np.ndarray | None]


def _parabola_root(x: np.ndarray, y: np.ndarray, lo: float, hi: float) -> float | None:
    """Root in ``(lo, hi)`` of the parabola through three points, if there is one."""
    try:
        c = np.polyfit(x, y, 2)
    except (np.linalg.LinAlgError, ValueError):
        return None
    r = np.roots(c) if abs(c[0]) > 0 else np.roots(c[1:])
    r = r[np.isreal(r)].real
    r = r[(r > lo) & (r < hi)]
    return float(r[0]) if r.size == 1 else None


def ray_roots(
    solve: Solver,
    xi: np.ndarray,
    eta_max: float,
    *,
    n_eta: int = 8,
    xtol: float = 1e-7,
    wtol: float = 0.0,
    max_iter: int = 40,
    tangent: Tangent | None = None,
) -> RayRoots:
    """Zeros of ``W(eta)`` on the rays ``xi`` up to ``eta_max``.

    Parameters
    ----------
    solve : callable
        ``solve(eta, xi, warm) -> (W, states)``: energies of a batch (``nan``
        where no response was found) and the solutions, usable as ``warm``
        starts of later calls (``warm=None``: cold start).
    xi : numpy.ndarray
        Ray angles (rad).
    eta_max : float
        Outer end of the rays (m/rad).
    n_eta : int
        Samples per ray (besides the origin).
    xtol : float
        Bracket width at which a root is accepted, relative to ``eta_max``.
    wtol : float
        ``|W|`` (J) below which a point counts as a root (the accuracy of
        ``W`` itself; refining below it is pointless).
    max_iter : int
        Illinois iterations.
    tangent : callable, optional
        ``tangent(eta, xi, states) -> (d states / d eta, dW / d eta)``; if
        given, the first step out of the origin starts from this first-order
        prediction instead of the origin's solution, and the slope of ``W``
        at the origin finds double crossings inside the first step (a
        positive-energy island touching the origin: ``W(0)`` and ``W`` at
        the first sample have one sign, the slope the other).

    Returns
    -------
    RayRoots
    """
    nx = xi.size
    evals = 0
    failures = 0

    def run(eta_v, xi_v, warm):
        nonlocal evals, failures
        evals += eta_v.size
        W, X = solve(eta_v, xi_v, warm)
        failures += int(np.sum(~np.isfinite(W)))
        return W, X

    W0, X0 = run(np.zeros(1), np.zeros(1), None)
    if not np.isfinite(W0[0]):
        raise RuntimeError("no periodic response to pure yaw motion (eta = 0)")
    # per ray: lists of samples (eta, W, state)
    pts: list[list[tuple[float, float, np.ndarray]]] = [[(0.0, W0[0], X0[0])] for _ in range(nx)]

    def expand(mask, X):
        return mask.reshape((-1,) + (1,) * (X.ndim - 1))

    # march outwards; the start is the secant extrapolation of the last two
    # good solutions of the ray (exact for a linear tyre)
    last = np.repeat(X0, nx, axis=0)
    slope0 = None
    if tangent is not None:
        T0, slope0 = tangent(np.zeros(nx), xi, last)
    before = None
    e_last = np.zeros(nx)
    e_before = np.zeros(nx)
    marching = np.ones(nx, dtype=bool)
    for e in eta_max * np.arange(1, n_eta + 1) / n_eta:
        if before is None:
            warm = last if tangent is None else last + e * T0
        else:
            f = ((e - e_last) / (e_last - e_before))[(slice(None),) + (None,) * (last.ndim - 1)]
            warm = last + f * (last - before)
        # a ray stops at its first point without a periodic response: the
        # response only gets harder further out
        go = np.flatnonzero(marching)
        if go.size == 0:
            break
        W = np.full(nx, np.nan)
        X = warm.copy()
        W[go], X[go] = run(np.full(go.size, e), xi[go], warm[go])
        good = np.isfinite(W)
        for r in go:
            pts[r].append((e, W[r], X[r]))
        marching &= good
        g = expand(good, X)
        before = last if before is None else np.where(g, last, before)
        e_before = np.where(good, e_last, e_before)
        last = np.where(g, X, last)
        e_last = np.where(good, e, e_last)

    # missed double crossings: an interior minimum of |W| that a parabola says dips through 0
    probe_r, probe_e, probe_x = [], [], []
    for r in range(nx):
        e = np.array([q[0] for q in pts[r]])
        w = np.array([q[1] for q in pts[r]])
        for k in range(1, e.size - 1):
            tri = w[k - 1 : k + 2]
            if not np.all(np.isfinite(tri)) or not (np.all(tri > 0) or np.all(tri < 0)):
                continue
            if abs(tri[1]) >= min(abs(tri[0]), abs(tri[2])):
                continue
            c = np.polyfit(e[k - 1 : k + 2], tri, 2)
            if c[0] == 0:
                continue
            v = -c[1] / (2 * c[0])
            if e[k - 1] < v < e[k + 1] and np.sign(np.polyval(c, v)) != np.sign(tri[1]):
                probe_r.append(r)
                probe_e.append(v)
                probe_x.append(pts[r][k][2])
    # ... and inside the first step, from the slope at the origin: the parabola
    # W0 + s e + c e^2 through the first sample
    if slope0 is not None:
        for r in range(nx):
            if len(pts[r]) < 2 or r in probe_r:
                continue
            (_, w0, _), (e1, w1, _) = pts[r][0], pts[r][1]
            s0 = slope0[r]
            if not (np.isfinite(w1) and np.isfinite(s0)) or w0 * w1 <= 0 or s0 * w0 >= 0:
                continue
            c = (w1 - w0 - s0 * e1) / e1**2
            if c == 0:
                continue
            v = -s0 / (2 * c)
            if 0 < v < e1 and np.sign(w0 + s0 * v + c * v * v) != np.sign(w0):
                probe_r.append(r)
                probe_e.append(v)
                probe_x.append(pts[r][0][2] + v * T0[r])
    if probe_r:
        W, X = run(np.array(probe_e), xi[probe_r], np.stack(probe_x))
        for j, r in enumerate(probe_r):
            pts[r].append((probe_e[j], W[j], X[j]))
            pts[r].sort(key=lambda q: q[0])

    # brackets with their first guess
    b_ray, lo, hi, flo, fhi, xlo, xhi, guess = [], [], [], [], [], [], [], []
    for r in range(nx):
        e = np.array([q[0] for q in pts[r]])
        w = np.array([q[1] for q in pts[r]])
        for k in range(e.size - 1):
            if not (np.isfinite(w[k]) and np.isfinite(w[k + 1])) or w[k] * w[k + 1] >= 0:
                continue
            c = (e[k] * w[k + 1] - e[k + 1] * w[k]) / (w[k + 1] - w[k])
            nb = k - 1 if k >= 1 else (k + 2 if k + 2 < e.size else None)
            if nb is not None and np.isfinite(w[nb]):
                idx = sorted({k, k + 1, nb})
                q = _parabola_root(e[idx], w[idx], e[k], e[k + 1])
                c = q if q is not None else c
            b_ray.append(r)
            lo.append(e[k])
            hi.append(e[k + 1])
            flo.append(w[k])
            fhi.append(w[k + 1])
            xlo.append(pts[r][k][2])
            xhi.append(pts[r][k + 1][2])
            guess.append(c)
    nb_ = len(b_ray)
    roots = np.full(nb_, np.nan)
    root_x = None
    if nb_:
        b_ray_a = np.array(b_ray)
        lo_a, hi_a = np.array(lo), np.array(hi)
        flo_a, fhi_a = np.array(flo), np.array(fhi)
        xlo_a, xhi_a = np.stack(xlo), np.stack(xhi)
        root_x = xlo_a.copy()
        c = np.array(guess)
        side = np.zeros(nb_, dtype=int)
        active = np.ones(nb_, dtype=bool)
        for it in range(max_iter):
            a = np.flatnonzero(active)
            if a.size == 0:
                break
            if it > 0:
                c[a] = (lo_a[a] * fhi_a[a] - hi_a[a] * flo_a[a]) / (fhi_a[a] - flo_a[a])
            # start: the states interpolated linearly between the bracket's ends
            t = ((c[a] - lo_a[a]) / (hi_a[a] - lo_a[a]))[
                (slice(None),) + (None,) * (xlo_a.ndim - 1)
            ]
            fc, xc = run(c[a], xi[b_ray_a[a]], (1 - t) * xlo_a[a] + t * xhi_a[a])
            for j, m in enumerate(a):
                if not np.isfinite(fc[j]):
                    # keep the bracket's regula-falsi point as the answer, flagged by failures
                    roots[m] = c[m]
                    active[m] = False
                    continue
                if np.sign(fc[j]) == np.sign(flo_a[m]):
                    lo_a[m], flo_a[m], xlo_a[m] = c[m], fc[j], xc[j]
                    if side[m] == -1:
                        fhi_a[m] *= 0.5
                    side[m] = -1
                else:
                    hi_a[m], fhi_a[m], xhi_a[m] = c[m], fc[j], xc[j]
                    if side[m] == +1:
                        flo_a[m] *= 0.5
                    side[m] = +1
                if hi_a[m] - lo_a[m] <= xtol * eta_max or abs(fc[j]) <= wtol:
                    roots[m] = c[m]
                    root_x[m] = xc[j]
                    active[m] = False
        for m in np.flatnonzero(active):
            roots[m] = 0.5 * (lo_a[m] + hi_a[m])
            root_x[m] = 0.5 * (xlo_a[m] + xhi_a[m])
    k = int(np.bincount(np.array(b_ray, dtype=int), minlength=nx).max()) if nb_ else 0
    eta = np.full((nx, k), np.nan)
    count = np.zeros(nx, dtype=int)
    for r, v in zip(b_ray, roots, strict=True):
        eta[r, count[r]] = v
        count[r] += 1
    samples = tuple(
        (np.array([q[0] for q in pts[r]]), np.array([q[1] for q in pts[r]])) for r in range(nx)
    )
    roots_flat = (np.array(b_ray, dtype=int), roots, root_x)
    return RayRoots(np.sort(eta, axis=1), float(W0[0]), evals, failures, samples, roots_flat)
