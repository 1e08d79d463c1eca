"""Symbolic forms of the straight tangent and Kluiters tyre (eqs. 2.22, 2.24).

The tyre is written as a linear state-space system whose inputs are the
wheel-centre motion ``u = (y_w, dy_w/dt, psi, dpsi/dt)`` and whose outputs
are ``(Fy, Mz)``, the same layout as
:func:`shimmylib.tyres.string.tyre_state_space`. The parameters are the
symbols ``C_Fa`` (cornering stiffness), ``t_p`` (pneumatic trail, so that
``C_Ma = -C_Fa t_p``), ``sigma`` (relaxation length), ``a`` (half contact
length) and ``V`` (forward velocity).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..tyres.registry import ODE_MODELS, STRING_MODELS

__all__ = ["SYMBOLS", "SymbolicTyre", "symbolic_tyre"]

#: the symbols of the tyre and suspension parameters, shared by the symbolic layer
SYMBOLS: dict[str, sp.Symbol] = {
    name: sp.Symbol(name, positive=True)
    for name in ("C_Fa", "t_p", "sigma", "a", "V", "m", "I_z", "k_psi", "k_y", "d_psi", "d_y")
}
SYMBOLS["e"] = sp.Symbol("e", real=True)

#: the string tyres without delay (from :mod:`shimmylib.tyres.registry`)
TYRE_MODELS = ("straight_tangent", "kluiters")
assert set(TYRE_MODELS) == {n for n in ODE_MODELS if n in STRING_MODELS}


@dataclass(frozen=True)
class SymbolicTyre:
    """``z' = A z + B u``, ``(Fy, Mz) = C z + D u`` with ``u = (y_w, dy_w, psi, dpsi)``."""

    model: str
    states: tuple[str, ...]
    A: sp.Matrix
    B: sp.Matrix
    C: sp.Matrix
    D: sp.Matrix


def symbolic_tyre(model: str) -> SymbolicTyre:
    """Symbolic state-space form of a string tyre without delay.

    Parameters
    ----------
    model : str
        ``"straight_tangent"`` (eq. 2.24, state ``alpha'``) or ``"kluiters"``
        (eq. 2.22, states ``q, q', q''``).
    """
    C_Fa, t_p, sigma, a, V = (SYMBOLS[k] for k in ("C_Fa", "t_p", "sigma", "a", "V"))
    C_Ma = -C_Fa * t_p
    if model == "straight_tangent":
        A = sp.Matrix([[-V / sigma]])
        B = sp.Matrix([[0, -1 / sigma, V / sigma, -a / sigma]])
        C = sp.Matrix([[C_Fa], [C_Ma]])
        D = sp.zeros(2, 4)
        return SymbolicTyre(model, ("alpha_p",), A, B, C, D)
    if model == "kluiters":
        c3 = sigma * a**2 / (3 * V**3)
        c2 = (sigma * a + a**2 / 3) / V**2
        c1 = (sigma + a) / V
        A = sp.Matrix([[0, 1, 0], [0, 0, 1], [-1 / c3, -c1 / c3, -c2 / c3]])
        B = sp.zeros(3, 4)
        B[2, 0] = 1 / c3
        B[2, 2] = (sigma + a) / c3
        cv = C_Fa / (sigma + a)
        C = sp.Matrix([[cv, 0, cv * a**2 / (3 * V**2)], [0, -C_Ma / V, 0]])
        D = sp.zeros(2, 4)
        D[0, 0] = -cv
        D[1, 2] = C_Ma
        return SymbolicTyre(model, ("q", "dq", "ddq"), sp.simplify(A), B, C, D)
    raise ValueError(
        f"unknown tyre model {model!r} for the symbolic layer; valid models are "
        f"{', '.join(map(repr, TYRE_MODELS))}"
    )
