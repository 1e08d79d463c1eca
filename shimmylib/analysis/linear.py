"""Linear stability of the trailing wheel with a string tyre, on parameter grids.

The closed-loop system matrix ``A`` comes from the symbolic layer
(:func:`shimmylib.symbolic.trailing_wheel.closed_loop`), turned into a
vectorised numpy function once. Every parameter may be an array; arrays
broadcast against each other, and the eigenvalues of all grid points are
computed in one batched call of :func:`numpy.linalg.eigvals` (no Python loop
per grid point).

Parameter names are those of :func:`shimmylib.load_parameters` (``e``, ``V``,
``k_psi``, ``k_y``, ``d_psi``, ``d_y``, ``m_w``, ``m_s``, ``I_wz``,
``I_sz``, ``a``, ``sigma_string``, ``c_c``), SI units. The tyre stiffnesses
``C_Fa`` and ``t_p`` are always derived from the string parameters
(eq. 2.15), and ``m = m_w + m_s``, ``I_z = I_wz + I_sz`` (Sec. 2.4).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache

import numpy as np
import numpy.typing as npt
import sympy as sp

from ..symbolic.stability import analytic_boundaries, hurwitz_conditions
from ..symbolic.trailing_wheel import closed_loop, trailing_wheel_equations
from ..symbolic.tyre import SYMBOLS, TYRE_MODELS

__all__ = [
    "EigenvalueMap",
    "analytic_boundary_values",
    "eigenvalues",
    "hurwitz_stable",
    "mode_properties",
    "eigenvalue_map",
    "symbol_values",
    "system_matrix",
    "von_schlippe_eigenvalues",
]

_BASE_NAMES = (
    "e",
    "V",
    "k_psi",
    "k_y",
    "d_psi",
    "d_y",
    "m_w",
    "m_s",
    "I_wz",
    "I_sz",
    "a",
    "sigma_string",
    "c_c",
)
_POSITIVE = ("V", "a", "sigma_string", "c_c", "m_w", "m_s", "I_wz", "I_sz", "k_psi", "k_y")


def symbol_values(
    params: Mapping[str, float] | None = None, **overrides: npt.ArrayLike
) -> dict[str, np.ndarray]:
    """Values of the symbols of the symbolic layer, possibly arrays.

    Parameters
    ----------
    params : mapping, optional
        Base parameter set (SI); default :func:`shimmylib.load_parameters`.
    **overrides : array_like
        Changed values of parameters (see the module docstring), scalars or
        arrays that broadcast against each other.

    Returns
    -------
    dict
        ``m, I_z, e, V, k_psi, k_y, d_psi, d_y, a, sigma, C_Fa, t_p``.

    Raises
    ------
    ValueError
        For an unknown parameter name, or a non-positive velocity, mass,
        inertia, stiffness or string parameter.
    """
    if params is None:
        from ..parameters import load_parameters

        params = load_parameters()
    v: dict[str, np.ndarray] = {}
    for name in _BASE_NAMES:
        v[name] = np.asarray(params[name], dtype=float)
    for name, value in overrides.items():
        if name not in _BASE_NAMES:
            raise ValueError(
                f"unknown parameter {name!r} for the linear trailing-wheel model; "
                f"valid names are {', '.join(_BASE_NAMES)}"
            )
        v[name] = np.asarray(value, dtype=float)
    for name in _POSITIVE:
        if not np.all(v[name] > 0):
            raise ValueError(f"{name} must be positive (got min {np.min(v[name]):g})")
    for name in ("d_psi", "d_y"):
        if not np.all(v[name] >= 0):
            raise ValueError(f"damping {name} cannot be negative")
    a, sig, cc = v["a"], v["sigma_string"], v["c_c"]
    C_Fa = 2.0 * cc * (sig + a) ** 2
    C_Ma = -2.0 * cc * a * (sig * (sig + a) + a * a / 3.0)
    return {
        "m": v["m_w"] + v["m_s"],
        "I_z": v["I_wz"] + v["I_sz"],
        "e": v["e"],
        "V": v["V"],
        "k_psi": v["k_psi"],
        "k_y": v["k_y"],
        "d_psi": v["d_psi"],
        "d_y": v["d_y"],
        "a": a,
        "sigma": sig,
        "C_Fa": C_Fa,
        "t_p": -C_Ma / C_Fa,
    }


_SYMBOL_ORDER = tuple(sorted(SYMBOLS))


def _check_tyre(tyre: str) -> None:
    if tyre not in TYRE_MODELS:
        raise ValueError(
            f"unknown tyre model {tyre!r} for the eigenvalue analysis; valid models are "
            f"{', '.join(map(repr, TYRE_MODELS))} (the others have a pure delay)"
        )


@cache
def _lambdified(exprs: tuple[sp.Expr, ...]):
    return sp.lambdify([SYMBOLS[n] for n in _SYMBOL_ORDER], list(exprs), "numpy")


def _evaluate(exprs: tuple[sp.Expr, ...], vals: Mapping[str, np.ndarray]) -> list[np.ndarray]:
    f = _lambdified(exprs)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = f(*[vals[n] for n in _SYMBOL_ORDER])
    return np.broadcast_arrays(*[np.asarray(o, dtype=float) for o in out])


def system_matrix(
    tyre: str = "straight_tangent",
    lateral: bool = False,
    params: Mapping[str, float] | None = None,
    **grid: npt.ArrayLike,
) -> np.ndarray:
    """Closed-loop system matrices on a parameter grid.

    Parameters
    ----------
    tyre : str
        ``"straight_tangent"`` or ``"kluiters"``.
    lateral : bool
        Yaw only (``False``) or yaw and lateral flexibility (``True``).
    params : mapping, optional
        Base parameters (SI); default the thesis baseline.
    **grid : array_like
        Parameter values that vary, broadcasting against each other.

    Returns
    -------
    numpy.ndarray
        Shape ``grid_shape + (n, n)``; state order as
        ``closed_loop(tyre, lateral).states``.
    """
    _check_tyre(tyre)
    A = closed_loop(tyre, lateral).A
    vals = symbol_values(params, **grid)
    entries = _evaluate(tuple(A), vals)
    n = A.shape[0]
    return np.stack(entries, axis=-1).reshape(entries[0].shape + (n, n))


def eigenvalues(
    tyre: str = "straight_tangent",
    lateral: bool = False,
    params: Mapping[str, float] | None = None,
    **grid: npt.ArrayLike,
) -> np.ndarray:
    """Eigenvalues (1/s) per grid point, sorted by decreasing real part.

    Same arguments as :func:`system_matrix`; returns shape ``grid_shape + (n,)``.
    """
    lam = np.linalg.eigvals(system_matrix(tyre, lateral, params, **grid))
    order = np.argsort(-lam.real, axis=-1, kind="stable")
    return np.take_along_axis(lam, order, axis=-1)


def mode_properties(lam: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Damped frequency (Hz) and damping ratio of eigenvalues.

    ``f = |Im lambda| / (2 pi)``, ``zeta = -Re lambda / |lambda|`` (negative
    for a growing mode).
    """
    lam = np.asarray(lam, dtype=complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        zeta = np.where(np.abs(lam) > 0, -lam.real / np.abs(lam), np.nan)
    return np.abs(lam.imag) / (2.0 * np.pi), zeta


@dataclass(frozen=True)
class EigenvalueMap:
    """Stability of the trailing wheel over a two-parameter grid.

    Attributes
    ----------
    tyre : str
    lateral : bool
    x_name, y_name : str
        Parameter names along the axes.
    x, y : ndarray
        Axis values (1-D, SI).
    eigenvalues : ndarray
        Shape ``(len(y), len(x), n)``, sorted by decreasing real part.
    max_real : ndarray
        Largest real part per point (1/s).
    stable : ndarray of bool
        ``max_real < 0``.
    kind : ndarray of str
        ``"stable"``, ``"oscillatory"`` (the leading eigenvalue is complex: shimmy)
        or ``"divergent"`` (real leading eigenvalue).
    frequency, damping_ratio : ndarray
        Damped frequency (Hz) and damping ratio of the least stable mode.
    """

    tyre: str
    lateral: bool
    x_name: str
    y_name: str
    x: np.ndarray
    y: np.ndarray
    eigenvalues: np.ndarray
    max_real: np.ndarray
    stable: np.ndarray
    kind: np.ndarray
    frequency: np.ndarray
    damping_ratio: np.ndarray

    def fraction_stable(self) -> float:
        """Share of grid points that are stable."""
        return float(np.mean(self.stable))


def eigenvalue_map(
    tyre: str,
    lateral: bool,
    x: tuple[str, npt.ArrayLike],
    y: tuple[str, npt.ArrayLike],
    params: Mapping[str, float] | None = None,
    **fixed: npt.ArrayLike,
) -> EigenvalueMap:
    """Eigenvalue stability map of chapter 2's linear trailing wheel over a grid.

    The grid route of the symbolic linear model (Figs. 2.11-2.13). The same
    tyres on the same suspension are :func:`shimmylib.trailing_wheel` models
    too, and :func:`shimmylib.stability_map` continues their Hopf curves
    exactly; a test checks that both routes agree.

    Parameters
    ----------
    tyre, lateral
        As :func:`system_matrix`.
    x, y : (name, values)
        Parameters along the horizontal and vertical axis, e.g.
        ``("e", np.linspace(-0.6, 0.6, 301))``, ``("V", from_kmh(...))``.
    params : mapping, optional
        Base parameters (SI); default the thesis baseline
        (:func:`shimmylib.load_parameters`).
    **fixed
        Further scalar parameter changes, e.g. ``k_psi=20e3``.

    Returns
    -------
    EigenvalueMap
    """
    xn, xv = x[0], np.asarray(x[1], dtype=float)
    yn, yv = y[0], np.asarray(y[1], dtype=float)
    if xv.ndim != 1 or yv.ndim != 1:
        raise ValueError("the axis values of a stability map must be 1-D arrays")
    X, Y = np.meshgrid(xv, yv, indexing="xy")
    lam = eigenvalues(tyre, lateral, params, **{xn: X, yn: Y}, **fixed)
    lead = lam[..., 0]
    freq, zeta = mode_properties(lead)
    stable = lead.real < 0
    scale = np.maximum(np.abs(lam).max(axis=-1), 1.0)
    oscill = np.abs(lead.imag) > 1e-9 * scale
    kind = np.where(stable, "stable", np.where(oscill, "oscillatory", "divergent"))
    return EigenvalueMap(tyre, lateral, xn, yn, xv, yv, lam, lead.real, stable, kind, freq, zeta)


def hurwitz_stable(
    lateral: bool = False,
    params: Mapping[str, float] | None = None,
    tyre: str = "straight_tangent",
    damping: bool = False,
    **grid: npt.ArrayLike,
) -> np.ndarray:
    """Stability from the symbolically derived Lienard-Chipart conditions.

    Parameters
    ----------
    lateral, params, **grid
        As :func:`eigenvalues`.
    tyre : str
        ``"straight_tangent"`` (default) or ``"kluiters"``.
    damping : bool
        ``False``: damping ``d_psi``, ``d_y`` set to zero, the case of
        eqs. 2.29 and 2.31. ``True``: the conditions of the damped system,
        with the damping values of ``params``/``grid``.

    Returns
    -------
    numpy.ndarray of bool
        All conditions positive, per grid point.
    """
    _check_tyre(tyre)
    cond = hurwitz_conditions(tyre, lateral, not damping)
    vals = symbol_values(params, **grid)
    out = _evaluate(tuple(cond.values()), vals)
    return np.logical_and.reduce([c > 0 for c in out])


def analytic_boundary_values(
    lateral: bool = False, params: Mapping[str, float] | None = None, **grid: npt.ArrayLike
) -> dict[str, np.ndarray]:
    """Numbers for the analytic boundaries of :func:`analytic_boundaries`.

    Yaw only: ``divergence``, ``hopf_lower``, ``hopf_upper`` (values of ``e``,
    m). Yaw and lateral: ``L``, ``P1``, ``P2`` (values of ``k_psi``,
    N m/rad, as functions of the grid's ``e``) and ``inertia`` (kg m^2,
    must be positive).
    """
    b = analytic_boundaries(lateral).boundaries
    vals = symbol_values(params, **grid)
    out = _evaluate(tuple(b.values()), vals)
    return dict(zip(b, out, strict=True))


def _structure(lateral: bool, vals: Mapping[str, np.ndarray]):
    """Numeric M, D, K, B and the wheel kinematics T on the grid."""
    tw = trailing_wheel_equations(lateral)
    lin = tw.linear
    mats = (lin.M, lin.D, lin.K, lin.B, tw.y_w.col_join(tw.psi))
    exprs = tuple(x for Mx in mats for x in Mx)
    out = _evaluate(exprs, vals)
    shape = out[0].shape
    res, k = [], 0
    for Mx in mats:
        n = Mx.shape[0] * Mx.shape[1]
        res.append(np.stack(out[k : k + n], axis=-1).reshape(shape + Mx.shape))
        k += n
    return res


def von_schlippe_eigenvalues(
    lateral: bool = False,
    params: Mapping[str, float] | None = None,
    tol: float = 1e-12,
    maxiter: int = 60,
    **grid: npt.ArrayLike,
) -> np.ndarray:
    """Characteristic roots with the exact-delay Von Schlippe tyre, near the Kluiters ones.

    The trailing wheel with the Von Schlippe tyre is a delay system with
    infinitely many characteristic roots. Its characteristic function is
    ``F(s) = (sigma p + 1) det(M s^2 + D s + K - B H(p) T)``, ``p = s/V``, with
    the exact transfer functions ``H`` of :func:`shimmylib.string_transfer`.
    Each eigenvalue of the Kluiters system (the second-order Pade
    approximation of the same delay) is refined by Newton's method on ``F``,
    for all grid points at once. The roots found are the ones the Pade
    approximation resolves (the least damped ones at shimmy wavelengths); the
    rest of the infinite chain lies further into the left half-plane and is
    not searched.

    Parameters
    ----------
    lateral, params, **grid
        As :func:`eigenvalues`.
    tol : float
        Relative step size at which Newton's method stops.
    maxiter : int
        Maximum number of Newton steps.

    Returns
    -------
    numpy.ndarray
        Roots (1/s), shape ``grid_shape + (n,)``, sorted by decreasing real
        part; ``nan`` where Newton's method did not converge or landed on a
        root already found from another starting point (sorted last).
    """
    from ..tyres.string import string_transfer

    vals = symbol_values(params, **grid)
    lam0 = eigenvalues("kluiters", lateral, params, **grid)
    M, D, K, B, T = (x[..., None, :, :] for x in _structure(lateral, vals))
    shape = lam0.shape
    V = np.broadcast_to(vals["V"], shape[:-1])[..., None]
    sig = np.broadcast_to(vals["sigma"], shape[:-1])[..., None]
    a_arr, s_arr = np.broadcast_to(vals["a"], shape[:-1])[..., None], sig
    c_c = np.broadcast_to(vals["C_Fa"] / (2.0 * (vals["sigma"] + vals["a"]) ** 2), shape[:-1])[
        ..., None
    ]
    if not (np.ptp(a_arr) == 0 and np.ptp(s_arr) == 0 and np.ptp(c_c) == 0):
        raise ValueError("von_schlippe_eigenvalues needs the same string parameters at every point")
    st = {"a": float(a_arr.flat[0]), "sigma": float(s_arr.flat[0]), "c_c": float(c_c.flat[0])}

    def F(s):
        p = s / V
        H = np.empty(s.shape + (2, 2), dtype=complex)
        for i, out in enumerate(("Fy", "Mz")):
            for j, inp in enumerate(("y", "psi")):
                H[..., i, j] = string_transfer("von_schlippe", out, inp, p, st)
        ss = s[..., None, None]
        Z = M * ss**2 + D * ss + K - B @ H @ T
        return (sig * p + 1.0) * np.linalg.det(Z)

    s = lam0.astype(complex).copy()
    done = np.zeros(shape, dtype=bool)
    for _ in range(maxiter):
        h = 1e-7 * (1.0 + np.abs(s))
        f0 = F(s)
        df = (F(s + h) - F(s - h)) / (2.0 * h)
        with np.errstate(divide="ignore", invalid="ignore"):
            ds = np.where(done, 0.0, f0 / df)
        s = s - ds
        done |= np.abs(ds) <= tol * np.maximum(np.abs(s), 1.0)
        if done.all():
            break
    s = np.where(done, s, np.nan)
    # two starting points may converge to the same root: keep the first one
    n = shape[-1]
    close = (
        np.abs(s[..., :, None] - s[..., None, :]) <= 1e-7 * np.maximum(np.abs(s), 1.0)[..., None]
    )
    dup = np.any(close & np.tri(n, n, -1, dtype=bool), axis=-1)
    s = np.where(dup, np.nan, s)
    order = np.argsort(-np.nan_to_num(s.real, nan=-np.inf), axis=-1, kind="stable")
    return np.take_along_axis(s, order, axis=-1)
