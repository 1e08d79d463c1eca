"""The simplified Magic Formula with turn slip of Appendix I (Ran 2016).

Lateral force ``Fy`` (eqs. I.4) and self-aligning moment ``Mz`` (eqs. I.5)
under side slip ``alpha`` (rad), turn slip ``phi`` (rad/m) and vertical load
``F_z`` (N), with the turn slip factors zeta_2 ... zeta_8 (eqs. I.6-I.12).
The formulas follow Appendix I as printed. Where Pacejka's MF 6.1 (2012,
ch. 4) differs, the MF 6.1 form is offered as a named option and is never the
default:

* ``zeta7="acos"`` uses (2/pi) acos(M_zphi90 / |D_rphi|) (MF 6.1, eq. 4.104)
  instead of the printed (2/pi) atan(M_zphi90 / (|D_rphi| + eps)) (eq. I.11a);
* ``trail_cos_alpha=True`` multiplies the pneumatic trail by cos(alpha_t) as
  MF 6.1 does; Appendix I has no such factor (eq. I.5h);
* ``trail_force="Fy"`` multiplies the trail by the turn-slipped lateral force
  instead of the zero-turn-slip force Fy0 that eq. I.5g prints.

The core is written once over a small math backend so that the same formulas
serve numpy (vectorised, broadcasting) and sympy (the symbolic models of
chapter 4 differentiate it); see :func:`mf_expressions`.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import SimpleNamespace

import numpy as np

__all__ = [
    "MF_PARAMETER_NAMES",
    "cornering_stiffness",
    "magic_formula",
    "magic_formula_terms",
    "mf_expressions",
    "pneumatic_trail",
    "turn_slip_factors",
]

#: Every parameter that the simplified Magic Formula reads.
MF_PARAMETER_NAMES: tuple[str, ...] = (
    "R_0", "F_z0",
    "pCy1", "pDy1", "pDy2", "pEy1", "pEy2", "pKy1", "pKy2", "pKy4", "pKy6", "pKy7",
    "qBz1", "qBz2", "qBz3", "qBz9", "qBz10", "qCz1", "qDz1", "qDz2", "qDz6", "qDz7",
    "qDz8", "qDz9", "qEz1", "qEz2", "qEz3", "qEz4",
    "pKyphi1", "pDyphi1", "pDyphi2", "pDyphi3", "pDyphi4",
    "pHyphi1", "pHyphi2", "pHyphi3", "pHyphi4", "pEgphi1", "pEgphi2",
    "qDtphi1", "qCrphi1", "qCrphi2", "qBrphi1", "qDrphi1", "qDrphi2",
)  # fmt: skip

#: eps_r of Appendix I: a small number that keeps denominators away from zero.
EPS_R = 1e-6

_ZETA7_FORMS = ("atan", "acos")
_TRAIL_FORCES = ("Fy0", "Fy")

_NUMPY = SimpleNamespace(
    sin=np.sin,
    cos=np.cos,
    tan=np.tan,
    atan=np.arctan,
    acos=np.arccos,
    sqrt=np.sqrt,
    abs=np.abs,
    pi=np.pi,
    clip01=lambda x: np.clip(x, 0.0, 1.0),
    where_zero=lambda x, at_zero, other: np.where(x == 0, at_zero, other),
)


def _sympy_backend():
    import sympy as sp

    return SimpleNamespace(
        sin=sp.sin,
        cos=sp.cos,
        tan=sp.tan,
        atan=sp.atan,
        acos=sp.acos,
        sqrt=sp.sqrt,
        abs=sp.Abs,
        pi=sp.pi,
        clip01=lambda x: x,
        # symbolic models are differentiated away from phi = 0; the value at
        # exactly zero is the pure side slip one (see turn_slip_factors).
        where_zero=lambda x, at_zero, other: other,
    )


def _mf_shape(lib, B, C, D, E, x):
    """D sin(C atan(B x - E (B x - atan(B x)))): the Magic Formula's shape."""
    Bx = B * x
    return D * lib.sin(C * lib.atan(Bx - E * (Bx - lib.atan(Bx))))


