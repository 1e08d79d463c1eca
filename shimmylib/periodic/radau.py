"""Forced periodic response of a stiff tyre-only model by Radau IIA collocation.

The Fourier collocation of :mod:`shimmylib.periodic.fourier` is
spectrally accurate for smooth, mildly nonlinear responses, but its Newton
matrix is dense in time. The chapter 4 tyres are stiff (the contact patch of
``mct`` vibrates near 1.7 kHz against a 5 Hz input) and, at 8 deg yaw
amplitude, saturate strongly: the slip passes the force peak, where the
frozen contact-patch mode is unstable, so the response carries short bursts
of high frequency. This module solves the same periodic problem in the time
domain, where the Newton matrix is block bidiagonal and cyclic:

* one period is cut into ``N`` equal steps of the 3-stage Radau IIA method
  (order 5, stiffly accurate, L-stable: unresolved fast modes are damped
  rather than aliased); the unknowns are the stage states ``X[j, i]``, and
  ``x_{j+1} = X[j, 3]``, with ``x_N = x_0`` (periodicity);
* Newton's method uses the model's exact Jacobian ``df/dx`` (finite
  differences only for a model without ``jacobians``). Each step's stage
  block is eliminated independently (batched over steps and problems),
  leaving the recursion ``dx_{j+1} = Phi_j dx_j + phi_j``; the periodic
  condition is one ``n x n`` solve with the monodromy ``Phi_{N-1}...Phi_0``.
  A Newton iteration therefore costs ``O(N n^3)``, not ``O((N n)^3)``;
* the start is the linear harmonic response of the model linearised at rest,
  and where Newton fails from there, the input amplitude is raised in steps
  from a small fraction (homotopy in amplitude);
* the work integrals use the Radau quadrature on the stages (order 5).

The step count is chosen by the caller; :func:`radau_step_refinement`
measures the change of the energy between ``N`` and ``2N`` steps.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .fourier import _Evaluator, wheel_input

__all__ = [
    "RadauPeriodic",
    "eta_tangent",
    "linear_periodic_guess",
    "refine_steps",
    "solve_periodic_radau",
]

_S6 = np.sqrt(6.0)
#: Radau IIA, 3 stages: nodes c, matrix A; the weights are the last row of A
RADAU_C = np.array([(4.0 - _S6) / 10.0, (4.0 + _S6) / 10.0, 1.0])
RADAU_A = np.array(
    [
        [(88.0 - 7.0 * _S6) / 360.0, (296.0 - 169.0 * _S6) / 1800.0, (-2.0 + 3.0 * _S6) / 225.0],
        [(296.0 + 169.0 * _S6) / 1800.0, (88.0 + 7.0 * _S6) / 360.0, (-2.0 - 3.0 * _S6) / 225.0],
        [(16.0 - _S6) / 36.0, (16.0 + _S6) / 36.0, 1.0 / 9.0],
    ]
)
RADAU_B = RADAU_A[-1].copy()


@dataclass
class RadauPeriodic:
    """Periodic responses of a batch of ``M`` problems, ``N`` Radau steps each.

    Attributes
    ----------
    omega, A, eta, xi : numpy.ndarray
        ``(M,)`` inputs (rad/s, rad, m/rad, rad).
    n_steps : int
        Steps per period.
    X : numpy.ndarray
        ``(M, N, 3, n)`` stage states; ``X[:, j, 2]`` is the state at the end
        of step ``j``, time ``(j + 1) T/N``.
    W_y, W_z : numpy.ndarray
        ``(M,)`` work of Fy on dy_w/dt and of Mz on dpsi/dt over one period
        (J), by the Radau quadrature; ``nan`` where not converged.
    converged : numpy.ndarray
        ``(M,)`` bool.
    multiplier : numpy.ndarray or None
        ``(M,)`` largest modulus of the Floquet multipliers of the forced
        orbit (eigenvalues of the discrete monodromy), when asked for: above 1
        the orbit is unstable and a simulation would not settle on it.
    iterations : numpy.ndarray
        ``(M,)`` Newton iterations of the last (successful) attempt.
    message : list of str
        ``""`` or why no periodic response was found.
    """

    omega: np.ndarray
    A: np.ndarray
    eta: np.ndarray
    xi: np.ndarray
    n_steps: int
    X: np.ndarray
    W_y: np.ndarray
    W_z: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray
    message: list[str]
    multiplier: np.ndarray | None = None

    @property
    def W(self) -> np.ndarray:
        """Shimmy energy ``W_y + W_z`` (J)."""
        return self.W_y + self.W_z

    def x_grid(self) -> np.ndarray:
        """``(M, n, N)`` states at ``t_k = k T/N``, ``k = 0..N-1``."""
        return np.roll(self.X[:, :, -1, :], 1, axis=1).transpose(0, 2, 1)


def _lagrange(nodes: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Weights ``L[k, i]`` of the Lagrange basis on ``nodes`` evaluated ``at`` points."""
    L = np.ones((at.size, nodes.size))
    for i, ti in enumerate(nodes):
        for j, tj in enumerate(nodes):
            if i != j:
                L[:, i] *= (at - tj) / (ti - tj)
    return L


