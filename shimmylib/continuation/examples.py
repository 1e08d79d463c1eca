"""Systems whose cycle bifurcations are known in closed form, for checks and teaching.

A unit cycle x' = x - y - x r^2, y' = x + y - y r^2 (period 2 pi; the cosine and
sine of its phase are x and y) carries a mode xi = (u, v) written in a frame that
turns half a revolution per period: xi = R(phase / 2) eta with eta' = A eta.  Over
one period xi comes back as R(pi) exp(2 pi A) = -exp(2 pi A), so the mode's
Floquet multipliers are -exp(2 pi lambda) for the eigenvalues lambda of A: a
period doubling where a real eigenvalue of A crosses 0, a Neimark-Sacker point
where a complex pair crosses the imaginary axis.  In xi, R A R^T needs only the
cosine and sine of the phase, so the system is smooth and autonomous; a cubic
-|xi|^2 xi saturates the mode.
"""

from __future__ import annotations

import numpy as np

from .ode import ODE

__all__ = ["period_doubling_example", "torus_example", "unit_cycle"]


def _half_turn_mode(x, y, u, v, a0, a1, s, t):
    """xi' for A = a0 I + a1 J + [[s, t], [t, -s]] in the half-turning frame."""
    S11, S12 = s * x - t * y, s * y + t * x
    q2 = u * u + v * v
    du = -0.5 * v + (a0 + S11) * u + (-a1 + S12) * v - q2 * u
    dv = 0.5 * u + (a1 + S12) * u + (a0 - S11) * v - q2 * v
    return du, dv


def _cycle(x, y):
    r2 = x * x + y * y
    return x - y - x * r2, x + y - y * r2


def period_doubling_example(mu: float = -0.3, nu: float = 0.0) -> ODE:
    """A cycle that period-doubles on the curve mu = nu^2.

    States x, y, u, v, w; A = diag(mu - nu^2, -1).  The unit cycle (u = v = w = 0,
    period 2 pi) has the multipliers -exp(2 pi (mu - nu^2)), -exp(-2 pi),
    exp(-4 pi) (radial), exp(2 pi (nu - 1/2)) (from the decoupled
    w' = (nu - 1/2) w - w^3) and the trivial 1.  Past the PD the doubled cycle
    is xi = sqrt(mu - nu^2) (cos t/2, sin t/2), of period 4 pi, and stable.  At
    nu = 1/2 a second multiplier reaches +1 on the PD curve (fold-flip, LPPD, at
    mu = 1/4).
    """

    def f(z, p):
        x, y, u, v, w = z
        lam = p["mu"] - p["nu"] ** 2
        du, dv = _half_turn_mode(x, y, u, v, 0.5 * (lam - 1), 0.0, 0.5 * (lam + 1), 0.0)
        return np.array([*_cycle(x, y), du, dv, (p["nu"] - 0.5) * w - w**3])

    return ODE(f, {"mu": mu, "nu": nu}, states=["x", "y", "u", "v", "w"])


def torus_example(mu: float = -0.3, beta: float = 0.04) -> ODE:
    """A cycle with a torus (Neimark-Sacker) bifurcation on mu = beta, 0 < beta < 1/4.

    States x, y, u, v; A = (mu - beta) I + [[0, -beta], [1, 0]].  The mode's
    multipliers are -exp(2 pi (mu - beta)) exp(+-2 pi i sqrt(beta)): on the unit
    circle at mu = beta, at the angle theta = pi - 2 pi sqrt(beta).  Along the
    curve the strong resonances lie at beta = 1/16 (R4, theta = pi/2) and
    beta = 1/36 (R3, theta = 2 pi/3); the curve ends at the 1:2 resonance
    mu = beta = 0, where the pair meets at -1 (A becomes a Jordan block).
    """

    def f(z, p):
        x, y, u, v = z
        b = p["beta"]
        du, dv = _half_turn_mode(x, y, u, v, p["mu"] - b, 0.5 * (1 + b), 0.0, 0.5 * (1 - b))
        return np.array([*_cycle(x, y), du, dv])

    return ODE(f, {"mu": mu, "beta": beta}, states=["x", "y", "u", "v"])


def unit_cycle(n_states: int, samples: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """One period (t, X) of the unit cycle, the other states zero: a start for cycles."""
    t = np.linspace(0, 2 * np.pi, samples)
    X = np.zeros((samples, n_states))
    X[:, 0], X[:, 1] = np.cos(t), np.sin(t)
    return t, X