def _core(lib, alpha_F, phi_F, alpha_t, phi_M, Fz, P, zeta7, trail_cos_alpha, trail_force):
    """Appendix I, equation by equation. Returns a dict of every intermediate."""
    R0, Fz0 = P["R_0"], P["F_z0"]
    dfz = (Fz - Fz0) / Fz0  # (I.1)

    # turn slip factors of the lateral force (phi = phi_F)
    eps_g = P["pEgphi1"] * (1 + P["pEgphi2"] * dfz)  # (I.8i)
    K_yg = Fz * (P["pKy6"] + P["pKy7"] * dfz)  # (I.8h)
    K_yRphi0 = K_yg / (1 - eps_g)  # (I.8g)
    zeta3 = lib.cos(lib.atan(P["pKyphi1"] * R0**2 * phi_F**2))  # (I.7)
    K_ya = P["pKy1"] * Fz0 * lib.sin(P["pKy4"] * lib.atan(Fz / (P["pKy2"] * Fz0))) * zeta3  # (I.4g)

    B_yphi = (
        P["pDyphi1"] * (1 + P["pDyphi2"] * dfz) * lib.cos(lib.atan(P["pDyphi3"] * lib.tan(alpha_F)))
    )  # (I.6b)

    def zeta2_of(phi):  # (I.6a)
        Rphi = R0 * lib.abs(phi)
        return lib.cos(lib.atan(B_yphi * (Rphi + P["pDyphi4"] * lib.sqrt(Rphi))))

    C_Hyphi = P["pHyphi1"]  # (I.8c)
    D_Hyphi = P["pHyphi2"] + P["pHyphi3"] * dfz  # (I.8d)
    E_Hyphi = P["pHyphi4"]  # (I.8e)
    B_Hyphi = K_yRphi0 / (C_Hyphi * D_Hyphi * K_ya)  # (I.8f), with K_ya including zeta3

    def zeta4_of(phi):  # (I.8a-b)
        return 1 + _mf_shape(lib, B_Hyphi, C_Hyphi, D_Hyphi, E_Hyphi, R0 * phi)

    zeta2_F, zeta4_F = zeta2_of(phi_F), zeta4_of(phi_F)
    zeta2_M, zeta4_M = zeta2_of(phi_M), zeta4_of(phi_M)

    # lateral force (I.4)
    C_y = P["pCy1"]
    mu_y = P["pDy1"] + P["pDy2"] * dfz
    E_y = P["pEy1"] + P["pEy2"] * dfz
    D_y = mu_y * Fz * zeta2_F
    B_y = K_ya / (C_y * D_y)
    alpha_y = alpha_F + zeta4_F - 1
    Fy = _mf_shape(lib, B_y, C_y, D_y, E_y, alpha_y)

    # the same force with zero turn slip (every zeta = 1): Fy0 of eq. I.5g
    K_ya0 = P["pKy1"] * Fz0 * lib.sin(P["pKy4"] * lib.atan(Fz / (P["pKy2"] * Fz0)))
    D_y0 = mu_y * Fz
    B_y0 = K_ya0 / (C_y * D_y0)
    Fy0 = _mf_shape(lib, B_y0, C_y, D_y0, E_y, alpha_F)

    # turn slip factors of the moment (phi = phi_M)
    zeta5 = lib.cos(lib.atan(P["qDtphi1"] * R0 * phi_M))  # (I.9)
    zeta6 = lib.cos(lib.atan(P["qBrphi1"] * R0 * phi_M))  # (I.10)
    Mzphi_inf = P["qCrphi1"] * mu_y * R0 * Fz * lib.sqrt(Fz / Fz0)  # (I.11c)
    Mzphi90 = Mzphi_inf * (2 / lib.pi) * lib.atan(P["qCrphi2"] * R0 * lib.abs(phi_M))  # (I.11b)
    C_Drphi = P["qDrphi1"]  # (I.12c)
    E_Drphi = P["qDrphi2"]  # (I.12d)
    D_Drphi = Mzphi_inf / lib.sin(0.5 * lib.pi * C_Drphi)  # (I.12e)
    K_zgr0 = Fz * R0 * (P["qDz8"] + P["qDz9"] * dfz)  # (I.12g)
    B_Drphi = K_zgr0 / (C_Drphi * D_Drphi * (1 - eps_g) + EPS_R)  # (I.12f)
    D_rphi = _mf_shape(lib, B_Drphi, C_Drphi, D_Drphi, E_Drphi, R0 * phi_M)  # (I.12b)
    zeta8 = 1 + D_rphi  # (I.12a)
    if zeta7 == "atan":  # (I.11a) as printed
        z7 = (2 / lib.pi) * lib.atan(Mzphi90 / (lib.abs(D_rphi) + EPS_R))
    else:  # MF 6.1; the ratio is clipped to [0, 1] where acos is real
        z7 = (2 / lib.pi) * lib.acos(lib.clip01(Mzphi90 / (lib.abs(D_rphi) + EPS_R)))
    # With no turn slip every zeta is 1 (Appendix I); 0/0 otherwise.
    zeta7_v = lib.where_zero(phi_M, 1.0, z7)

    # self-aligning moment (I.5)
    B_t = P["qBz1"] + P["qBz2"] * dfz + P["qBz3"] * dfz**2
    C_t = P["qCz1"]
    D_t0 = R0 * (P["qDz1"] + P["qDz2"] * dfz) * Fz / Fz0
    D_t = D_t0 * zeta5
    E_t = (P["qEz1"] + P["qEz2"] * dfz + P["qEz3"] * dfz**2) * (
        1 + (2 / lib.pi) * P["qEz4"] * lib.atan(B_t * C_t * alpha_t)
    )
    Bta = B_t * alpha_t
    t0 = D_t * lib.cos(C_t * lib.atan(Bta - E_t * (Bta - lib.atan(Bta))))
    if trail_cos_alpha:
        t0 = t0 * lib.cos(alpha_t)
    Mz0 = -t0 * (Fy0 if trail_force == "Fy0" else Fy)
    B_r = (P["qBz9"] + P["qBz10"] * B_y * C_y) * zeta6
    C_r = zeta7_v
    D_r = Fz * R0 * (P["qDz6"] + P["qDz7"] * dfz) * zeta2_M + zeta8 - 1
    alpha_r = alpha_F + zeta4_M - 1
    Mzr = D_r * lib.cos(C_r * lib.atan(B_r * alpha_r))
    Mz = Mz0 + Mzr

    return {
        "Fy": Fy,
        "Mz": Mz,
        "Fy0": Fy0,
        "Mz0": Mz0,
        "Mzr": Mzr,
        "t0": t0,
        "K_ya": K_ya,
        "D_t0": D_t0,
        "zeta2": zeta2_F,
        "zeta2_M": zeta2_M,
        "zeta3": zeta3,
        "zeta4": zeta4_F,
        "zeta4_M": zeta4_M,
        "zeta5": zeta5,
        "zeta6": zeta6,
        "zeta7": zeta7_v,
        "zeta8": zeta8,
        "D_r": D_r,
        "D_rphi": D_rphi,
        "Mzphi90": Mzphi90,
    }