#: the collocation polynomial of a step (nodes 0, c1, c2, 1) at the stages of its two halves
_HALVES = _lagrange(np.r_[0.0, RADAU_C], np.r_[RADAU_C / 2, 0.5 + RADAU_C / 2])


def refine_steps(X: np.ndarray) -> np.ndarray:
    """Stage states on twice the steps, from the collocation polynomials of ``X``.

    ``X`` is ``(M, N, 3, n)``; the result ``(M, 2N, 3, n)`` is a warm start
    for :func:`solve_periodic_radau` with ``n_steps=2N``.
    """
    M, N, s, n = X.shape
    x_start = np.roll(X[:, :, -1, :], 1, axis=1)[:, :, None, :]
    V = np.concatenate([x_start, X], axis=2)  # (M, N, 4, n)
    Y = np.einsum("ki,mjin->mjkn", _HALVES, V)  # (M, N, 6, n)
    return Y.reshape(M, 2 * N, 3, n)


def _stage_theta(N: int) -> np.ndarray:
    """Phases ``omega t`` of the stages, shape ``(N * 3,)`` in (step, stage) order."""
    return (2.0 * np.pi / N) * (np.arange(N)[:, None] + RADAU_C[None, :]).ravel()


def linear_periodic_guess(
    model: Any,
    p: Mapping[str, float],
    omega: np.ndarray,
    A: np.ndarray,
    eta: np.ndarray,
    xi: np.ndarray,
    theta: np.ndarray,
) -> np.ndarray:
    """Harmonic response of the model linearised at rest, sampled at ``theta``.

    Returns
    -------
    numpy.ndarray
        ``(M, n, len(theta))``; exact for a linear model.
    """
    n = len(model.states)
    if callable(getattr(model, "jacobians", None)):
        Al, Bl = (
            np.asarray(a, dtype=float) for a in model.jacobians(np.zeros(n), np.zeros(6), p)[:2]
        )
    else:
        ev = _Evaluator(model, p)
        x0 = np.zeros((1, n, 1))
        u0 = np.zeros((6, 1, 1))
        f0 = ev.rhs(x0, u0)
        Al = ev.jac(x0, u0, f0)[0, :, :, 0]
        h = 1e-6
        Bl = np.empty((n, 6))
        for k in range(6):
            uk = u0.copy()
            uk[k] = h
            Bl[:, k] = (ev.rhs(x0, uk) - f0)[0, :, 0] / h
    # u(t) = Im(u_hat exp(i theta)) in the protocol's order
    Y = A * eta * np.exp(1j * xi)
    iw = 1j * omega
    u_hat = np.stack([Y, iw * Y, iw**2 * Y, A + 0j, iw * A, iw**2 * A], axis=-1)  # (M, 6)
    K = iw[:, None, None] * np.eye(n) - Al[None]
    x_hat = np.linalg.solve(K, (u_hat @ Bl.T)[..., None])[..., 0]  # (M, n)
    return np.imag(x_hat[:, :, None] * np.exp(1j * theta)[None, None, :])


