"""Validation systems with known answers, shared by the continuation tests."""

from __future__ import annotations

import numpy as np

from shimmylib import continuation as cont


def hopf_normal_form(a: float, b: float, omega: float) -> cont.ODE:
    """z' = (mu + i omega) z + (a + i b) z |z|^2 in x = Re z, y = Im z.

    Cycles: r^2 = -mu / a, period 2 pi / (omega + b r^2).  With q normalised to
    <q, q> = 1 (Kuznetsov), l1 = 2 a / omega.
    """

    def f(x, p):
        r2 = x[0] ** 2 + x[1] ** 2
        mu = p["mu"]
        return np.array(
            [
                mu * x[0] - omega * x[1] + (a * x[0] - b * x[1]) * r2,
                omega * x[0] + mu * x[1] + (b * x[0] + a * x[1]) * r2,
            ]
        )

    def jac(x, p):
        X, Y = x
        r2 = X * X + Y * Y
        mu = p["mu"]
        return np.array(
            [
                [mu + a * r2 + 2 * X * (a * X - b * Y), -omega - b * r2 + 2 * Y * (a * X - b * Y)],
                [omega + b * r2 + 2 * X * (b * X + a * Y), mu + a * r2 + 2 * Y * (b * X + a * Y)],
            ]
        )

    def jac_p(x, p, name):
        return np.array([x[0], x[1]])

    return cont.ODE(f, {"mu": -0.5}, jac, jac_p, states=["x", "y"])


def bautin(b2: float = 1.0) -> cont.ODE:
    """z' = (b1 + i) z + b2 z|z|^2 - z|z|^4.  LPC at b1 = -b2^2/4, r^2 = b2/2."""

    def f(x, p):
        r2 = x[0] ** 2 + x[1] ** 2
        g = p["b1"] + p["b2"] * r2 - r2**2
        return np.array([g * x[0] - x[1], g * x[1] + x[0]])

    return cont.ODE(f, {"b1": -0.5, "b2": b2}, states=["x", "y"])


def lorenz(rho: float = 10.0) -> cont.ODE:
    """Lorenz; Hopf of C+- at rho = s (s + b + 3) / (s - b - 1), omega^2 = b (s + rho)."""

    def f(x, p):
        s, b = p["sigma"], p["b"]
        return np.array(
            [s * (x[1] - x[0]), x[0] * (p["rho"] - x[2]) - x[1], x[0] * x[1] - b * x[2]]
        )

    def jac(x, p):
        s, b = p["sigma"], p["b"]
        return np.array([[-s, s, 0.0], [p["rho"] - x[2], -1.0, -x[0]], [x[1], x[0], -b]])

    def jac_p(x, p, name):
        return {
            "rho": np.array([0.0, x[0], 0.0]),
            "sigma": np.array([x[1] - x[0], 0.0, 0.0]),
            "b": np.array([0.0, 0.0, -x[2]]),
        }[name]

    return cont.ODE(
        f, {"rho": rho, "sigma": 10.0, "b": 8.0 / 3.0}, jac, jac_p, states=["x", "y", "z"]
    )


def brusselator(A: float = 1.0, B: float = 1.5) -> cont.ODE:
    def f(x, p):
        u, v = x
        return np.array([p["A"] - (p["B"] + 1) * u + u * u * v, p["B"] * u - u * u * v])

    return cont.ODE(f, {"A": A, "B": B}, states=["u", "v"])


def van_der_pol(mu: float = 0.1) -> cont.ODE:
    def f(x, p):
        return np.array([x[1], p["mu"] * (1 - x[0] ** 2) * x[1] - x[0]])

    def jac(x, p):
        m = p["mu"]
        return np.array([[0.0, 1.0], [-2 * m * x[0] * x[1] - 1.0, m * (1 - x[0] ** 2)]])

    def jac_p(x, p, name):
        return np.array([0.0, (1 - x[0] ** 2) * x[1]])

    return cont.ODE(f, {"mu": mu}, jac, jac_p, states=["x", "v"])


def vdp_period(mu):
    """Period of van der Pol's cycle for small mu (Andersen & Geer series for omega)."""
    om = 1 - mu**2 / 16 + 17 * mu**4 / 3072 + 35 * mu**6 / 884736 - 678899 * mu**8 / 5096079360
    return 2 * np.pi / om
