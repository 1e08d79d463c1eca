"""Symbolic equations of the tyre models on the trailing wheel (Ran 2016, chapters 2 and 4).

One source per model. Every model is assembled from two parts:

* a *tyre part* (:func:`_tyre_part`) that, given the wheel-centre point and
  the wheel frame, adds its bodies (contact patch, belt), springs, dampers,
  the tyre force and moment, and the first-order relaxation equations of
  the string tyres of chapter 2, straight tangent (eq. 2.24) and Kluiters
  (eq. 2.22), or of models m (eq. 4.1), mc (eqs. 4.2-4.3), mct (eq. 4.4,
  4.21d-e) and mctr (eqs. 4.5-4.14);
* a *carrier*: the trailing wheel suspension of Figs. 2.9 and 4.7 (yaw only
  or yaw plus lateral hinge flexibility), or a prescribed wheel-centre path for
  the tyre-only models (chapter 3 protocol).

Lagrange's equations are formed from the energies and loads
(:func:`shimmylib.symbolic.lagrange.mass_and_forcing`, checked against sympy's
``LagrangesMethod``) with the exact
planar kinematics (the large yaw angle psi is kept in sin and
cos, eq. 4.21). The tyre force ``Fyc`` and moment ``Mzc`` are placeholders
(symbols ``T_Fy``, ``T_Mz``): the Magic Formula is a force element evaluated
numerically from the slip quantities the model returns (``slips``), so that
it is differentiated once on its own and chain-ruled (see codegen). The string
tyres use the same split with a linear force element (``mf_variant="linear"``):
``Fyc = C_Fa alpha_F``, ``Mzc = C_Ma alpha_M`` with the stiffnesses of eq. 2.15
computed from the string parameters ``a``, ``sigma_string``, ``c_c``
(:func:`string_stiffnesses`), as :mod:`shimmylib.analysis.linear` does.

Frames: x forward, y to the left, z up; yaw counter-clockwise seen from above;
the wheel spins at ``Omega = V/R_e`` about its +y axis when rolling forward;
belt camber gamma_b is a rotation about the belt's forward axis (the belt's
bottom moves to +y). With these axes the side slip ``-V_cy/V_cx`` equals the
adapted convention of Sec. 2.2.2 (alpha = psi - dy/dt / V).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp
import sympy.physics.mechanics as me

from ..tyres.magic_formula import MF_PARAMETER_NAMES
from .damping import structural_damping_symbolic
from .lagrange import mass_and_forcing as _lagrange
from .names import LINEAR_TYRE_MODELS, MF_TYRE_MODELS, TYRE_MODELS

__all__ = [
    "INPUT_NAMES",
    "LINEAR_TYRE_MODELS",
    "MF_TYRE_MODELS",
    "TYRE_MODELS",
    "SymbolicModel",
    "param",
    "string_stiffnesses",
    "symbolic_trailing_wheel",
    "symbolic_tyre_only",
]

INPUT_NAMES: tuple[str, ...] = ("y_w", "dy_w", "ddy_w", "psi", "dpsi", "ddpsi")

_t = me.dynamicsymbols._t
_SYMS: dict[str, sp.Symbol] = {}


def param(name: str) -> sp.Symbol:
    """The (real) sympy symbol of parameter ``name`` (data/ name)."""
    if name not in _SYMS:
        _SYMS[name] = sp.Symbol(name, real=True)
    return _SYMS[name]


def _p(names: str) -> list[sp.Symbol]:
    return [param(n) for n in names.split()]


#: placeholders of the tyre force and moment at the contact patch
T_FY, T_MZ = sp.symbols("T_Fy T_Mz", real=True)

#: string parameters (data/ names) read by the linear force element
STRING_PARAMETER_NAMES: tuple[str, ...] = ("a", "sigma_string", "c_c")


def string_stiffnesses() -> tuple[sp.Expr, sp.Expr]:
    """Cornering and aligning stiffness ``(C_Fa, C_Ma)`` of the string tyre (eq. 2.15).

    ``C_Fa = 2 c_c (sigma + a)^2``, ``C_Ma = -C_Fa t_p = -2 c_c a (sigma (sigma + a) + a^2/3)``
    in the data/ symbols ``c_c``, ``sigma_string``, ``a``: the same expressions as
    :func:`shimmylib.analysis.linear.symbol_values`, so that both routes read the
    same parameters with the same meaning.
    """
    a, sigma, c_c = _p("a sigma_string c_c")
    C_Fa = 2 * c_c * (sigma + a) ** 2
    C_Ma = -2 * c_c * a * (sigma * (sigma + a) + a**2 / 3)
    return C_Fa, C_Ma


@dataclass
class SymbolicModel:
    """Equations ``M(q) q'' = F(x, T)``, ``z' = G(x, T)``, ``T = MF(S(x))``.

    Attributes
    ----------
    name : str
        Model key, e.g. ``"mct/lateral"``, ``"mc/tyre"``.
    tyre : str
        Tyre model of Table 4.1.
    q, u, z : list of Symbol
        Coordinates, their velocities (``d`` + name) and first-order tyre
        states. The state vector is ``x = q + u + z``.
    inputs : list of Symbol
        Prescribed wheel-centre motion (tyre-only models), else empty.
    mass, forcing : sympy.Matrix
        Lagrange's equations ``mass * q'' = forcing``; the structural damping
        ``-D_s u_s`` is included in ``forcing`` as an explicit function of the
        parameters (see :mod:`.damping`).
    zdot : sympy.Matrix
        Right-hand sides of the first-order tyre equations.
    slips : sympy.Matrix
        Inputs of the force element: ``(alpha_F, alpha_t)`` for the Magic
        Formula variant ``"side"`` (m, mc), ``(alpha_F, phi_F, alpha_t, phi_M)``
        for ``"turn"``; ``(alpha_F, alpha_M)`` with ``Fyc = C_Fa alpha_F``,
        ``Mzc = C_Ma alpha_M`` for ``"linear"`` (string tyres).
    mf_variant : str
        ``"side"``, ``"turn"`` or ``"linear"``.
    structure : list of int
        Indices in ``q`` of the structural coordinates (trailing wheel).
    M_L, K_L : sympy.Matrix
        Linearised mass and stiffness of the structure (eq. 4.16).
    axle_mass, axle_forcing : sympy.Matrix
        Tyre-only models: the force and moment on the wheel are
        ``axle_forcing - axle_mass * q''`` (generalised forces conjugate to the
        inertial ``y_w`` and to ``psi``).
    eom : sympy.Matrix
        Lagrange's equations in time functions, without structural damping
        but with a symbolic ``D_s``, for display.
    """

    name: str
    tyre: str
    q: list[sp.Symbol]
    u: list[sp.Symbol]
    z: list[sp.Symbol]
    inputs: list[sp.Symbol]
    mass: sp.Matrix
    forcing: sp.Matrix
    zdot: sp.Matrix
    slips: sp.Matrix
    mf_variant: str
    structure: list[int] = field(default_factory=list)
    M_L: sp.Matrix | None = None
    K_L: sp.Matrix | None = None
    axle_mass: sp.Matrix | None = None
    axle_forcing: sp.Matrix | None = None
    eom: sp.Matrix | None = None
    coords_t: list = field(default_factory=list)
    extra: dict = field(default_factory=dict)

    @property
    def states(self) -> list[sp.Symbol]:
        return list(self.q) + list(self.u) + list(self.z)

    def parameters(self) -> list[sp.Symbol]:
        """Every parameter symbol the model reads (sorted by name), the force element's included.

        The Magic Formula variants read every MF coefficient and ``F_z``; the
        linear one (string tyres) reads ``a``, ``sigma_string`` and ``c_c`` only.
        """
        syms: set[sp.Symbol] = set()
        for expr in (self.mass, self.forcing, self.zdot, self.slips):
            syms |= expr.free_symbols
        for extra in (self.axle_mass, self.axle_forcing, self.M_L, self.K_L):
            if extra is not None:
                syms |= extra.free_symbols
        syms -= set(self.states) | set(self.inputs) | {T_FY, T_MZ}
        names = {s.name for s in syms}
        if self.mf_variant == "linear":
            names |= set(STRING_PARAMETER_NAMES)
        else:
            names |= set(MF_PARAMETER_NAMES) | {"F_z"}
        if self.structure:
            names.add("zeta_s")
        return [param(n) for n in sorted(names)]


# ----------------------------------------------------------------------------- tyre parts
@dataclass
class _TyrePart:
    coords: list  # dynamicsymbols
    kinetic: sp.Expr
    potential: sp.Expr
    rayleigh: sp.Expr  # generalised dissipation function (rates may depend on q)
    loads: list  # (Point|Frame, Vector)
    points: list
    zsyms: list  # dynamicsymbols of first-order states
    zdot: list  # expressions
    slips: list
    mf_variant: str
    rim_mass: sp.Expr
    rim_inertia: sp.Expr
    extra: dict


def _in_frame(vec: me.Vector, frame: me.ReferenceFrame) -> tuple[sp.Expr, sp.Expr]:
    return vec.dot(frame.x), vec.dot(frame.y)


def _tyre_part(tyre: str, N: me.ReferenceFrame, W: me.ReferenceFrame, Wc: me.Point) -> _TyrePart:
    """Bodies, forces and relaxation equations of one tyre model."""
    m_w, I_wz = _p("m_w I_wz")
    Wc_vel = Wc.vel(N)
    if tyre in LINEAR_TYRE_MODELS:
        return _string_tyre(tyre, N, W, Wc)
    if tyre == "m":
        (sigma,) = _p("sigma_mf")
        alpha = me.dynamicsymbols("alpha")
        Vx, Vy = _in_frame(Wc_vel, W)
        zdot = [(-Vy - Vx * alpha) / sigma]  # eq. 4.1
        P = me.Point("P")
        P.set_pos(Wc, 0)
        P.set_vel(N, Wc_vel)
        loads = [(P, T_FY * W.y), (W, T_MZ * W.z)]
        return _TyrePart(
            [], 0, 0, 0, loads, [P], [alpha], zdot, [alpha, alpha], "side", m_w, I_wz,
            {"V_x": Vx, "V_y": Vy},
        )  # fmt: skip
    if tyre in ("mc", "mct"):
        m_c, k_c, d_c, sigma_c = _p("m_c k_c d_c sigma_c")
        y_c, alpha = me.dynamicsymbols("y_c alpha_c")
        P = Wc.locatenew("P", y_c * W.y)
        vP = P.pos_from(Wc).dt(N) + Wc_vel
        P.set_vel(N, vP)
        Vcx, Vcy = _in_frame(vP, W)
        Vcx, Vcy = sp.simplify(Vcx), sp.simplify(Vcy)
        kinetic = m_c * vP.dot(vP) / 2
        potential = k_c * y_c**2 / 2
        rayleigh = d_c * y_c.diff(_t) ** 2 / 2
        loads = [(P, T_FY * W.y), (W, T_MZ * W.z)]
        zsyms = [alpha]
        zdot = [(-Vcy - Vcx * alpha) / sigma_c]  # eq. 4.3 / 4.21d
        slips = [alpha, alpha]
        variant = "side"
        extra = {"V_cx": Vcx, "V_cy": Vcy}
        if tyre == "mct":
            phi = me.dynamicsymbols("phi")
            Vc = sp.sqrt(Vcx**2 + Vcy**2)  # eq. 4.22
            dpsi_c = W.ang_vel_in(N).dot(N.z)
            zsyms.append(phi)
            zdot.append((-Vcx * phi - Vcx * dpsi_c / Vc) / sigma_c)  # eq. 4.21e
            slips = [alpha, phi, alpha, phi]
            variant = "turn"
            extra["V_c"] = Vc
        return _TyrePart(
            [y_c], kinetic, potential, rayleigh, loads, [P], zsyms, zdot, slips, variant,
            m_w - m_c, I_wz, extra,
        )  # fmt: skip
    if tyre == "mctr":
        return _rigid_ring(N, W, Wc)
    raise ValueError(f"unknown tyre model {tyre!r}; valid: {', '.join(TYRE_MODELS)}")


def _string_tyre(tyre: str, N: me.ReferenceFrame, W: me.ReferenceFrame, Wc: me.Point) -> _TyrePart:
    """Straight tangent (eq. 2.24) and Kluiters (eq. 2.22) tyres in the wheel frame.

    The string carries no mass (Sec. 2.3): the whole wheel is rigid, the force
    acts at the contact centre below the wheel centre. Both models start from
    the deflection angle ``alpha_p = v_1/sigma`` of the leading contact point
    (``v_1``: its lateral deflection from the wheel plane), relaxed by the
    lateral velocity of the leading point ``V_y + a r`` as model m relaxes by
    ``V_y`` (eq. 4.1): ``sigma alpha_p' = -(V_y + a r) - V_x alpha_p``.

    * Straight tangent (eq. 2.24): the contact line lies along the string at the
      leading point, ``Fyc = C_Fa alpha_p``, ``Mzc = C_Ma alpha_p``.
    * Kluiters (eq. 2.22): the Von Schlippe contact line from the leading to
      the aft point, the travel delay ``2a`` replaced by its (2, 2) Pade
      approximation (eq. 2.21) in the travelled distance ``ds = V_x dt``. The
      leading point moves along the heading ``psi - alpha_p``; the heading of
      the contact line is that heading through the filter
      ``1/(1 + a d/ds + (a d/ds)^2/3)``. States: the angle ``alpha_l`` from the
      contact line to the wheel plane and the line's turn slip ``phi_l``
      (minus its curvature, rad/m, the sign of ``phi = -psi'/V``). Force and
      moment follow from the mean position and the slope of the line:
      ``Fyc = C_Fa (sigma alpha_p + a alpha_l)/(sigma + a)``, ``Mzc = C_Ma alpha_l``.

    Written this way only the wheel's velocities enter (no yaw acceleration,
    no inertial position): the chapter-2 form filters the inertial position
    ``q`` of the line instead, ``q' / V`` being its slope. Linearised, the
    transfer functions from ``(y_w, psi)`` to ``(Fy, Mz)`` equal those of
    :func:`shimmylib.symbolic.tyre.symbolic_tyre` (three states each, so
    the closed-loop spectra agree).
    """
    m_w, I_wz, a, sigma = _p("m_w I_wz a sigma_string")
    Wc_vel = Wc.vel(N)
    Vx, Vy = _in_frame(Wc_vel, W)
    r = W.ang_vel_in(N).dot(N.z)
    lead = Wc.locatenew("L", a * W.x)  # leading contact point (rigid with the wheel)
    _, V_ly = _in_frame(lead.v2pt_theory(Wc, N, W), W)  # = V_y + a r
    alpha_p = me.dynamicsymbols("alpha_p")
    zsyms = [alpha_p]
    zdot = [(-V_ly - Vx * alpha_p) / sigma]  # eq. 2.24 (with V -> V_x, dy/dt -> V_y)
    slips = [alpha_p, alpha_p]
    extra = {"V_x": Vx, "V_y": Vy, "V_ly": V_ly}
    if tyre == "kluiters":
        alpha_l, phi_l = me.dynamicsymbols("alpha_l phi_l")
        zsyms += [alpha_l, phi_l]
        zdot += [
            r + Vx * phi_l,  # the line's heading changes at -V_x phi_l
            3 * Vx * (alpha_p - alpha_l - a * phi_l) / a**2,  # Pade filter, eq. 2.21
        ]
        slips = [(sigma * alpha_p + a * alpha_l) / (sigma + a), alpha_l]
    elif tyre != "straight_tangent":
        raise ValueError(f"not a string tyre: {tyre!r}; valid: {', '.join(LINEAR_TYRE_MODELS)}")
    P = me.Point("P")
    P.set_pos(Wc, 0)
    P.set_vel(N, Wc_vel)
    loads = [(P, T_FY * W.y), (W, T_MZ * W.z)]
    return _TyrePart(
        [], 0, 0, 0, loads, [P], zsyms, zdot, slips, "linear", m_w, I_wz, extra,
    )  # fmt: skip


def _rigid_ring(N: me.ReferenceFrame, W: me.ReferenceFrame, Wc: me.Point) -> _TyrePart:
    """Rigid ring (eqs. 4.5-4.14): belt lateral/yaw/camber, patch lateral/yaw."""
    (V, m_w, I_wz, m_b, m_c, I_bx, I_by, I_bz, I_cz, k_by, k_bpsi, k_bgamma, k_cy, k_cpsi,
     d_by, d_bpsi, d_bgamma, d_cy, d_cpsi, R_l, R_e, sigma_c) = _p(
        "V m_w I_wz m_b m_c I_bx I_by I_bz I_cz k_by k_bpsi k_bgamma k_cy k_cpsi "
        "d_by d_bpsi d_bgamma d_cy d_cpsi R_l R_e sigma_c"
    )  # fmt: skip
    Omega = V / R_e
    y_b, psi_b, gamma_b, y_c, psi_c = me.dynamicsymbols("y_b psi_b gamma_b y_c psi_c")
    A = W.orientnew("A", "Axis", [psi_b, W.z])  # belt yaw
    B = A.orientnew("B", "Axis", [gamma_b, A.x])  # belt camber
    C = A.orientnew("C", "Axis", [psi_c, A.z])  # contact patch yaw
    Bc = Wc.locatenew("Bc", y_b * W.y)
    vB = Bc.pos_from(Wc).dt(N) + Wc.vel(N)
    Bc.set_vel(N, vB)
    # contact patch: below the belt centre at the loaded radius, projected on the road
    P = Bc.locatenew("P", (R_l * sp.sin(gamma_b) + y_c) * A.y)
    vP = P.pos_from(Wc).dt(N) + Wc.vel(N)
    P.set_vel(N, vP)
    w = B.ang_vel_in(N)
    wx, wy, wz = (w.dot(B.x), w.dot(B.y), w.dot(B.z))
    kinetic = (
        m_b * vB.dot(vB) / 2
        + (I_bx * wx**2 + I_by * (wy + Omega) ** 2 + I_bz * wz**2) / 2
        + m_c * vP.dot(vP) / 2
        + I_cz * C.ang_vel_in(N).dot(N.z) ** 2 / 2
    )
    potential = (
        k_by * y_b**2 + k_bpsi * psi_b**2 + k_bgamma * gamma_b**2 + k_cy * y_c**2
        + k_cpsi * psi_c**2
    ) / 2  # fmt: skip
    d = sp.Derivative
    # dampers of the carcass rotate with the wheel: rates seen in the spinning frame
    rayleigh = (
        d_by * d(y_b, _t) ** 2
        + d_bpsi * (d(psi_b, _t) + Omega * gamma_b) ** 2
        + d_bgamma * (d(gamma_b, _t) - Omega * psi_b) ** 2
        + d_cy * d(y_c, _t) ** 2
        + d_cpsi * d(psi_c, _t) ** 2
    ) / 2
    loads = [(P, T_FY * C.y), (C, T_MZ * C.z)]
    Vcx, Vcy = _in_frame(vP, C)
    Vc = sp.sqrt(Vcx**2 + Vcy**2)
    dpsi_c = C.ang_vel_in(N).dot(N.z)
    alpha_c, alpha_t, phi, phi_F2, phi_1, phi_2 = me.dynamicsymbols(
        "alpha_c alpha_t phi phi_F2 phi_1 phi_2"
    )
    psi_st = T_MZ * (1 / k_bpsi + 1 / k_cpsi)  # eq. 4.10
    sigma_t = sigma_F2 = sigma_phi1 = sigma_c / 2  # eq. 4.7
    sigma_phi2 = sigma_c / sp.Rational(3, 2)
    zsyms = [alpha_c, alpha_t, phi, phi_F2, phi_1, phi_2]
    zdot = [
        (-Vcy - Vcx * psi_st - Vcx * alpha_c) / sigma_c,  # 4.6a
        (Vcx * alpha_c - Vcx * alpha_t) / sigma_t,  # 4.6b
        (-dpsi_c - Vc * phi) / sigma_c,  # 4.6c
        (-dpsi_c - Vc * phi_F2) / sigma_F2,  # 4.6d
        (-dpsi_c - Vc * phi_1) / sigma_phi1,  # 4.6e
        (-dpsi_c - Vc * phi_2) / sigma_phi2,  # 4.6f
    ]
    phi_F = 2 * phi - phi_F2  # 4.11
    phi_M = phi + 4 * (phi_1 - phi_2)  # 4.12
    return _TyrePart(
        [y_b, psi_b, gamma_b, y_c, psi_c], kinetic, potential, rayleigh, loads, [Bc, P],
        zsyms, zdot, [alpha_c, phi_F, alpha_t, phi_M], "turn",
        m_w - m_b - m_c, I_wz - I_bz - I_cz,
        {"V_cx": Vcx, "V_cy": Vcy, "V_c": Vc, "psi_st": psi_st, "Omega": Omega},
    )  # fmt: skip


# ----------------------------------------------------------------------------- assembly
def _to_symbols(coords, zsyms, extra_funcs=()):
    """Substitution dict from time functions to plain symbols; and those symbols."""
    q = [sp.Symbol(c.func.__name__, real=True) for c in coords]
    u = [sp.Symbol("d" + c.func.__name__, real=True) for c in coords]
    z = [sp.Symbol(c.func.__name__, real=True) for c in zsyms]
    sub = {}
    for c, us in zip(coords, u, strict=True):
        sub[c.diff(_t, 2)] = sp.Symbol("dd" + c.func.__name__, real=True)
        sub[c.diff(_t)] = us
    for f, names in extra_funcs:
        for k, nm in enumerate(names):
            sub[f.diff(_t, k) if k else f] = sp.Symbol(nm, real=True)
    for c, qs in zip(coords, q, strict=True):
        sub[c] = qs
    for c, zs in zip(zsyms, z, strict=True):
        sub[c] = zs
    return sub, q, u, z


def _subs(expr, sub):
    """Replace time functions and their derivatives by symbols (structural, one pass)."""
    expr = sp.sympify(expr)
    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(lambda e: e.xreplace(sub))
    return expr.xreplace(sub)


def symbolic_trailing_wheel(tyre: str, lateral: bool = False) -> SymbolicModel:
    """The trailing wheel suspension (Figs. 2.9, 4.7) with tyre model ``tyre``.

    Parameters
    ----------
    tyre : {"straight_tangent", "kluiters", "m", "mc", "mct", "mctr"}
        A tyre model of :data:`TYRE_MODELS`.
    lateral : bool
        Include the lateral flexibility of the hinge (coordinate ``y_s``).

    Returns
    -------
    SymbolicModel
    """
    if tyre not in TYRE_MODELS:
        raise ValueError(f"unknown tyre model {tyre!r}; valid: {', '.join(TYRE_MODELS)}")
    V, e, m_s, I_sz, k_psi, d_psi, k_y, d_y, zeta_s, m_w, I_wz = _p(
        "V e m_s I_sz k_psi d_psi k_y d_y zeta_s m_w I_wz"
    )
    N = me.ReferenceFrame("N")
    psi = me.dynamicsymbols("psi")
    y_s = me.dynamicsymbols("y_s") if lateral else sp.Integer(0)
    W = N.orientnew("W", "Axis", [psi, N.z])
    O = me.Point("O")
    O.set_vel(N, 0)
    H = O.locatenew("H", V * _t * N.x + y_s * N.y)  # hinge, moving at V
    H.set_vel(N, H.pos_from(O).dt(N))
    Wc = H.locatenew("Wc", -e * W.x)  # wheel centre, a distance e behind the hinge
    Wc.set_vel(N, Wc.pos_from(O).dt(N))
    tp = _tyre_part(tyre, N, W, Wc)
    vW = Wc.vel(N)
    m_sr = m_s + tp.rim_mass
    I_sr = I_sz + tp.rim_inertia
    kinetic = m_sr * vW.dot(vW) / 2 + I_sr * psi.diff(_t) ** 2 / 2 + tp.kinetic
    potential = k_psi * psi**2 / 2 + tp.potential
    rayleigh = d_psi * psi.diff(_t) ** 2 / 2 + tp.rayleigh
    coords = [psi]
    if lateral:
        potential += k_y * y_s**2 / 2
        rayleigh += d_y * y_s.diff(_t) ** 2 / 2
        coords.append(y_s)
    coords += tp.coords
    mass, forcing = _lagrange(kinetic, potential, rayleigh, coords, tp.loads, N)

    # structure: suspension + whole wheel, tyre coordinates clamped (eq. 4.16)
    m_tot, I_tot = m_s + m_w, I_sz + I_wz
    if lateral:
        M_L = sp.Matrix([[I_tot + m_tot * e**2, -m_tot * e], [-m_tot * e, m_tot]])
        K_L = sp.diag(k_psi, k_y)
    else:
        M_L = sp.Matrix([[I_tot + m_tot * e**2]])
        K_L = sp.Matrix([[k_psi]])
    ns = M_L.rows
    D_sym = sp.Matrix(ns, ns, lambda i, j: sp.Symbol(f"D_s{i + 1}{j + 1}", real=True))
    D_s = structural_damping_symbolic(M_L, K_L, zeta_s)

    sub, q, u, z = _to_symbols(coords, tp.zsyms)
    eom_t = sp.Matrix(mass) * sp.Matrix([c.diff(_t, 2) for c in coords]) - forcing
    qd_struct_t = sp.Matrix([c.diff(_t) for c in coords[:ns]])
    eom_t = sp.Matrix(eom_t)
    eom_t[:ns, 0] = eom_t[:ns, 0] + D_sym * qd_struct_t
    mass_s = sp.Matrix(_subs(mass, sub))
    forcing_s = sp.Matrix(_subs(forcing, sub))
    forcing_s[:ns, 0] = forcing_s[:ns, 0] - D_s * sp.Matrix(u[:ns])
    zdot = sp.Matrix([_subs(g, sub) for g in tp.zdot])
    slips = sp.Matrix([_subs(s, sub) for s in tp.slips])
    extra = {k: _subs(v, sub) for k, v in tp.extra.items()}
    extra["D_s"] = D_s
    extra["D_sym"] = D_sym
    _check_free_of_time(mass_s, forcing_s, zdot, slips)
    return SymbolicModel(
        name=f"{tyre}/{'lateral' if lateral else 'yaw'}", tyre=tyre, q=q, u=u, z=z, inputs=[],
        mass=sp.Matrix(mass_s), forcing=sp.Matrix(forcing_s), zdot=zdot, slips=slips,
        mf_variant=tp.mf_variant, structure=list(range(ns)), M_L=M_L, K_L=K_L,
        eom=eom_t, coords_t=coords, extra=extra,
    )  # fmt: skip


def symbolic_tyre_only(tyre: str) -> SymbolicModel:
    """Tyre model ``tyre`` driven by a prescribed wheel-centre motion.

    The wheel centre moves along ``X = V t``, ``Y = y_w(t)`` with yaw
    ``psi(t)``; the inputs are ``y_w, dy_w, ddy_w, psi, dpsi, ddpsi``. The
    force and moment on the wheel (``axle_forcing - axle_mass q''``) are the
    generalised forces of the tyre on ``y_w`` (inertial lateral) and ``psi``.
    """
    if tyre not in TYRE_MODELS:
        raise ValueError(f"unknown tyre model {tyre!r}; valid: {', '.join(TYRE_MODELS)}")
    (V,) = _p("V")
    N = me.ReferenceFrame("N")
    y_w, psi = me.dynamicsymbols("y_w psi")
    W = N.orientnew("W", "Axis", [psi, N.z])
    O = me.Point("O")
    O.set_vel(N, 0)
    Wc = O.locatenew("Wc", V * _t * N.x + y_w * N.y)
    Wc.set_vel(N, Wc.pos_from(O).dt(N))
    tp = _tyre_part(tyre, N, W, Wc)
    coords = list(tp.coords) + [y_w, psi]
    mass, forcing = _lagrange(tp.kinetic, tp.potential, tp.rayleigh, coords, tp.loads, N)
    nt = len(tp.coords)
    sub, q_all, u_all, z = _to_symbols(coords, tp.zsyms)
    # inputs replace the wheel coordinates
    inputs = [sp.Symbol(n, real=True) for n in INPUT_NAMES]
    iy, idy, iddy, ip, idp, iddp = inputs
    wsub = {
        sp.Symbol("ddy_w", real=True): iddy, sp.Symbol("dy_w", real=True): idy,
        sp.Symbol("y_w", real=True): iy, sp.Symbol("ddpsi", real=True): iddp,
        sp.Symbol("dpsi", real=True): idp, sp.Symbol("psi", real=True): ip,
    }  # fmt: skip
    qdd_w = sp.Matrix([iddy, iddp])

    def conv(x):
        return _subs(x, sub).xreplace(wsub)

    mass_s = conv(mass)
    forcing_s = conv(forcing)
    # tyre equations: M_tt q_t'' = f_t - M_tw q_w''
    M_tt = mass_s[:nt, :nt]
    f_t = forcing_s[:nt, 0] - mass_s[:nt, nt:] * qdd_w if nt else sp.zeros(0, 1)
    axle_mass = mass_s[nt:, :nt]
    axle_forcing = forcing_s[nt:, 0] - mass_s[nt:, nt:] * qdd_w
    zdot = sp.Matrix([conv(g) for g in tp.zdot])
    slips = sp.Matrix([conv(s) for s in tp.slips])
    extra = {k: conv(v) for k, v in tp.extra.items()}
    _check_free_of_time(M_tt, f_t, zdot, slips, axle_forcing)
    return SymbolicModel(
        name=f"{tyre}/tyre", tyre=tyre, q=q_all[:nt], u=u_all[:nt], z=z, inputs=inputs,
        mass=sp.Matrix(M_tt), forcing=sp.Matrix(f_t), zdot=zdot, slips=slips,
        mf_variant=tp.mf_variant, axle_mass=sp.Matrix(axle_mass),
        axle_forcing=sp.Matrix(axle_forcing), coords_t=coords, extra=extra,
    )  # fmt: skip


def _check_free_of_time(*exprs) -> None:
    for ex in exprs:
        bad = sp.sympify(ex).atoms(sp.Function, sp.Derivative)
        bad = {b for b in bad if b.has(_t)}
        if bad or sp.sympify(ex).has(_t):
            raise RuntimeError(f"time functions left in the equations: {sorted(map(str, bad))}")