class _Radau:
    """Newton's method on the Radau collocation equations of a batch."""

    def __init__(self, model: Any, p: Mapping[str, float], N: int) -> None:
        self.ev = _Evaluator(model, p)
        self.n = self.ev.n
        self.N = N
        self.theta = _stage_theta(N)

    def f_and_jac(self, X: np.ndarray, u: np.ndarray, jac: bool):
        """``f`` (M, N, 3, n) and ``df/dx`` (M, N, 3, n, n) at the stages."""
        M, N, s, n = X.shape
        Xr = X.reshape(M, N * s, n).transpose(0, 2, 1)  # (M, n, N s)
        F = self.ev.rhs(Xr, u)
        Fo = F.transpose(0, 2, 1).reshape(M, N, s, n)
        if not jac:
            return Fo, None
        G = self.ev.jac(Xr, u, F)  # (M, n, n, N s)
        return Fo, G.transpose(0, 3, 1, 2).reshape(M, N, s, n, n)

    def residual(self, X: np.ndarray, F: np.ndarray, h: np.ndarray) -> np.ndarray:
        x_start = np.roll(X[:, :, -1, :], 1, axis=1)  # (M, N, n): state at the step's start
        return (
            X
            - x_start[:, :, None, :]
            - h[:, None, None, None] * np.einsum("il,mjln->mjin", RADAU_A, F)
        )

    def step(self, G: np.ndarray, R: np.ndarray, h: np.ndarray):
        """Newton correction ``dX`` (M, N, 3, n), or ``None`` rows where singular."""
        M, N, s, n, _ = G.shape
        sn = s * n
        # E = I - h (A (x) I) blockdiag(G_l), rows (i, a), columns (l, b): block by
        # block, without the transposed six-index temporaries (a third of a step)
        E = np.empty((M, N, s, n, s, n))
        mh = -h[:, None, None, None]
        for i in range(s):
            for l in range(s):
                E[:, :, i, :, l, :] = mh * (RADAU_A[i, l] * G[:, :, l])
        E = E.reshape(M, N, sn, sn)
        E[..., np.arange(sn), np.arange(sn)] += 1.0
        ones = np.broadcast_to(np.tile(np.eye(n), (s, 1)), (M, N, sn, n))
        rhs = np.concatenate([-R.reshape(M, N, sn, 1), ones], axis=-1)
        bad = np.zeros(M, dtype=bool)
        try:
            sol = np.linalg.solve(E, rhs)  # (M, N, sn, n + 1)
        except np.linalg.LinAlgError:
            sol = np.zeros_like(rhs)
            for m in range(M):
                try:
                    sol[m] = np.linalg.solve(E[m], rhs[m])
                except np.linalg.LinAlgError:
                    bad[m] = True
        Y, Z = sol[..., 0], sol[..., 1:]  # (M, N, sn), (M, N, sn, n)
        phi, Phi = Y[:, :, -n:], Z[:, :, -n:, :]
        # monodromy and the inhomogeneous part of the one-period map
        Mt = np.broadcast_to(np.eye(n), (M, n, n)).copy()
        ct = np.zeros((M, n))
        for j in range(N):
            Mt = Phi[:, j] @ Mt
            ct = np.einsum("mab,mb->ma", Phi[:, j], ct) + phi[:, j]
        try:
            dx0 = np.linalg.solve(np.eye(n) - Mt, ct[..., None])[..., 0]
        except np.linalg.LinAlgError:
            dx0 = np.zeros((M, n))
            for m in range(M):
                try:
                    dx0[m] = np.linalg.solve(np.eye(n) - Mt[m], ct[m])
                except np.linalg.LinAlgError:
                    bad[m] = True
        dxs = np.empty((M, N, n))  # state correction at the start of each step
        d = dx0
        for j in range(N):
            dxs[:, j] = d
            d = np.einsum("mab,mb->ma", Phi[:, j], d) + phi[:, j]
        dX = Y + np.einsum("mjab,mjb->mja", Z, dxs)
        dX = dX.reshape(M, N, s, n)
        bad |= ~np.all(np.isfinite(dX.reshape(M, -1)), axis=1)
        return dX, bad, Mt


