"""Forced periodic response of a tyre-only model by Fourier collocation.

The wheel centre moves harmonically (eq. 3.6), so the tyre's steady response
is periodic with the period of the input. Instead of simulating until the
transient has died out, the periodic orbit is solved for directly:

* the phase ``theta = omega t`` is sampled at ``N`` (odd) equally spaced points
  over one period;
* ``d/dt`` becomes ``omega D``, with ``D`` the Fourier (spectral)
  differentiation matrix of the periodic grid, exact for trigonometric
  polynomials of degree ``< N/2``;
* the collocation equations ``omega D x - f(x, u) = 0`` are solved by Newton's
  method with a finite-difference Jacobian of ``f`` (``f`` acts pointwise in
  time, so its Jacobian costs ``n + 1`` vectorised evaluations), many problems
  at once as a batch;
* a delay ``tau`` in the outputs (Von Schlippe: ``y2(t) = y1(t - 2a/V)``) is a
  time shift of the periodic solution, applied exactly in Fourier space;
* the grid is refined (``N -> 2N + 1``) until the highest third of the
  harmonics of states and forces is negligible.

With a harmonic input a linear tyre responds with one harmonic, so the result
is exact to rounding; for a nonlinear tyre the error falls exponentially with
``N``. The trapezoidal rule on the periodic grid integrates the power exactly
for the same trigonometric polynomials.

This module is the engine behind :func:`shimmylib.energy.periodic_response`;
it knows the tyre-only protocol (:mod:`shimmylib.tyres.protocol`) and the
delayed-output extension (``delay(p)``, ``forces_delayed(x, x_delayed, u, p)``)
and nothing about particular tyres.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "PeriodicBatch",
    "fourier_diff_matrix",
    "fourier_interpolate",
    "fourier_shift",
    "solve_periodic_batch",
    "wheel_input",
]


def fourier_diff_matrix(N: int) -> np.ndarray:
    """Spectral differentiation matrix ``d/dtheta`` on ``theta_k = 2 pi k/N`` (N odd).

    Parameters
    ----------
    N : int
        Number of grid points, odd and >= 3.

    Returns
    -------
    numpy.ndarray
        ``(N, N)``; ``D @ x`` is the derivative of the trigonometric
        interpolant of ``x`` at the grid points.
    """
    if N < 3 or N % 2 == 0:
        raise ValueError(f"the Fourier grid needs an odd number of points >= 3, got {N}")
    h = 2.0 * np.pi / N
    k = np.arange(N)
    d = k[:, None] - k[None, :]
    with np.errstate(divide="ignore"):
        D = 0.5 * (-1.0) ** d / np.sin(0.5 * h * d)
    D[k, k] = 0.0
    return D


def fourier_shift(x: np.ndarray, shift: float | np.ndarray) -> np.ndarray:
    """Periodic samples shifted in phase: ``x(theta - shift)`` along the last axis.

    Parameters
    ----------
    x : numpy.ndarray
        Samples on the odd periodic grid ``theta_k = 2 pi k/N`` (last axis).
    shift : float or numpy.ndarray
        Phase shift (rad); an array broadcasts against ``x.shape[:-1]``.
    """
    N = x.shape[-1]
    c = np.fft.rfft(x, axis=-1)
    k = np.arange(c.shape[-1])
    shift = np.asarray(shift, dtype=float)[..., None]
    return np.fft.irfft(c * np.exp(-1j * k * shift), n=N, axis=-1)


def fourier_interpolate(x: np.ndarray, N_new: int) -> np.ndarray:
    """Trigonometric interpolation of periodic samples onto ``N_new`` (odd) points."""
    N = x.shape[-1]
    c = np.fft.rfft(x, axis=-1)
    m = N_new // 2 + 1
    out = np.zeros(c.shape[:-1] + (m,), dtype=complex)
    keep = min(m, c.shape[-1])
    out[..., :keep] = c[..., :keep]
    return np.fft.irfft(out, n=N_new, axis=-1) * (N_new / N)


def wheel_input(
    theta: np.ndarray, omega: np.ndarray, A: np.ndarray, eta: np.ndarray, xi: np.ndarray
) -> np.ndarray:
    """Wheel-centre input of eq. 3.6 in the protocol's order.

    ``y_w = A eta sin(theta + xi)``, ``psi = A sin(theta)``, ``theta = omega t``.

    Parameters
    ----------
    theta : numpy.ndarray
        Phases (rad), shape ``(N,)``.
    omega, A, eta, xi : numpy.ndarray
        Shape ``(M,)``: circular frequency (rad/s), yaw amplitude (rad),
        amplitude ratio (m/rad), phase lead of the lateral motion (rad).

    Returns
    -------
    numpy.ndarray
        ``(6, M, N)``: ``y_w, dy_w, ddy_w, psi, dpsi, ddpsi``.
    """
    th = theta[None, :]
    om, A_, eta_, xi_ = (np.asarray(v, dtype=float)[:, None] for v in (omega, A, eta, xi))
    Y = A_ * eta_
    sy, cy = np.sin(th + xi_), np.cos(th + xi_)
    sp, cp = np.sin(th), np.cos(th)
    return np.stack([Y * sy, Y * om * cy, -Y * om**2 * sy, A_ * sp, A_ * om * cp, -A_ * om**2 * sp])


@dataclass
class PeriodicBatch:
    """Periodic responses of a batch of ``M`` problems on a common grid.

    Attributes
    ----------
    theta : numpy.ndarray
        ``(N,)`` phases ``omega t`` (rad).
    omega : numpy.ndarray
        ``(M,)`` circular frequencies (rad/s).
    x : numpy.ndarray
        ``(M, n, N)`` tyre states.
    x_delayed : numpy.ndarray or None
        ``(M, n, N)`` states one delay earlier (delayed-output models only).
    u : numpy.ndarray
        ``(6, M, N)`` wheel-centre input.
    Fy, Mz : numpy.ndarray
        ``(M, N)`` force (N) and moment (N m) on the wheel.
    converged : numpy.ndarray
        ``(M,)`` bool: Newton converged and the grid resolves the response.
    message : list of str
        Per problem: ``""`` or why no periodic response was found.
    iterations : numpy.ndarray
        ``(M,)`` Newton iterations used (on the final grid).
    resolution : numpy.ndarray
        ``(M,)`` largest relative amplitude of the highest third of the
        harmonics of the powers ``Fy dy_w/dt`` and ``Mz dpsi/dt``.
    """

    theta: np.ndarray
    omega: np.ndarray
    x: np.ndarray
    x_delayed: np.ndarray | None
    u: np.ndarray
    Fy: np.ndarray
    Mz: np.ndarray
    converged: np.ndarray
    message: list[str]
    iterations: np.ndarray
    resolution: np.ndarray
    extras: dict[str, Any] = field(default_factory=dict)

    @property
    def n_points(self) -> int:
        """Number of collocation points per period."""
        return self.theta.size

    def work(self) -> tuple[np.ndarray, np.ndarray]:
        """``(W_y, W_z)``: work of Fy on dy_w/dt and of Mz on dpsi/dt over one period (J)."""
        dt = 2.0 * np.pi / (self.omega * self.n_points)
        W_y = dt * np.sum(self.Fy * self.u[1], axis=-1)
        W_z = dt * np.sum(self.Mz * self.u[4], axis=-1)
        return W_y, W_z


def _tail(*signals: np.ndarray) -> np.ndarray:
    """Relative size of the top third of the harmonics of signals of one unit.

    ``signals`` are ``(M, N)`` arrays (here the two powers, W); the result is,
    per problem, the largest top-third harmonic of any of them over the
    largest harmonic of all of them. Judging the powers, which is what the
    energy integrates, rather than each state on its own, ignores rounding
    noise in a state that an input combination happens to cancel.
    """
    c = np.abs(np.stack([np.fft.rfft(s, axis=-1) for s in signals]))  # (k, M, K+1)
    K = c.shape[-1] - 1
    if K < 3:
        return np.zeros(c.shape[1])
    top = c[..., (2 * K) // 3 + 1 :].max(axis=(0, 2))
    ref = c.max(axis=(0, 2))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(ref > 0, top / ref, 0.0)


class _Evaluator:
    """Vectorised rhs/forces of one model on a batch of meshes."""

    def __init__(self, model: Any, p: Mapping[str, float]) -> None:
        self.model = model
        self.p = p
        self.n = len(model.states)
        self.tau = float(model.delay(p)) if hasattr(model, "forces_delayed") else None
        self.exact_jac = callable(getattr(model, "jacobians", None))

    def rhs(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        M, n, N = x.shape
        X = x.transpose(1, 0, 2).reshape(n, M * N)
        U = u.reshape(6, M * N)
        f = np.asarray(self.model.rhs(X, U, self.p), dtype=float).reshape(n, M, N)
        return f.transpose(1, 0, 2)

    def forces(self, x: np.ndarray, xd: np.ndarray | None, u: np.ndarray):
        M, n, N = x.shape
        X = x.transpose(1, 0, 2).reshape(n, M * N)
        U = u.reshape(6, M * N)
        if xd is None:
            Fy, Mz = self.model.forces(X, U, self.p)
        else:
            Xd = xd.transpose(1, 0, 2).reshape(n, M * N)
            Fy, Mz = self.model.forces_delayed(X, Xd, U, self.p)
        Fy = np.broadcast_to(np.asarray(Fy, dtype=float), (M * N,)).reshape(M, N)
        Mz = np.broadcast_to(np.asarray(Mz, dtype=float), (M * N,)).reshape(M, N)
        return Fy, Mz

    def jac(self, x: np.ndarray, u: np.ndarray, f0: np.ndarray) -> np.ndarray:
        """Pointwise df_i/dx_j, shape (M, n, n, N).

        Exact when the model offers ``jacobians(x, u, p)`` returning
        ``(df/dx, ...)`` (the chapter 4 models do), else by forward differences.
        """
        M, n, N = x.shape
        if self.exact_jac:
            X = x.transpose(1, 0, 2).reshape(n, M * N)
            U = u.reshape(6, M * N)
            if callable(getattr(self.model, "rhs_jacobian", None)):
                A = np.asarray(self.model.rhs_jacobian(X, U, self.p), dtype=float)
            else:
                A = np.asarray(self.model.jacobians(X, U, self.p)[0], dtype=float)
            return A.reshape(n, n, M, N).transpose(2, 0, 1, 3)
        # step ~ 1e-7 of the state's size; at a zero state (first iteration from
        # rest) a floor of 1e-2 keeps rounding in f out of the difference
        scale = np.maximum(np.abs(x).max(axis=-1, keepdims=True), 1e-2)  # (M, n, 1)
        G = np.empty((M, n, n, N))
        for j in range(n):
            h = 1e-7 * scale[:, j, :]  # (M, 1)
            xp = x.copy()
            xp[:, j, :] += h
            G[:, :, j, :] = (self.rhs(xp, u) - f0) / h[:, None, :]
        return G


def _fft_deriv(x: np.ndarray) -> np.ndarray:
    """d/dtheta of periodic samples (odd N) along the last axis, by FFT."""
    N = x.shape[-1]
    c = np.fft.rfft(x, axis=-1)
    c *= 1j * np.arange(c.shape[-1])
    return np.fft.irfft(c, n=N, axis=-1)


def _dense_step(G, om, D, rhs, shift):
    """Newton step with the dense collocation Jacobian (small n N), plus ``shift * I``."""
    m, n, _, N = G.shape
    idx = np.arange(N)
    J = om[:, None, None] * np.kron(np.eye(n), D)[None, :, :]
    J = J + shift[:, None, None] * np.eye(n * N)[None]
    J = J.reshape(m, n, N, n, N)
    J[:, :, idx, :, idx] -= G.transpose(3, 0, 1, 2)
    J = J.reshape(m, n * N, n * N)
    b = rhs.reshape(m, n * N)
    dz = np.empty_like(b)
    bad = np.zeros(m, dtype=bool)
    try:
        dz[:] = np.linalg.solve(J, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        for k in range(m):
            try:
                dz[k] = np.linalg.solve(J[k], b[k])
            except np.linalg.LinAlgError:
                bad[k] = True
                dz[k] = 0.0
    return dz.reshape(m, n, N), bad


def _krylov_step(G, om, rhs, shift, rtol=1e-12, maxit=80):
    """Newton step by GMRES, right-preconditioned with the time-averaged Jacobian.

    The preconditioner ``omega D - mean(G)`` is block diagonal in Fourier space
    (one ``n x n`` block per harmonic), so applying it costs FFTs and tiny
    solves; the Jacobian itself is applied matrix-free. All problems of the
    batch iterate together.
    """
    m, n, _, N = G.shape
    K = N // 2 + 1
    Gbar = G.mean(axis=-1)  # (m, n, n)
    k = np.arange(K)
    diag = 1j * k[None, :] * om[:, None] + shift[:, None]  # (m, K)
    P = diag[:, :, None, None] * np.eye(n) - Gbar[:, None]
    bad = np.zeros(m, dtype=bool)
    try:
        Pinv = np.linalg.inv(P)
    except np.linalg.LinAlgError:
        Pinv = np.zeros_like(P)
        for j in range(m):
            try:
                Pinv[j] = np.linalg.inv(P[j])
            except np.linalg.LinAlgError:
                bad[j] = True
    Pinv[bad] = 0.0

    def prec(v):  # (m, n, N) -> P^-1 v
        c = np.fft.rfft(v, axis=-1)  # (m, n, K)
        c = np.einsum("mkij,mjk->mik", Pinv, c)
        return np.fft.irfft(c, n=N, axis=-1)

    def op(v):  # J v
        return (
            om[:, None, None] * _fft_deriv(v)
            + shift[:, None, None] * v
            - np.einsum("mijk,mjk->mik", G, v)
        )

    b = rhs
    beta = np.sqrt(np.sum(b * b, axis=(1, 2)))
    safe = np.where(beta > 0, beta, 1.0)
    V = np.zeros((maxit + 1, m, n, N))
    V[0] = b / safe[:, None, None]
    H = np.zeros((m, maxit + 1, maxit))
    cs = np.zeros((m, maxit))
    sn = np.zeros((m, maxit))
    g = np.zeros((m, maxit + 1))
    g[:, 0] = beta
    j_end = 0
    for j in range(maxit):
        w = op(prec(V[j]))
        for i in range(j + 1):  # modified Gram-Schmidt
            h = np.sum(w * V[i], axis=(1, 2))
            H[:, i, j] = h
            w -= h[:, None, None] * V[i]
        hn = np.sqrt(np.sum(w * w, axis=(1, 2)))
        H[:, j + 1, j] = hn
        V[j + 1] = w / np.where(hn > 0, hn, 1.0)[:, None, None]
        for i in range(j):
            t = cs[:, i] * H[:, i, j] + sn[:, i] * H[:, i + 1, j]
            H[:, i + 1, j] = -sn[:, i] * H[:, i, j] + cs[:, i] * H[:, i + 1, j]
            H[:, i, j] = t
        r = np.hypot(H[:, j, j], H[:, j + 1, j])
        rs = np.where(r > 0, r, 1.0)
        cs[:, j] = np.where(r > 0, H[:, j, j] / rs, 1.0)
        sn[:, j] = np.where(r > 0, H[:, j + 1, j] / rs, 0.0)
        H[:, j, j] = r
        H[:, j + 1, j] = 0.0
        g[:, j + 1] = -sn[:, j] * g[:, j]
        g[:, j] = cs[:, j] * g[:, j]
        j_end = j + 1
        if np.all(np.abs(g[:, j + 1]) <= rtol * beta):
            break
    R = H[:, :j_end, :j_end].copy()
    d = np.arange(j_end)
    diag = R[:, d, d]
    R[:, d, d] = np.where(diag != 0, diag, 1.0)
    y = np.linalg.solve(R, g[:, :j_end, None])[..., 0]
    dx = prec(np.einsum("mj,jmik->mik", y, V[:j_end]))
    solved = np.abs(g[:, j_end]) <= max(rtol, 1e-8) * np.where(beta > 0, beta, 1.0)
    return dx, bad, solved


def _newton(
    ev: _Evaluator,
    D: np.ndarray,
    omega: np.ndarray,
    u: np.ndarray,
    x: np.ndarray,
    tol: float,
    max_iter: int,
    dense_max: int = 48,
    dense_fallback: int = 1200,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Newton on omega D x - f(x, u) = 0 for a batch; returns x, ok, iterations, messages.

    The linear systems are solved densely when ``n N <= dense_max`` and by
    preconditioned GMRES otherwise, falling back to the dense solve (up to
    ``n N <= dense_fallback``) for problems where GMRES does not converge.
    """
    M, n, N = x.shape
    ok = np.zeros(M, dtype=bool)
    msg = [""] * M
    iters = np.zeros(M, dtype=int)
    active = np.ones(M, dtype=bool)
    dense = n * N <= dense_max
    # pseudo-transient continuation: J + shift I (shift > 0) where plain Newton stalls
    shift = np.zeros(M)
    s_ref = np.zeros(M)
    prev_step = np.full(M, np.inf)

    def residual(xx, ff, om):
        return om[:, None, None] * _fft_deriv(xx) - ff

    def norm(v):
        return np.abs(v).reshape(v.shape[0], -1).max(axis=1)

    f = ev.rhs(x, u)
    R = residual(x, f, omega)
    for it in range(1, max_iter + 1):
        a = np.flatnonzero(active)
        if a.size == 0:
            break
        xa, ua, fa, Ra, om, sh = x[a], u[:, a], f[a], R[a], omega[a], shift[a]
        G = ev.jac(xa, ua, fa)  # (m, n, n, N)
        if dense:
            dx, bad = _dense_step(G, om, D, -Ra, sh)
        else:
            dx, bad, solved = _krylov_step(G, om, -Ra, sh)
            # GMRES stalls when the Jacobian varies strongly over the period:
            # those problems get the dense step (if it fits)
            retry = np.flatnonzero(~solved & ~bad)
            if retry.size and n * N <= dense_fallback:
                dx[retry], bad[retry] = _dense_step(G[retry], om[retry], D, -Ra[retry], sh[retry])
        dz = dx.reshape(a.size, n * N)
        # a (near-)singular Jacobian: no isolated periodic response
        bad |= ~np.all(np.isfinite(dz), axis=1)
        dz[bad] = 0.0
        dx = dz.reshape(a.size, n, N)
        r0 = norm(Ra)
        fs0 = norm(fa) + om * norm(_fft_deriv(xa))
        lam = np.ones(a.size)
        xn = xa + dx
        fn = ev.rhs(xn, ua)
        Rn = residual(xn, fn, om)
        newton = sh == 0
        # Newton mode: backtracking on the residual norm, non-monotone: the
        # residual of a stiff tyre's fast state may jump by orders of magnitude
        # on a good Newton step (the PTC fallback catches real divergence)
        for _ in range(6):
            rn = norm(Rn)
            worse = newton & (~np.isfinite(rn) | (rn > 1e3 * r0)) & ~bad & (r0 > 1e-13 * fs0)
            if not worse.any():
                break
            lam[worse] *= 0.5
            xn[worse] = xa[worse] + lam[worse, None, None] * dx[worse]
            fw = ev.rhs(xn[worse], ua[:, worse])
            fn[worse] = fw
            Rn[worse] = residual(xn[worse], fw, om[worse])
        rn = norm(Rn)
        # stalled Newton -> switch to pseudo-transient continuation from here
        stalled = newton & ~bad & ((lam < 0.2) | ~np.isfinite(rn))
        scale = 1.0 * om
        # PTC mode: accept unless the residual explodes; adapt the shift (SER)
        ptc = ~newton & ~bad
        reject = ptc & (~np.isfinite(rn) | (rn > 10.0 * r0))
        keep = ~reject
        xn[reject], fn[reject], Rn[reject] = xa[reject], fa[reject], Ra[reject]
        new_shift = sh.copy()
        with np.errstate(divide="ignore", invalid="ignore"):
            ser = np.where(r0 > 0, rn / r0, 1.0)
        new_shift[ptc & keep] = sh[ptc & keep] * np.clip(ser[ptc & keep], 0.05, 2.0)
        new_shift[reject] = sh[reject] * 10.0
        back = ptc & keep & (new_shift < 1e-6 * s_ref[a])
        new_shift[back] = 0.0
        start = stalled & np.isfinite(rn)
        xn[stalled & ~start], fn[stalled & ~start] = xa[stalled & ~start], fa[stalled & ~start]
        Rn[stalled & ~start] = Ra[stalled & ~start]
        new_shift[stalled] = scale[stalled]
        s_ref[a[stalled]] = scale[stalled]
        shift[a] = new_shift
        x[a], f[a], R[a] = xn, fn, Rn
        iters[a] = it
        step = np.abs(dz).max(axis=1)
        size = norm(xn)
        rnorm = norm(Rn)
        fscale = norm(fn) + om * norm(_fft_deriv(xn))
        # a vanishing step means a vanishing residual in either mode, as long as
        # the pseudo-time shift is small against the period's time scale
        small_shift = (new_shift == 0) | (new_shift <= 1e-3 * s_ref[a])
        done = (small_shift & (lam == 1.0) & (step <= tol * size)) | (rnorm <= 1e-13 * fscale)
        # the rounding floor of stiff tyres (stiffness 1e7 against 5 Hz): full
        # Newton steps that no longer shrink and are already tiny
        floor = (step >= 0.5 * prev_step[a]) & (step <= 1e-7 * size)
        done |= (new_shift == 0) & (lam == 1.0) & floor
        prev_step[a] = np.where(lam == 1.0, step, np.inf)
        done |= size == 0
        done &= np.isfinite(rnorm) & ~bad
        for m in np.flatnonzero(bad):
            msg[a[m]] = (
                "the collocation Jacobian is singular: the response has no isolated periodic "
                "solution (a state drifts or has no restoring dynamics)"
            )
        for m in np.flatnonzero(~np.isfinite(rnorm)):
            msg[a[m]] = "the Newton iteration produced non-finite values"
        ok[a[done]] = True
        active[a[done | bad | ~np.isfinite(rnorm)]] = False
    for m in np.flatnonzero(active):
        msg[m] = f"Newton did not converge in {max_iter} iterations"
    return x, ok, iters, msg