def _params(params: Mapping[str, float] | None) -> Mapping[str, float]:
    if params is None:
        return _default_params()
    missing = [n for n in MF_PARAMETER_NAMES if n not in params]
    if missing:
        raise KeyError(f"Magic Formula parameters missing: {', '.join(missing)}")
    return params


_DEFAULT: dict[str, float] = {}


def _default_params() -> Mapping[str, float]:
    if not _DEFAULT:
        from ..parameters import load_parameters

        p = load_parameters()
        _DEFAULT.update({n: p[n] for n in MF_PARAMETER_NAMES})
    return _DEFAULT


def _check_options(zeta7: str, trail_force: str) -> None:
    if zeta7 not in _ZETA7_FORMS:
        raise ValueError(f"zeta7 must be one of {_ZETA7_FORMS}, not {zeta7!r}")
    if trail_force not in _TRAIL_FORCES:
        raise ValueError(f"trail_force must be one of {_TRAIL_FORCES}, not {trail_force!r}")


def _evaluate(alpha, F_z, phi, params, alpha_t, phi_M, zeta7, trail_cos_alpha, trail_force):
    _check_options(zeta7, trail_force)
    P = _params(params)
    alpha_t = alpha if alpha_t is None else alpha_t
    phi_M = phi if phi_M is None else phi_M
    arrays = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (alpha, F_z, phi, alpha_t, phi_M))
    )
    a, Fz, ph, at, pm = arrays
    if np.any(Fz <= 0):
        raise ValueError("F_z must be positive: the Magic Formula is for a loaded tyre")
    for name, v in zip(("alpha", "F_z", "phi", "alpha_t", "phi_M"), arrays, strict=True):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name} contains NaN or infinite values")
    with np.errstate(invalid="ignore", divide="ignore"):
        out = _core(_NUMPY, a, ph, at, pm, Fz, P, zeta7, trail_cos_alpha, trail_force)
    return out