def solve_periodic_radau(
    model: Any,
    p: Mapping[str, float],
    omega: np.ndarray,
    A: np.ndarray,
    eta: np.ndarray,
    xi: np.ndarray,
    *,
    n_steps: int = 64,
    X0: np.ndarray | None = None,
    tol: float = 1e-8,
    max_iter: int = 25,
    homotopy: tuple[float, ...] = (0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0),
    multipliers: bool = False,
) -> RadauPeriodic:
    """Periodic responses of a tyre-only model to the inputs of eq. 3.6, by Radau IIA.

    Parameters
    ----------
    model : TyreOnlyModel
        Without delayed outputs; exact ``jacobians(x, u, p)`` are used when
        the model has them.
    p : mapping
        Parameter values.
    omega, A, eta, xi : array_like
        ``(M,)`` (broadcast): circular frequency (rad/s), yaw amplitude (rad),
        amplitude ratio (m/rad), phase lead of the lateral motion (rad).
    n_steps : int
        Radau steps per period.
    X0 : numpy.ndarray, optional
        ``(M, n_steps, 3, n)`` warm start (e.g. a neighbouring solution);
        default: the linear harmonic response.
    tol : float
        Newton stops when the correction, or the error estimated to be left
        after it (from the contraction of successive corrections), is below
        ``tol`` times the size of each state's orbit (per state, so that
        small states count).
    max_iter : int
        Newton iterations per attempt.
    homotopy : tuple of float
        Amplitude fractions tried, in order, for the problems on which Newton
        fails from the first start.
    multipliers : bool
        Also compute the largest Floquet multiplier of each orbit (one more
        Jacobian evaluation).

    Returns
    -------
    RadauPeriodic
        Failures are flagged in ``converged`` and ``message``, never raised.
    """
    if getattr(model, "forces_delayed", None) is not None:
        raise ValueError(
            f"model {getattr(model, 'name', model)!r} has delayed outputs; use the Fourier "
            "collocation (solve_periodic_batch), which shifts the delay exactly"
        )
    omega, A, eta, xi = np.broadcast_arrays(
        *(np.atleast_1d(np.asarray(v, dtype=float)) for v in (omega, A, eta, xi))
    )
    omega, A, eta, xi = (np.array(v) for v in (omega, A, eta, xi))
    N = int(n_steps)
    if N < 2:
        raise ValueError(f"n_steps must be at least 2, got {n_steps}")
    M = omega.size
    solver = _Radau(model, p, N)
    n = solver.n
    theta = solver.theta
    if X0 is None:
        X = _guess(model, p, omega, A, eta, xi, theta, N, n)
    else:
        X = np.array(X0, dtype=float).reshape(M, N, 3, n)
    X, ok, it, msg = _newton(solver, omega, A, eta, xi, X, tol, max_iter)
    todo = np.flatnonzero(~ok)
    if todo.size and homotopy:
        Xh, ok_h, it_h, why = _homotopy(
            solver, model, p, omega[todo], A[todo], eta[todo], xi[todo], homotopy, tol, max_iter
        )
        for j, m in enumerate(todo):
            if ok_h[j]:
                X[m], ok[m], it[m], msg[m] = Xh[j], True, it_h[j], ""
            else:
                msg[m] += f"; amplitude homotopy failed too: {why[j]}"
    W_y, W_z = _work(solver, omega, A, eta, xi, X)
    W_y = np.where(ok, W_y, np.nan)
    W_z = np.where(ok, W_z, np.nan)
    mult = None
    if multipliers:
        u = wheel_input(theta, omega, A, eta, xi)
        F, G = solver.f_and_jac(X, u, jac=True)
        h = 2.0 * np.pi / (omega * N)
        Mt = solver.step(G, solver.residual(X, F, h), h)[2]
        mult = np.where(ok, np.abs(np.linalg.eigvals(Mt)).max(axis=-1), np.nan)
    return RadauPeriodic(omega, A, eta, xi, N, X, W_y, W_z, ok, it, msg, mult)