def _settle(model, p, omega, A, eta, xi, periods, N):
    """Simulate ``periods`` periods from rest; samples of the last one, shape (n, N)."""
    from scipy.integrate import solve_ivp

    n = len(model.states)
    one = np.ones(1)

    def u_of(t):
        return wheel_input(np.atleast_1d(omega * t), omega * one, A * one, eta * one, xi * one)[
            :, 0, :
        ]

    def f(t, x):
        return np.asarray(model.rhs(x[:, None], u_of(t), p), dtype=float)[:, 0]

    jac = None
    if callable(getattr(model, "jacobians", None)):

        def jac(t, x):
            return np.asarray(model.jacobians(x[:, None], u_of(t), p)[0], dtype=float)[:, :, 0]

    T = 2.0 * np.pi / omega
    sol = solve_ivp(
        f, (0.0, periods * T), np.zeros(n), method="BDF", jac=jac, rtol=1e-8, atol=1e-11,
        dense_output=True,
    )  # fmt: skip
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol.sol((periods - 1) * T + np.arange(N) / N * T)


def solve_periodic_batch(
    model: Any,
    p: Mapping[str, float],
    omega: np.ndarray,
    A: np.ndarray,
    eta: np.ndarray,
    xi: np.ndarray,
    *,
    n_points: int = 15,
    max_points: int = 511,
    x0: np.ndarray | None = None,
    tol: float = 1e-11,
    max_iter: int = 80,
    resolution_tol: float = 1e-10,
    settle_periods: int = 0,
) -> PeriodicBatch:
    """Periodic responses of a tyre-only model to the harmonic inputs of eq. 3.6.

    Parameters
    ----------
    model : TyreOnlyModel
        Any object of the tyre-only protocol, optionally with the delayed-output
        extension (``delay(p)`` and ``forces_delayed``).
    p : mapping
        Parameter values passed to the model.
    omega, A, eta, xi : numpy.ndarray
        ``(M,)`` arrays: circular frequency (rad/s), yaw amplitude (rad),
        amplitude ratio (m/rad), phase lead of the lateral motion (rad).
    n_points : int
        Initial number of grid points per period (odd).
    max_points : int
        Largest grid tried when refining for resolution.
    x0 : numpy.ndarray, optional
        ``(M, n, n_points)`` initial guess (warm start); default zero.
    tol : float
        Relative Newton step tolerance.
    max_iter : int
        Newton iterations per grid.
    resolution_tol : float
        Largest admissible relative amplitude of the top third of harmonics.
    settle_periods : int
        Fallback for problems where Newton fails from the given start: simulate
        this many periods from rest (:func:`scipy.integrate.solve_ivp`, BDF,
        with the model's exact ``jacobians`` if it has them), then collocate
        from the last simulated period. Slow; 0 (default) switches it off.

    Returns
    -------
    PeriodicBatch
        Failures are flagged in ``converged`` and ``message``, never raised.
    """
    omega, A, eta, xi = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (omega, A, eta, xi))
    M = omega.size
    ev = _Evaluator(model, p)
    n = ev.n
    N = int(n_points) | 1
    if x0 is None:
        x = np.zeros((M, n, N))
    else:
        x = np.array(x0, dtype=float).reshape(M, n, -1)
        if x.shape[-1] != N:
            x = fourier_interpolate(x, N)
    todo = np.arange(M)
    out_x: list[np.ndarray | None] = [None] * M
    out_N = np.zeros(M, dtype=int)
    ok_all = np.zeros(M, dtype=bool)
    msg_all = [""] * M
    it_all = np.zeros(M, dtype=int)
    res_all = np.full(M, np.nan)
    while True:
        theta = 2.0 * np.pi * np.arange(N) / N
        D = fourier_diff_matrix(N)
        u = wheel_input(theta, omega[todo], A[todo], eta[todo], xi[todo])
        xs, ok, iters, msg = _newton(ev, D, omega[todo], u, x, tol, max_iter)
        xd = None if ev.tau is None else fourier_shift(xs, (omega[todo] * ev.tau)[:, None])
        Fy, Mz = ev.forces(xs, xd, u)
        tail = _tail(Fy * u[1], Mz * u[4])
        unresolved = ok & (tail > resolution_tol)
        for j, m in enumerate(todo):
            out_x[m], out_N[m] = xs[j], N
            ok_all[m], msg_all[m], it_all[m], res_all[m] = ok[j], msg[j], iters[j], tail[j]
        if not unresolved.any():
            break
        N_new = 2 * N + 1
        if N_new > max_points:
            for j in np.flatnonzero(unresolved):
                ok_all[todo[j]] = False
                msg_all[todo[j]] = (
                    f"the periodic response is not resolved by {N} points per period "
                    f"(top harmonics {tail[j]:.1e} of the largest); the response may not be "
                    "smooth or not periodic with the input"
                )
            break
        x = fourier_interpolate(xs[unresolved], N_new)
        todo = todo[unresolved]
        N = N_new
    if settle_periods > 0 and ev.tau is None:
        # fallback: let the physics find the attracting orbit, then collocate
        for m in np.flatnonzero(~ok_all):
            if msg_all[m].startswith("the collocation Jacobian is singular"):
                continue
            N_s = max(int(n_points) | 1, 63)
            try:
                x_s = _settle(model, p, omega[m], A[m], eta[m], xi[m], settle_periods, N_s)
            except RuntimeError as exc:
                msg_all[m] += f"; settling by simulation failed too ({exc})"
                continue
            b2 = solve_periodic_batch(
                model, p, omega[m : m + 1], A[m : m + 1], eta[m : m + 1], xi[m : m + 1],
                n_points=N_s, max_points=max_points, x0=x_s[None], tol=tol,
                max_iter=max_iter, resolution_tol=resolution_tol,
            )  # fmt: skip
            if b2.converged[0]:
                out_x[m], out_N[m] = b2.x[0], b2.n_points
                ok_all[m], msg_all[m] = True, ""
                it_all[m], res_all[m] = b2.iterations[0], b2.resolution[0]
            else:
                msg_all[m] += (
                    f"; also from the state after {settle_periods} simulated periods: "
                    f"{b2.message[0]}"
                )
    # bring everything onto the finest grid used
    Nf = int(out_N.max())
    xf = np.stack([fourier_interpolate(xx, Nf) if xx.shape[-1] != Nf else xx for xx in out_x])
    theta = 2.0 * np.pi * np.arange(Nf) / Nf
    u = wheel_input(theta, omega, A, eta, xi)
    xd = None if ev.tau is None else fourier_shift(xf, (omega * ev.tau)[:, None])
    Fy, Mz = ev.forces(xf, xd, u)
    return PeriodicBatch(theta, omega, xf, xd, u, Fy, Mz, ok_all, msg_all, it_all, res_all)
