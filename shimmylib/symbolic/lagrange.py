"""Helpers over :mod:`sympy.physics.mechanics` for Lagrange's equations.

The steps every model of the project takes: form Lagrange's equations of a
system (kinetic and potential energy, non-conservative forces and torques), as
equations or as mass matrix and forcing ``M q'' = f`` (the nonlinear models;
formed on plain symbols, with sympy's ``LagrangesMethod`` as the reference),
and linearise them about an equilibrium into ``M q'' + D q' + K q = B u``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp
import sympy.physics.mechanics as me

__all__ = [
    "LinearSecondOrder",
    "lagrange_equations",
    "linearize_second_order",
    "mass_and_forcing",
    "mass_and_forcing_by_lagranges_method",
]

_t = me.dynamicsymbols._t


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


def mass_and_forcing(
    kinetic: sp.Expr,
    potential: sp.Expr,
    rayleigh: sp.Expr,
    coords: Sequence[sp.Function],
    loads: Sequence[tuple] | None,
    N: me.ReferenceFrame,
) -> tuple[sp.Matrix, sp.Matrix]:
    """Mass matrix and forcing, ``M q'' = f``, of Lagrange's equations
    ``d/dt dL/dq' - dL/dq = Q - dR/dq'`` with ``L = kinetic - potential``.

    The same equations as :func:`mass_and_forcing_by_lagranges_method` (the tests
    compare the two), formed on plain symbols: every time function and its
    derivatives are symbols while differentiating, and d/dt is the chain rule over
    them.  sympy's own route differentiates expressions of time functions and
    substitutes q'' = 0 afterwards, four to five times slower here
    (``benchmarks/bench_lagrange.py``; mctr with lateral flexibility: 4.1 s
    against 0.9 s).  ``loads`` are (Point, force) and (ReferenceFrame, torque)
    pairs; their generalised forces come from the partial velocities, as in
    LagrangesMethod.
    """
    L = sp.sympify(kinetic - potential)
    R = sp.sympify(rayleigh)
    qd_t = [c.diff(_t) for c in coords]
    Q = [sp.Integer(0)] * len(coords)
    for obj, F in loads or ():
        v = obj.vel(N) if isinstance(obj, me.Point) else obj.ang_vel_in(N)
        for i, qd in enumerate(qd_t):
            Q[i] += v.diff(qd, N).dot(F)
    funcs = set(coords)
    for ex in (L, R, *Q):
        funcs |= {f.expr if isinstance(f, sp.Derivative) else f for f in me.find_dynamicsymbols(ex)}
    names = [f.func.__name__ for f in funcs]
    if len(set(names)) != len(names):  # one symbol per name: two functions must not share one
        raise ValueError(f"time functions with the same name: {sorted(names)}")
    fwd, bwd, nxt = {}, {}, {}  # time function -> symbol, back, symbol -> its derivative
    second = set()  # the symbols of second derivatives
    for f in sorted(funcs, key=str):
        syms = [sp.Symbol(f"_lagrange{k}_{f.func.__name__}", real=True) for k in range(3)]
        for k, s in enumerate(syms):
            fwd[f.diff(_t, k) if k else f] = s
            bwd[s] = f.diff(_t, k) if k else f
        nxt[syms[0]], nxt[syms[1]] = syms[1], syms[2]
        second.add(syms[2])
    Ls, Rs = L.xreplace(fwd), R.xreplace(fwd)
    q = [fwd[c] for c in coords]
    u = [fwd[c] for c in qd_t]
    n = len(coords)
    mass, forcing = sp.zeros(n, n), sp.zeros(n, 1)
    for i in range(n):
        p = Ls.diff(u[i])
        if p.free_symbols & second:
            # d/dt would need third derivatives: not a mechanical system of these coordinates
            raise ValueError(f"dL/d{coords[i].diff(_t)} holds a second derivative")
        # d/dt p without its q'' terms (those are the mass matrix's row)
        dpdt = p.diff(_t) + sum(
            (p.diff(s) * nxt[s] for s in p.free_symbols if s in nxt and s not in u),
            sp.Integer(0),
        )
        for j in range(n):
            mass[i, j] = p.diff(u[j])
        forcing[i] = Ls.diff(q[i]) - dpdt + Q[i].xreplace(fwd) - Rs.diff(u[i])
    return mass.xreplace(bwd), forcing.xreplace(bwd)


def mass_and_forcing_by_lagranges_method(
    kinetic: sp.Expr,
    potential: sp.Expr,
    rayleigh: sp.Expr,
    coords: Sequence[sp.Function],
    loads: Sequence[tuple] | None,
    N: me.ReferenceFrame,
) -> tuple[sp.Matrix, sp.Matrix]:
    """:func:`mass_and_forcing` by sympy's ``LagrangesMethod`` (the reference route,
    four to five times slower on the nonlinear models)."""
    lm = me.LagrangesMethod(kinetic - potential, list(coords), forcelist=loads or None, frame=N)
    lm.form_lagranges_equations()
    forcing = lm.forcing
    if rayleigh != 0:
        forcing = forcing + sp.Matrix([-sp.diff(rayleigh, c.diff(_t)) for c in coords])
    return lm.mass_matrix, forcing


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