def magic_formula(
    alpha,
    F_z,
    phi=0.0,
    params: Mapping[str, float] | None = None,
    *,
    alpha_t=None,
    phi_M=None,
    zeta7: str = "atan",
    trail_cos_alpha: bool = False,
    trail_force: str = "Fy0",
):
    """Lateral force and self-aligning moment of the simplified Magic Formula.

    Parameters
    ----------
    alpha : float or array_like
        Side slip angle alpha_F in rad (the force's transient slip).
    F_z : float or array_like
        Vertical load in N (positive).
    phi : float or array_like, optional
        Turn slip phi_F in rad/m (default 0).
    params : mapping, optional
        Magic Formula coefficients by ASCII thesis name (a
        :class:`~shimmylib.ParameterSet` or a :func:`~shimmylib.read_tir`
        result); ``None`` means the thesis tyre (Table II.3).
    alpha_t, phi_M : float or array_like, optional
        Separate transient slip inputs of the moment (eqs. I.2-I.3): the trail
        slip alpha_t and the moment's turn slip phi_M. Default: ``alpha`` and
        ``phi``.
    zeta7 : {"atan", "acos"}
        Form of zeta_7: "atan" as Appendix I prints (eq. I.11a, the default),
        "acos" as MF 6.1 (Pacejka 2012).
    trail_cos_alpha : bool
        MF 6.1 option: multiply the pneumatic trail by cos(alpha_t).
    trail_force : {"Fy0", "Fy"}
        The force the trail multiplies: Fy0 at zero turn slip as printed
        (eq. I.5g), or the turn-slipped Fy.

    Returns
    -------
    (Fy, Mz) : tuple of ndarray or float
        Lateral force in N and self-aligning moment in N m, broadcast over the
        inputs (floats for scalar inputs).
    """
    out = _evaluate(alpha, F_z, phi, params, alpha_t, phi_M, zeta7, trail_cos_alpha, trail_force)
    Fy, Mz = out["Fy"], out["Mz"]
    if Fy.ndim == 0:
        return float(Fy), float(Mz)
    return Fy, Mz


