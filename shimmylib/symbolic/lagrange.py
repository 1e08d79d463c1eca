"""Helpers over :mod:`sympy.physics.mechanics` for Lagrange's equations.

Two small steps that every model of the project takes: form Lagrange's
equations of a system (kinetic and potential energy, non-conservative forces
and torques), and linearise them about an equilibrium into
``M q'' + D q' + K q = B u``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp
import sympy.physics.mechanics as me

__all__ = ["LinearSecondOrder", "lagrange_equations", "linearize_second_order"]


def lagrange_equations(
    kinetic: sp.Expr,
    potential: sp.Expr,
    coordinates: Sequence[sp.Function],
    forcelist: Sequence[tuple] = (),
    frame: me.ReferenceFrame | None = None,
) -> sp.Matrix:
    """Lagrange's equations ``d/dt dL/dq' - dL/dq - Q = 0``.

    Parameters
    ----------
    kinetic, potential : sympy expressions
        Kinetic energy ``T`` and potential energy ``U`` in terms of the
        coordinates (``dynamicsymbols``), their derivatives and time.
    coordinates : sequence of dynamicsymbols
        Generalised coordinates ``q``.
    forcelist : sequence of (Point, Vector) or (ReferenceFrame, Vector)
        Non-conservative forces at points and torques on frames.
    frame : ReferenceFrame, optional
        Inertial frame; needed when ``forcelist`` is not empty.

    Returns
    -------
    sympy.Matrix
        Left-hand sides (column), one per coordinate; the equations of motion
        are ``eom = 0``.
    """
    lm = me.LagrangesMethod(
        kinetic - potential, list(coordinates), forcelist=list(forcelist) or None, frame=frame
    )
    return sp.Matrix(lm.form_lagranges_equations())


@dataclass(frozen=True)
class LinearSecondOrder:
    """Linear equations ``M q'' + D q' + K q = B u``.

    Attributes
    ----------
    coordinates : tuple
        The coordinates ``q`` (dynamicsymbols).
    inputs : tuple
        The inputs ``u`` (symbols).
    M, D, K, B : sympy.Matrix
        Mass, damping, stiffness and input matrices.
    """

    coordinates: tuple
    inputs: tuple
    M: sp.Matrix
    D: sp.Matrix
    K: sp.Matrix
    B: sp.Matrix


def linearize_second_order(
    eom: sp.Matrix, coordinates: Sequence[sp.Function], inputs: Sequence[sp.Symbol] = ()
) -> LinearSecondOrder:
    """Linearise ``eom(q'', q', q, u) = 0`` about ``q = q' = q'' = 0, u = 0``.

    Raises
    ------
    ValueError
        If ``q = 0, u = 0`` is not an equilibrium of ``eom``.
    """
    t = me.dynamicsymbols._t
    q = list(coordinates)
    qd = [x.diff(t) for x in q]
    qdd = [x.diff(t, 2) for x in q]
    names = sp.symbols(f"_q0:{len(q)} _qd0:{len(q)} _qdd0:{len(q)}")
    nq = len(q)
    zq, zqd, zqdd = names[:nq], names[nq : 2 * nq], names[2 * nq :]
    # replace highest derivatives first
    sub = dict(zip(qdd, zqdd, strict=True))
    sub.update(zip(qd, zqd, strict=True))
    sub.update(zip(q, zq, strict=True))
    f = sp.Matrix(eom).subs(sub)
    zero = dict.fromkeys(list(names) + list(inputs), 0)
    f0 = sp.simplify(f.subs(zero))
    if any(v != 0 for v in f0):
        raise ValueError(f"q = 0, u = 0 is not an equilibrium: residual {list(f0)}")

    def jac(vars_):
        if not vars_:
            return sp.zeros(len(f), 0)
        return sp.simplify(f.jacobian(list(vars_)).subs(zero))

    return LinearSecondOrder(
        tuple(q), tuple(inputs), jac(zqdd), jac(zqd), jac(zq), -jac(list(inputs))
    )