def eta_tangent(
    model: Any,
    p: Mapping[str, float],
    omega: np.ndarray,
    A: np.ndarray,
    eta: np.ndarray,
    xi: np.ndarray,
    X: np.ndarray,
    *,
    delta: float = 1e-4,
) -> np.ndarray:
    """``dX/deta`` and ``dW/deta``: how the orbit and its energy move with ``eta``.

    The derivative of the collocation equations ``R(X, eta) = 0`` gives
    ``J dX/deta = -dR/deta``, solved with the same per-step elimination as a
    Newton step (one linear solve, exact Jacobian ``J``); ``dR/deta`` is a
    central difference of the rhs in the input (step ``delta`` in m/rad).
    Used as the predictor ``X + d eta * dX/deta`` when marching along a ray.

    Parameters
    ----------
    model, p, omega, A, eta, xi
        As for :func:`solve_periodic_radau`; ``(M,)`` after broadcasting.
    X : numpy.ndarray
        ``(M, N, 3, n)`` converged orbits at ``eta``.
    delta : float
        Difference step of ``eta``.

    Returns
    -------
    dX_deta : numpy.ndarray
        ``(M, N, 3, n)``.
    dW_deta : numpy.ndarray
        ``(M,)`` derivative of the energy ``W`` (J per m/rad), a central
        difference along the tangent.
    """
    omega, A, eta, xi = (
        np.array(v)
        for v in np.broadcast_arrays(
            *(np.atleast_1d(np.asarray(v, dtype=float)) for v in (omega, A, eta, xi))
        )
    )
    M, N, s, n = X.shape
    solver = _Radau(model, p, N)
    h = 2.0 * np.pi / (omega * N)
    u = wheel_input(solver.theta, omega, A, eta, xi)
    _, G = solver.f_and_jac(X, u, jac=True)
    Fp, _ = solver.f_and_jac(X, wheel_input(solver.theta, omega, A, eta + delta, xi), jac=False)
    Fm, _ = solver.f_and_jac(X, wheel_input(solver.theta, omega, A, eta - delta, xi), jac=False)
    dF = (Fp - Fm) / (2.0 * delta)
    dR = -h[:, None, None, None] * np.einsum("il,mjln->mjin", RADAU_A, dF)
    T, bad, _ = solver.step(G, dR, h)
    T[bad] = 0.0
    Wp = sum(_work(solver, omega, A, eta + delta, xi, X + delta * T))
    Wm = sum(_work(solver, omega, A, eta - delta, xi, X - delta * T))
    dW = np.where(bad, np.nan, (Wp - Wm) / (2.0 * delta))
    return T, dW


def _homotopy(solver, model, p, omega, A, eta, xi, fractions, tol, max_iter):
    """Raise the input amplitude along ``fractions``, all problems together.

    Starts from the linear response at the first fraction; later fractions
    start from the secant extrapolation of the last two solutions. A problem
    that fails at some fraction drops out.
    """
    N, n = solver.N, solver.n
    M = omega.size
    alive = np.ones(M, dtype=bool)
    X_ok = X_prev = None
    s_ok = s_prev = None
    it = np.zeros(M, dtype=int)
    why = [""] * M
    X = np.zeros((M, N, 3, n))
    for s in fractions:
        a = np.flatnonzero(alive)
        if a.size == 0:
            break
        if X_ok is None:
            start = _guess(model, p, omega[a], A[a] * s, eta[a], xi[a], solver.theta, N, n)
        elif X_prev is None:
            start = X_ok[a]
        else:  # secant predictor in the amplitude fraction
            start = X_ok[a] + (s - s_ok) / (s_ok - s_prev) * (X_ok[a] - X_prev[a])
        Xs, ok, its, msg = _newton(solver, omega[a], A[a] * s, eta[a], xi[a], start, tol, max_iter)
        X[a] = Xs
        it[a] = its
        for j in np.flatnonzero(~ok):
            why[a[j]] = f"at amplitude fraction {s:g}: {msg[j]}"
        alive[a[~ok]] = False
        X_prev, s_prev = X_ok, s_ok
        X_ok, s_ok = X.copy(), s
    return X, alive, it, why


def _guess(model, p, omega, A, eta, xi, theta, N, n):
    x = linear_periodic_guess(model, p, omega, A, eta, xi, theta)  # (M, n, N 3)
    return x.transpose(0, 2, 1).reshape(omega.size, N, 3, n)