def magic_formula_terms(
    alpha,
    F_z,
    phi=0.0,
    params: Mapping[str, float] | None = None,
    *,
    alpha_t=None,
    phi_M=None,
    zeta7: str = "atan",
    trail_cos_alpha: bool = False,
    trail_force: str = "Fy0",
) -> dict[str, np.ndarray]:
    """Every intermediate of :func:`magic_formula`, for inspection.

    Same arguments as :func:`magic_formula`. Keys: ``Fy``, ``Mz``, ``Fy0``
    (force at zero turn slip), ``Mz0`` (= -t0 Fy0), ``Mzr`` (residual moment),
    ``t0`` (pneumatic trail), ``K_ya``, ``D_t0``, ``D_r``, ``D_rphi``,
    ``Mzphi90``, and the factors ``zeta2`` ... ``zeta8``.
    """
    return _evaluate(alpha, F_z, phi, params, alpha_t, phi_M, zeta7, trail_cos_alpha, trail_force)


def turn_slip_factors(
    alpha, F_z, phi, params=None, *, phi_M=None, zeta7: str = "atan"
) -> dict[str, np.ndarray]:
    """The turn slip factors zeta_2 ... zeta_8 (eqs. I.6-I.12).

    ``zeta2``, ``zeta4`` are those of the force (phi_F = ``phi``), ``zeta2_M``,
    ``zeta4_M`` those of the moment (``phi_M``, default ``phi``). At zero turn
    slip every factor is 1; for zeta_7 the printed formula is 0/0 there and the
    pure side slip value 1 is used (it multiplies D_r, which is zero there
    with the thesis tyre). ``params`` as for :func:`magic_formula`; ``None``
    means the thesis tyre.
    """
    out = _evaluate(alpha, F_z, phi, params, None, phi_M, zeta7, False, "Fy0")
    keys = ("zeta2", "zeta2_M", "zeta3", "zeta4", "zeta4_M", "zeta5", "zeta6", "zeta7", "zeta8")
    return {k: out[k] for k in keys}


def cornering_stiffness(F_z, params=None):
    """K_ya = dFy/dalpha at zero slip (eq. I.4g with zeta_3 = 1), in N/rad.

    ``params`` as for :func:`magic_formula`; ``None`` means the thesis tyre.
    """
    return _evaluate(0.0, F_z, 0.0, params, None, None, "atan", False, "Fy0")["K_ya"][()]


def pneumatic_trail(F_z, params=None):
    """Pneumatic trail at zero slip, t_p = D_t0 (eq. I.5k), in m; -dMz/dFy there.

    ``params`` as for :func:`magic_formula`; ``None`` means the thesis tyre.
    """
    return _evaluate(0.0, F_z, 0.0, params, None, None, "atan", False, "Fy0")["D_t0"][()]


def mf_expressions(
    alpha_F,
    phi_F,
    alpha_t,
    phi_M,
    F_z,
    params: Mapping,
    *,
    zeta7: str = "atan",
    trail_cos_alpha: bool = False,
    trail_force: str = "Fy0",
    literal_zero_turn_slip: bool = False,
) -> dict:
    """The Magic Formula as sympy expressions (for symbolic models).

    Arguments are sympy expressions or symbols; ``params`` maps each name of
    :data:`MF_PARAMETER_NAMES` to a number or symbol. Returns the same dict of
    intermediates as the numeric evaluation (keys ``"Fy"``, ``"Mz"``, ...).
    With ``literal_zero_turn_slip`` the zero turn slip branch is taken where a
    turn slip is the literal 0, as the numeric evaluation does (for models
    without turn slip, whose generated code then needs no turn slip terms).
    """
    import sympy as sp

    _check_options(zeta7, trail_force)
    lib = _sympy_backend()
    if literal_zero_turn_slip:
        lib.where_zero = lambda x, at_zero, other: at_zero if sp.sympify(x) == 0 else other
    return _core(
        lib,
        alpha_F,
        phi_F,
        alpha_t,
        phi_M,
        F_z,
        params,
        zeta7,
        trail_cos_alpha,
        trail_force,
    )
