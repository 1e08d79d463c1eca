"""The trailing wheel of Fig. 2.9, derived with Lagrange's equations.

A wheel (mass ``m = m_w + m_s``, yaw inertia ``I_z = I_wz + I_sz`` about the
wheel centre, where the centre of mass sits) hangs on an arm behind a hinge.
The hinge moves forward at constant speed ``V``; it sits the mechanical trail
``e`` ahead of the wheel centre (``e > 0``: wheel behind the hinge). A yaw
spring ``k_psi`` and damper ``d_psi`` act about the hinge; with lateral
flexibility the hinge is also held laterally by ``k_y`` and ``d_y``. The tyre
force ``Fy`` acts at the contact centre (below the wheel centre) along the
wheel's lateral axis, the aligning moment ``Mz`` about the vertical.

Coordinates: the lateral position ``y_w`` of the wheel centre in the inertial
frame and the yaw angle ``psi`` (thesis Sec. 2.4). Without lateral flexibility
the hinge is fixed laterally and ``y_w = -e sin(psi)``.

The equations come from the kinetic and potential energy and the virtual work
of dampers and tyre, :func:`shimmylib.symbolic.lagrange.lagrange_equations`,
then linearised; they are not typed in. Tests compare them with eqs. 2.27 and
2.30 of the thesis.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp
import sympy.physics.mechanics as me

from .lagrange import LinearSecondOrder, lagrange_equations, linearize_second_order
from .reproducible import reproducible
from .tyre import SYMBOLS, symbolic_tyre

__all__ = [
    "ClosedLoop",
    "TrailingWheelEquations",
    "characteristic_polynomial",
    "closed_loop",
    "trailing_wheel_equations",
]

Fy, Mz = sp.symbols("F_y M_z", real=True)


@dataclass(frozen=True)
class TrailingWheelEquations:
    """Equations of motion of the trailing wheel.

    Attributes
    ----------
    lateral : bool
        Whether the hinge has lateral flexibility.
    coordinates : tuple
        Generalised coordinates (dynamicsymbols): ``(psi,)`` or ``(y_w, psi)``.
    eom : sympy.Matrix
        Nonlinear Lagrange equations, ``eom = 0``, in terms of ``F_y, M_z``.
    linear : LinearSecondOrder
        ``M q'' + D q' + K q = B (F_y, M_z)`` about the straight-ahead motion.
    y_w, psi : sympy.Matrix
        Rows mapping ``q`` to the wheel-centre lateral position and yaw angle
        (linearised kinematics), i.e. ``y_w = Ty q``, ``psi = Tpsi q``.
    """

    lateral: bool
    coordinates: tuple
    eom: sp.Matrix
    linear: LinearSecondOrder
    y_w: sp.Matrix
    psi: sp.Matrix


@cache
def trailing_wheel_equations(lateral: bool = False) -> TrailingWheelEquations:
    """Derive the trailing wheel's equations of motion (Lagrange).

    Parameters
    ----------
    lateral : bool
        ``False``: yaw only (eq. 2.27); ``True``: yaw and lateral (eq. 2.30).

    Returns
    -------
    TrailingWheelEquations
    """
    t = me.dynamicsymbols._t
    S = SYMBOLS
    m, I_z, e, V = S["m"], S["I_z"], S["e"], S["V"]
    k_psi, d_psi, k_y, d_y = S["k_psi"], S["d_psi"], S["k_y"], S["d_y"]
    psi = me.dynamicsymbols("psi")
    N = me.ReferenceFrame("N")
    B = N.orientnew("B", "Axis", (psi, N.z))  # wheel plane
    O = me.Point("O")  # road-fixed origin
    O.set_vel(N, 0)
    if lateral:
        y_w = me.dynamicsymbols("y_w")
        W = O.locatenew("W", (V * t - e * sp.cos(psi)) * N.x + y_w * N.y)
        q = (y_w, psi)
    else:
        W = O.locatenew("W", V * t * N.x - e * B.x)
        q = (psi,)
    W.set_vel(N, W.pos_from(O).dt(N))
    H = W.locatenew("H", e * B.x)  # the hinge, e ahead of the wheel centre
    H.set_vel(N, H.pos_from(O).dt(N))
    wheel = me.RigidBody("wheel", W, B, m, (me.inertia(B, 0, 0, I_z), W))
    T = wheel.kinetic_energy(N)
    y_h = H.pos_from(O).dot(N.y)  # lateral deflection of the hinge support
    U = k_psi * psi**2 / 2 + (k_y * y_h**2 / 2 if lateral else 0)
    forces = [
        (W, Fy * B.y),  # tyre force at the contact centre, along the wheel axle
        (B, Mz * N.z),  # aligning moment
        (B, -d_psi * psi.diff(t) * N.z),  # yaw damper
    ]
    if lateral:
        forces.append((H, -d_y * H.vel(N).dot(N.y) * N.y))  # lateral damper at the hinge
    eom = lagrange_equations(T, U, q, forces, N)
    lin = linearize_second_order(eom, q, (Fy, Mz))
    yw_expr = W.pos_from(O).dot(N.y)
    zero = dict.fromkeys(q, 0)
    Ty = sp.Matrix([[sp.diff(yw_expr, x).subs(zero) for x in q]])
    Tpsi = sp.Matrix([[sp.diff(psi, x) for x in q]])
    return TrailingWheelEquations(lateral, q, eom, lin, Ty, Tpsi)


@dataclass(frozen=True)
class ClosedLoop:
    """Trailing wheel and tyre as one linear system ``x' = A x``.

    Attributes
    ----------
    tyre : str
        Tyre model name.
    lateral : bool
        Lateral flexibility of the hinge.
    states : tuple of str
        Names of the state entries: coordinates, their rates, tyre states.
    A : sympy.Matrix
        System matrix in the symbols of :data:`shimmylib.symbolic.tyre.SYMBOLS`.
    """

    tyre: str
    lateral: bool
    states: tuple[str, ...]
    A: sp.Matrix

    @property
    def symbols(self) -> tuple[sp.Symbol, ...]:
        """Free symbols of ``A``, sorted by name."""
        return tuple(sorted(self.A.free_symbols, key=lambda s: s.name))

    def characteristic_polynomial(self, s: sp.Symbol | None = None) -> sp.Poly:
        """``det(s I - A)`` times the positive factor that clears denominators.

        The polynomial is returned with polynomial (not rational) coefficients
        in the parameters; the factor removed is a product of positive
        parameters, so stability and Hurwitz conditions are unchanged.
        """
        return characteristic_polynomial(self.tyre, self.lateral, s)


@cache
@reproducible
def closed_loop(tyre: str = "straight_tangent", lateral: bool = False) -> ClosedLoop:
    """Couple the trailing wheel with a string tyre (straight tangent or Kluiters).

    The state is ``(q, q', z)``: coordinates, their rates and the tyre states.

    Parameters
    ----------
    tyre : str
        ``"straight_tangent"`` or ``"kluiters"``.
    lateral : bool
        Yaw only (``False``) or yaw and lateral (``True``).

    Returns
    -------
    ClosedLoop
    """
    tw = trailing_wheel_equations(lateral)
    ty = symbolic_tyre(tyre)
    lin = tw.linear
    n = len(tw.coordinates)
    nz = ty.A.shape[0]
    Minv = lin.M.inv()
    # tyre input u = (y_w, dy_w, psi, dpsi) in terms of x = (q, q', z)
    Ux = sp.zeros(4, 2 * n)
    Ux[0, :n] = tw.y_w
    Ux[1, n:] = tw.y_w
    Ux[2, :n] = tw.psi
    Ux[3, n:] = tw.psi
    # forces (Fy, Mz) = C z + D u
    Fq = ty.D * Ux  # on (q, q')
    A = sp.zeros(2 * n + nz, 2 * n + nz)
    A[:n, n : 2 * n] = sp.eye(n)
    A[n : 2 * n, :n] = -Minv * lin.K
    A[n : 2 * n, n : 2 * n] = -Minv * lin.D
    A[n : 2 * n, : 2 * n] += Minv * lin.B * Fq
    A[n : 2 * n, 2 * n :] = Minv * lin.B * ty.C
    A[2 * n :, : 2 * n] = ty.B * Ux
    A[2 * n :, 2 * n :] = ty.A
    A = sp.simplify(A)
    qn = [str(x.func) if hasattr(x, "func") else str(x) for x in tw.coordinates]
    states = tuple(qn) + tuple("d" + x for x in qn) + ty.states
    return ClosedLoop(tyre, lateral, states, A)


@cache
@reproducible
def characteristic_polynomial(
    tyre: str = "straight_tangent", lateral: bool = False, s: sp.Symbol | None = None
) -> sp.Poly:
    """Characteristic polynomial of :func:`closed_loop`, denominators cleared.

    Parameters
    ----------
    tyre, lateral
        As :func:`closed_loop`.
    s : sympy.Symbol, optional
        The Laplace variable; default ``Symbol("s")``.

    Returns
    -------
    sympy.Poly
        In ``s``, with coefficients polynomial in the parameters and a
        positive leading coefficient (for positive parameters).
    """
    s = s if s is not None else sp.Symbol("s")
    cl = closed_loop(tyre, lateral)
    p = (s * sp.eye(cl.A.shape[0]) - cl.A).det(method="berkowitz")
    num, _den = sp.fraction(sp.factor(sp.together(sp.expand(p))))
    # the denominator is a product of positive parameters (m, I_z, sigma, V, a)
    return sp.Poly(sp.expand(num), s)