def _work(solver: _Radau, omega, A, eta, xi, X):
    M, N, s, n = X.shape
    u = wheel_input(solver.theta, omega, A, eta, xi)  # (6, M, N s)
    Xr = X.reshape(M, N * s, n).transpose(0, 2, 1)
    Fy, Mz = solver.ev.forces(Xr, None, u)  # (M, N s)
    h = 2.0 * np.pi / (omega * N)
    w = np.tile(RADAU_B, N)[None, :] * h[:, None]
    return np.sum(w * Fy * u[1], axis=1), np.sum(w * Mz * u[4], axis=1)


def _newton(solver: _Radau, omega, A, eta, xi, X, tol, max_iter):
    """Newton on the batch; returns X, ok, iterations, messages.

    Full steps (a merit function on the residual rejects good Newton steps
    here: the stage residuals of the stiff states jump by orders of magnitude
    on the way to quadratic convergence); a step is halved only where it
    produces non-finite values, and a problem is given up when its
    corrections grow twice in a row (it then goes to the amplitude homotopy).
    """
    M = omega.size
    u = wheel_input(solver.theta, omega, A, eta, xi)
    h = 2.0 * np.pi / (omega * solver.N)
    ok = np.zeros(M, dtype=bool)
    it = np.zeros(M, dtype=int)
    msg = [""] * M
    active = np.ones(M, dtype=bool)
    X = X.copy()
    prev = np.full(M, np.inf)
    growth = np.zeros(M, dtype=int)

    def scale_of(Xa):  # per problem and state: the size of its orbit
        s = np.abs(Xa).max(axis=(1, 2))  # (m, n)
        return np.maximum(s, 1e-12 + 1e-8 * s.max(axis=1, keepdims=True))

    for k in range(1, max_iter + 1):
        a = np.flatnonzero(active)
        if a.size == 0:
            break
        Xa, ua, ha = X[a], u[:, a], h[a]
        Fa, G = solver.f_and_jac(Xa, ua, jac=True)
        dX, bad, _ = solver.step(G, solver.residual(Xa, Fa, ha), ha)
        dX[bad] = 0.0
        lam = np.ones(a.size)
        Xn = Xa + dX
        for _ in range(8):  # halve steps that leave the domain of finite values
            Fn, _ = solver.f_and_jac(Xn, ua, jac=False)
            nonfinite = ~np.all(np.isfinite(Fn.reshape(a.size, -1)), axis=1) & ~bad
            if not nonfinite.any():
                break
            lam[nonfinite] *= 0.5
            Xn[nonfinite] = Xa[nonfinite] + lam[nonfinite, None, None, None] * dX[nonfinite]
        bad |= ~np.all(np.isfinite(Fn.reshape(a.size, -1)), axis=1)
        sc = scale_of(Xn)
        step = np.abs(lam[:, None, None, None] * dX / sc[:, None, None, :])
        step = step.reshape(a.size, -1).max(axis=1)
        keep = ~bad
        X[a[keep]] = Xn[keep]
        it[a] = k
        growth[a] = np.where(step > prev[a], growth[a] + 1, 0)
        # converged: the error left after this full step, estimated from the
        # contraction theta = step / previous step as theta / (1 - theta) * step
        # (Hairer & Wanner, IV.8), is below tol; or a full step at the rounding
        # floor (no longer shrinking and already tiny)
        theta = np.where(np.isfinite(prev[a]), step / np.maximum(prev[a], 1e-300), np.inf)
        left = np.where(theta < 1.0, theta / (1.0 - np.minimum(theta, 0.999)) * step, np.inf)
        floor = (step >= 0.5 * prev[a]) & (step < 1e-7)
        done = keep & (lam == 1.0) & ((step <= tol) | (left <= tol) | floor)
        diverged = keep & ~done & (growth[a] >= 2)
        prev[a] = step
        for m in np.flatnonzero(bad):
            msg[a[m]] = "the Newton matrix is singular or the iteration produced non-finite values"
        for m in np.flatnonzero(diverged):
            msg[a[m]] = f"Newton diverged (corrections grew twice in a row, iteration {k})"
        ok[a[done]] = True
        active[a[done | bad | diverged]] = False
    for m in np.flatnonzero(active):
        msg[m] = f"Newton did not converge in {max_iter} iterations"
    return X, ok, it, msg
