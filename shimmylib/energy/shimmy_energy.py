"""Shimmy energy: the energy flow method of S. Ran (2016), chapter 3.

The wheel centre is moved harmonically (eq. 3.6),

    y_w(t) = A eta sin(omega t + xi),    psi(t) = A sin(omega t),

and the *shimmy energy* (eq. 3.5) is the work the tyre's lateral force and
aligning moment do on the wheel over one period of the steady response,

    W = W_y + W_z,   W_y = int Fy dy_w/dt dt,   W_z = int Mz dpsi/dt dt.

``W > 0`` means the tyre feeds energy from the forward motion into the
lateral/yaw motion. ``A`` is the yaw amplitude (rad), ``eta`` the amplitude
ratio (m/rad), ``xi`` the phase lead of the lateral motion (rad); the path
wavelength ``lambda = 2 pi V/omega`` (m) fixes the frequency at speed ``V``.

Two independent routes:

* **analytic** (linear string models of chapter 2): from the transfer matrix
  of eq. 3.7, ``W11 .. W22`` of eq. 3.8 and the zero-energy boundary of
  eq. 3.10, which in the Cartesian form of the polar plane is a circle;
* **periodic** (any tyre-only model, :mod:`shimmylib.tyres.protocol`): the
  forced periodic response is solved for directly by Fourier collocation
  (:mod:`shimmylib.periodic.fourier`), and the power is integrated
  over one period. :func:`energy_by_simulation` is the plain check: simulate
  from rest until the response repeats itself.

Zero-energy boundaries of nonlinear models are found by root finding along
rays ``xi = const`` of the polar plane (:func:`zero_energy_boundary`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..periodic.fourier import PeriodicBatch, fourier_interpolate, solve_periodic_batch
from ..periodic.radau import eta_tangent, refine_steps, solve_periodic_radau
from ..tyres.linear_tyre_only import string_tyre_only
from ..tyres.registry import MF_MODELS, STRING_MODELS
from ..tyres.string import StringTyre, string_transfer
from .rays import ray_roots

__all__ = [
    "NONLINEAR_MODELS",
    "NoPeriodicResponseError",
    "PeriodicResponse",
    "STRING_MODELS",
    "ZeroEnergyBoundary",
    "contact_line_snapshot",
    "critical_wavelength",
    "energy_by_simulation",
    "energy_components",
    "periodic_response",
    "resolve_model",
    "shimmy_energy",
    "transfer_matrix",
    "zero_energy_boundary",
    "zero_energy_circle",
    "zero_energy_eta",
]

#: nonlinear tyre models of Table 4.1, resolved through ``shimmylib.models.tyre_only``
NONLINEAR_MODELS: tuple[str, ...] = MF_MODELS


class NoPeriodicResponseError(RuntimeError):
    """No periodic response to the prescribed wheel motion was found."""


# ----------------------------------------------------------------------------
# Input checks
# ----------------------------------------------------------------------------
def _valid_names() -> str:
    return ", ".join(repr(m) for m in STRING_MODELS + NONLINEAR_MODELS)


def _check_name(model: str) -> str:
    if model not in STRING_MODELS + NONLINEAR_MODELS:
        raise ValueError(
            f"unknown tyre model {model!r}; valid model names are {_valid_names()}, "
            "or pass a tyre-only model object (shimmylib.tyres.protocol.TyreOnlyModel)"
        )
    return model


def _as_float_array(name: str, value: npt.ArrayLike) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is not a number or an array of numbers") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return arr


def _check_inputs(wavelength, A, eta, xi):
    lam = _as_float_array("wavelength", wavelength)
    if np.any(lam <= 0):
        raise ValueError(f"the wavelength must be positive (m), got {wavelength!r}")
    A_ = _as_float_array("A", A)
    if np.any(A_ < 0):
        raise ValueError(f"the yaw amplitude A must be non-negative (rad), got {A!r}")
    eta_ = _as_float_array("eta", eta)
    if np.any(eta_ < 0):
        raise ValueError(
            f"the amplitude ratio eta must be non-negative (m/rad), got {eta!r}; "
            "a negative ratio is the same motion with xi + pi"
        )
    xi_ = _as_float_array("xi", xi)
    return lam, A_, eta_, xi_


def _string_params(params: Mapping[str, float] | None) -> Mapping[str, float]:
    if params is None:
        from ..parameters import load_parameters

        return load_parameters()
    return params


def resolve_model(model: Any, params: Mapping[str, float] | None = None) -> tuple[Any, dict]:
    """A tyre-only model object and its parameter values.

    Parameters
    ----------
    model : str or TyreOnlyModel
        A string model name (``"von_schlippe"``, ``"kluiters"``,
        ``"straight_tangent"``), a nonlinear model name (``"m"``, ``"mc"``,
        ``"mct"``, ``"mctr"``, through ``shimmylib.models.tyre_only``) or an
        object implementing the tyre-only protocol.
    params : mapping, optional
        Values that override the model's own ``params``.

    Returns
    -------
    (model, dict)
        The object and the parameter dict to call it with.
    """
    if isinstance(model, str):
        _check_name(model)
        if model in STRING_MODELS:
            obj = string_tyre_only(model, params)
        else:
            try:
                from ..models import tyre_only
            except ImportError as exc:  # pragma: no cover - depends on the chapter 4 work
                raise ValueError(
                    f"the nonlinear tyre model {model!r} needs shimmylib.models.tyre_only, "
                    f"which is not available ({exc}); pass a tyre-only model object instead"
                ) from None
            obj = tyre_only(model, params)
    else:
        obj = model
        for attr in ("states", "params", "rhs"):
            if not hasattr(obj, attr):
                raise TypeError(
                    f"{obj!r} is neither a model name ({_valid_names()}) nor a tyre-only model: "
                    f"it has no attribute {attr!r}"
                )
        if not (hasattr(obj, "forces") or hasattr(obj, "forces_delayed")):
            raise TypeError(f"{obj!r} has no forces(x, u, p) method")
    p = {k: float(v) for k, v in obj.params.items()}
    if params is not None:
        p.update({k: float(v) for k, v in params.items()})
    if "V" not in p:
        raise KeyError("the parameters must give the forward velocity 'V' (m/s)")
    return obj, p


# ----------------------------------------------------------------------------
# Analytic route (eqs. 3.7-3.10)
# ----------------------------------------------------------------------------
def transfer_matrix(
    model: str, wavelength: npt.ArrayLike, params: Mapping[str, float] | None = None
) -> dict[str, np.ndarray]:
    """Transfer matrix of eq. 3.7 at the path wavelength ``lambda``.

    ``H11 = H_Fy,yw``, ``H12 = H_Fy,psi``, ``H21 = H_Mz,yw``, ``H22 = H_Mz,psi``
    at ``p = s/V = 2 j pi/lambda`` (from eq. 2.16; note the minus signs of the
    first column, which the extracted eq. 3.7 drops).

    Parameters
    ----------
    model : str
        One of ``"segel"``, ``"von_schlippe"``, ``"kluiters"``,
        ``"straight_tangent"``.
    wavelength : array_like
        Path wavelength (m), > 0.
    params : mapping, optional
        String parameters; default :func:`shimmylib.load_parameters`.

    Returns
    -------
    dict
        Complex arrays ``"H11", "H12", "H21", "H22"`` (N/m, N/rad, N m/m, N m/rad).
    """
    if not isinstance(model, str) or model not in STRING_MODELS:
        raise ValueError(
            f"unknown linear string model {model!r}; the analytic route knows "
            f"{', '.join(map(repr, STRING_MODELS))}"
        )
    lam, *_ = _check_inputs(wavelength, 0.0, 0.0, 0.0)
    P = 2j * np.pi / lam
    par = _string_params(params)
    return {
        "H11": string_transfer(model, "Fy", "y", P, par),
        "H12": string_transfer(model, "Fy", "psi", P, par),
        "H21": string_transfer(model, "Mz", "y", P, par),
        "H22": string_transfer(model, "Mz", "psi", P, par),
    }


def _pade_delay(a: float, P: np.ndarray) -> np.ndarray:
    ap = a * P
    return (1.0 - ap + ap * ap / 3.0) / (1.0 + ap + ap * ap / 3.0)


def energy_components(
    model: str,
    wavelength: npt.ArrayLike,
    A: npt.ArrayLike,
    eta: npt.ArrayLike,
    xi: npt.ArrayLike,
    params: Mapping[str, float] | None = None,
) -> dict[str, np.ndarray]:
    """The energy components of eq. 3.8 for a linear string model.

    ``W11 = pi eta^2 A^2 H11 sin(th11)``, ``W12 = -pi eta A^2 H12 sin(xi - th12)``,
    ``W21 = pi eta A^2 H21 sin(xi + th21)``, ``W22 = pi A^2 H22 sin(th22)``
    (``H``, ``th``: magnitude and phase of the transfer matrix of eq. 3.7).

    Parameters
    ----------
    model : str
        A linear string model name.
    wavelength, A, eta, xi : array_like
        Path wavelength (m), yaw amplitude (rad), amplitude ratio (m/rad) and
        phase lead of the lateral motion (rad); broadcast together.
    params : mapping, optional
        String parameters; default :func:`shimmylib.load_parameters`.

    Returns
    -------
    dict
        ``W11, W12, W21, W22`` and ``W_y = W11 + W12``, ``W_z = W21 + W22``,
        ``W`` (J). For the Von Schlippe and Kluiters models also
        ``W_y_contact`` and ``W_z_contact``: the work of Fy on the lateral
        velocity of the contact-line centre and of Mz on the yaw rate of the
        contact line.
    """
    lam, A_, eta_, xi_ = _check_inputs(wavelength, A, eta, xi)
    lam, A_, eta_, xi_ = np.broadcast_arrays(lam, A_, eta_, xi_)
    H = transfer_matrix(model, lam, params)
    mag = {k: np.abs(v) for k, v in H.items()}
    th = {k: np.angle(v) for k, v in H.items()}
    pa2 = np.pi * A_**2
    out = {
        "W11": pa2 * eta_**2 * mag["H11"] * np.sin(th["H11"]),
        "W12": -pa2 * eta_ * mag["H12"] * np.sin(xi_ - th["H12"]),
        "W21": pa2 * eta_ * mag["H21"] * np.sin(xi_ + th["H21"]),
        "W22": pa2 * mag["H22"] * np.sin(th["H22"]),
    }
    out["W_y"] = out["W11"] + out["W12"]
    out["W_z"] = out["W21"] + out["W22"]
    out["W"] = out["W_y"] + out["W_z"]
    if model in ("von_schlippe", "kluiters"):
        st = StringTyre.from_params(_string_params(params))
        P = 2j * np.pi / lam
        Y = A_ * eta_ * np.exp(1j * xi_)
        Psi = A_ + 0j
        y1 = (Y + (st.sigma + st.a) * Psi) / (st.sigma * P + 1.0)
        E = np.exp(-2.0 * st.a * P) if model == "von_schlippe" else _pade_delay(st.a, P)
        y2 = E * y1
        F = H["H11"] * Y + H["H12"] * Psi
        Mz = H["H21"] * Y + H["H22"] * Psi
        # int Re(F e^{jwt}) d/dt Re(Z e^{jwt}) dt = pi Im(F conj(Z))
        out["W_y_contact"] = np.pi * np.imag(F * np.conj(0.5 * (y1 + y2)))
        out["W_z_contact"] = np.pi * np.imag(Mz * np.conj((y1 - y2) / (2.0 * st.a)))
    return out


def zero_energy_eta(
    model: str,
    wavelength: npt.ArrayLike,
    xi: npt.ArrayLike,
    params: Mapping[str, float] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude ratios of zero shimmy energy along the ray ``xi`` (eq. 3.10).

    ``W`` is quadratic in ``eta``:
    ``W/(pi A^2) = H11 sin(th11) eta^2 + (H21 sin(xi + th21) - H12 sin(xi - th12)) eta
    + H22 sin(th22)``, so the roots do not depend on ``A``.

    Parameters
    ----------
    model : str
        A linear string model name.
    wavelength, xi : array_like
        Path wavelength (m) and phase lead (rad); broadcast together.
    params : mapping, optional
        String parameters; default the thesis string tyre
        (:func:`shimmylib.load_parameters`).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        The smaller and the larger root (m/rad); ``nan`` where the root is
        complex or negative (the ray does not cross the boundary there).
    """
    lam, _, _, xi_ = _check_inputs(wavelength, 0.0, 0.0, xi)
    lam, xi_ = np.broadcast_arrays(lam, xi_)
    H = transfer_matrix(model, lam, params)
    a2 = np.imag(H["H11"])
    b = np.abs(H["H21"]) * np.sin(xi_ + np.angle(H["H21"])) - np.abs(H["H12"]) * np.sin(
        xi_ - np.angle(H["H12"])
    )
    c = np.imag(H["H22"])
    disc = b * b - 4.0 * a2 * c
    with np.errstate(invalid="ignore", divide="ignore"):
        sq = np.sqrt(disc)
        r1 = (-b + sq) / (2.0 * a2)
        r2 = (-b - sq) / (2.0 * a2)
    lo, hi = np.minimum(r1, r2), np.maximum(r1, r2)
    lo = np.where((disc >= 0) & (lo >= 0), lo, np.nan)
    hi = np.where((disc >= 0) & (hi >= 0), hi, np.nan)
    return lo, hi


def zero_energy_circle(
    model: str, wavelength: npt.ArrayLike, params: Mapping[str, float] | None = None
) -> dict[str, np.ndarray]:
    """The zero-energy boundary of a linear model as a circle in the polar plane.

    With ``X = eta cos(xi)``, ``Y = eta sin(xi)``, eq. 3.10 reads
    ``Im(H11) (X^2 + Y^2) + (Im H12 + Im H21) X + (Re H21 - Re H12) Y + Im(H22) = 0``:
    a circle (Besselink's observation for the straight tangent tyre holds for
    every linear model).

    Parameters
    ----------
    model : str
        A linear string model name.
    wavelength : array_like
        Path wavelength (m).
    params : mapping, optional
        String parameters; default the thesis string tyre
        (:func:`shimmylib.load_parameters`).

    Returns
    -------
    dict
        ``"x", "y"`` (centre, m/rad), ``"radius"`` (m/rad; ``nan`` if the
        circle is imaginary), ``"inside_positive"`` (bool: ``W > 0`` inside).
    """
    H = transfer_matrix(model, wavelength, params)
    qa = np.imag(H["H11"])
    beta = np.imag(H["H12"]) + np.imag(H["H21"])
    gamma = np.real(H["H21"]) - np.real(H["H12"])
    cx, cy = -beta / (2.0 * qa), -gamma / (2.0 * qa)
    r2 = cx**2 + cy**2 - np.imag(H["H22"]) / qa
    with np.errstate(invalid="ignore"):
        r = np.sqrt(r2)
    return {"x": cx, "y": cy, "radius": r, "inside_positive": qa < 0}


def critical_wavelength(
    model: str = "von_schlippe",
    params: Mapping[str, float] | None = None,
    bracket: tuple[float, float] | None = None,
) -> float:
    """Critical path wavelength ``lambda_0``: pure-yaw shimmy energy changes sign.

    Above ``lambda_0`` a pure yaw motion gains energy from the tyre (``W22 > 0``).

    Parameters
    ----------
    model : str
        A linear string model name.
    params : mapping, optional
        String parameters; default the thesis string tyre
        (:func:`shimmylib.load_parameters`).
    bracket : (float, float), optional
        Wavelengths (m) that bracket the sign change; default ``(5a, 200a)``.

    Returns
    -------
    float
        ``lambda_0`` (m), by Brent's method.
    """
    from scipy.optimize import brentq

    st = StringTyre.from_params(_string_params(params))
    lo, hi = bracket if bracket is not None else (5.0 * st.a, 200.0 * st.a)

    def w22(lam: float) -> float:
        return float(np.imag(transfer_matrix(model, lam, params)["H22"]))

    if w22(lo) * w22(hi) > 0:
        raise ValueError(
            f"the pure-yaw energy of {model!r} does not change sign between {lo} and {hi} m"
        )
    return brentq(w22, lo, hi, xtol=1e-14, rtol=1e-13)


# ----------------------------------------------------------------------------
# Time-domain route: forced periodic response
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class PeriodicResponse:
    """The steady periodic response of a tyre to the wheel motion of eq. 3.6.

    Attributes
    ----------
    model : str
        Model name.
    wavelength, A, eta, xi, V : float
        The input (m, rad, m/rad, rad) and the speed (m/s).
    omega, period : float
        Circular frequency (rad/s) and period (s).
    t : numpy.ndarray
        ``(N,)`` times over one period (s), ``t[0] = 0``.
    states : tuple of str
        Names of the rows of ``x``.
    x : numpy.ndarray
        ``(n, N)`` tyre states.
    y_w, dy_w, psi, dpsi : numpy.ndarray
        Wheel-centre motion (m, m/s, rad, rad/s).
    Fy, Mz : numpy.ndarray
        Force (N) and moment (N m) on the wheel.
    P_y, P_z : numpy.ndarray
        Powers ``Fy dy_w/dt`` and ``Mz dpsi/dt`` (W).
    W, W_y, W_z : float
        Shimmy energy and its lateral and yaw parts (J).
    y1, y2 : numpy.ndarray or None
        Lateral positions of the leading and aft contact point (m), when the
        model exposes its contact line.
    iterations : int
        Newton iterations; ``resolution``: relative size of the top harmonics.
    """

    model: str
    wavelength: float
    A: float
    eta: float
    xi: float
    V: float
    omega: float
    period: float
    t: np.ndarray
    states: tuple[str, ...]
    x: np.ndarray
    y_w: np.ndarray
    dy_w: np.ndarray
    psi: np.ndarray
    dpsi: np.ndarray
    Fy: np.ndarray
    Mz: np.ndarray
    P_y: np.ndarray
    P_z: np.ndarray
    W: float
    W_y: float
    W_z: float
    y1: np.ndarray | None
    y2: np.ndarray | None
    iterations: int
    resolution: float

    @property
    def x_over_lambda(self) -> np.ndarray:
        """Travelled distance over the wavelength, ``V t/lambda`` (the abscissa of Figs 3.6-3.7)."""
        return self.t / self.period


def _batch(
    obj: Any,
    p: Mapping[str, float],
    lam: np.ndarray,
    A: np.ndarray,
    eta: np.ndarray,
    xi: np.ndarray,
    **kw: Any,
) -> PeriodicBatch:
    omega = 2.0 * np.pi * p["V"] / lam
    return solve_periodic_batch(obj, p, omega, A, eta, xi, **kw)


def _raise_failures(batch: PeriodicBatch, obj: Any, where: str) -> None:
    bad = np.flatnonzero(~batch.converged)
    if bad.size:
        first = bad[0]
        raise NoPeriodicResponseError(
            f"no periodic response of tyre model {getattr(obj, 'name', obj)!r} found for "
            f"{bad.size} of {batch.converged.size} inputs{where}; first failure "
            f"(omega = {batch.omega[first]:.6g} rad/s): {batch.message[first]}"
        )


def periodic_response(
    model: Any,
    wavelength: float,
    A: float,
    eta: float,
    xi: float,
    params: Mapping[str, float] | None = None,
    *,
    n_points: int = 15,
    **solver: Any,
) -> PeriodicResponse:
    """Steady periodic response of a tyre to the wheel motion of eq. 3.6.

    Solved directly by Fourier collocation over one period (no transient is
    simulated); see :mod:`shimmylib.periodic.fourier`.

    Parameters
    ----------
    model : str or TyreOnlyModel
        See :func:`resolve_model`.
    wavelength, A, eta, xi : float
        Path wavelength (m), yaw amplitude (rad), amplitude ratio (m/rad),
        phase lead of the lateral motion (rad).
    params : mapping, optional
        Parameter overrides (``V`` sets the speed).
    n_points : int
        Initial number of collocation points per period (odd); the grid is
        refined until the response is resolved. Ask for many (e.g. 201) to
        get smooth curves for plotting.
    **solver
        Passed to :func:`~shimmylib.periodic.fourier.solve_periodic_batch`.

    Returns
    -------
    PeriodicResponse

    Raises
    ------
    NoPeriodicResponseError
        If the collocation equations have no (resolved) solution.
    """
    lam, A_, eta_, xi_ = (
        np.atleast_1d(v).astype(float) for v in _check_inputs(wavelength, A, eta, xi)
    )
    if lam.size != 1 or A_.size != 1 or eta_.size != 1 or xi_.size != 1:
        raise ValueError("periodic_response takes scalar inputs; use shimmy_energy for arrays")
    obj, p = resolve_model(model, params)
    b = _batch(obj, p, lam, A_, eta_, xi_, n_points=n_points, **solver)
    _raise_failures(b, obj, "")
    W_y, W_z = b.work()
    omega = float(b.omega[0])
    u = b.u[:, 0, :]
    y1 = y2 = None
    if b.x_delayed is not None and hasattr(obj, "contact_line_delayed"):
        y1, y2 = obj.contact_line_delayed(b.x[0], b.x_delayed[0], u, p)
    elif hasattr(obj, "contact_line"):
        cl = obj.contact_line(b.x[0], u, p)
        if cl is not None:
            y1, y2 = cl
    return PeriodicResponse(
        model=str(getattr(obj, "name", type(obj).__name__)),
        wavelength=float(lam[0]),
        A=float(A_[0]),
        eta=float(eta_[0]),
        xi=float(xi_[0]),
        V=float(p["V"]),
        omega=omega,
        period=2.0 * np.pi / omega,
        t=b.theta / omega,
        states=tuple(obj.states),
        x=b.x[0],
        y_w=u[0],
        dy_w=u[1],
        psi=u[3],
        dpsi=u[4],
        Fy=b.Fy[0],
        Mz=b.Mz[0],
        P_y=b.Fy[0] * u[1],
        P_z=b.Mz[0] * u[4],
        W=float(W_y[0] + W_z[0]),
        W_y=float(W_y[0]),
        W_z=float(W_z[0]),
        y1=None if y1 is None else np.asarray(y1, dtype=float),
        y2=None if y2 is None else np.asarray(y2, dtype=float),
        iterations=int(b.iterations[0]),
        resolution=float(b.resolution[0]),
    )


def shimmy_energy(
    model: Any,
    wavelength: npt.ArrayLike,
    A: npt.ArrayLike,
    eta: npt.ArrayLike,
    xi: npt.ArrayLike,
    params: Mapping[str, float] | None = None,
    *,
    method: str = "auto",
    on_failure: str = "raise",
    **solver: Any,
) -> dict[str, np.ndarray]:
    """Shimmy energy (eq. 3.5) of a tyre under the harmonic wheel motion of eq. 3.6.

    Parameters
    ----------
    model : str or TyreOnlyModel
        A string model of chapter 2 (``"segel"``, ``"von_schlippe"``,
        ``"kluiters"``, ``"straight_tangent"``), a nonlinear model name
        (``"m"``, ``"mc"``, ``"mct"``, ``"mctr"``), or any object implementing
        :class:`shimmylib.tyres.protocol.TyreOnlyModel`.
    wavelength : array_like
        Path wavelength ``lambda = 2 pi V/omega`` (m), > 0.
    A : array_like
        Yaw amplitude (rad), >= 0.
    eta : array_like
        Amplitude ratio (m/rad), >= 0: lateral amplitude ``A eta``.
    xi : array_like
        Phase lead of the lateral motion over the yaw motion (rad).
    params : mapping, optional
        Parameters (SI); for a model object they override its ``params``.
        The speed ``V`` matters only for models that are not purely path
        dependent (the string models are).
    method : {"auto", "analytic", "periodic"}, keyword-only
        ``"analytic"``: transfer functions (linear string models only);
        ``"periodic"``: Fourier collocation of the forced periodic response.
        ``"auto"`` is analytic for string model names, periodic otherwise.
    on_failure : {"raise", "nan"}, keyword-only
        What to do where no periodic response is found.
    **solver
        Options of :func:`~shimmylib.periodic.fourier.solve_periodic_batch`
        (``n_points``, ``tol``, ...).

    Returns
    -------
    dict
        ``"W"``, ``"W_y"``, ``"W_z"`` (J) with the broadcast shape of the
        inputs. The analytic route adds ``"W11", "W12", "W21", "W22"``, and for
        Von Schlippe and Kluiters ``"W_y_contact"``, ``"W_z_contact"`` (work
        done on the contact-line motion instead of the wheel-centre motion).

    Raises
    ------
    ValueError
        Unknown model name (the message lists the valid ones), non-positive
        wavelength, negative amplitude or amplitude ratio.
    NoPeriodicResponseError
        No periodic response (``on_failure="raise"``).

    Examples
    --------
    >>> import numpy as np, shimmylib
    >>> a = 0.05
    >>> r = shimmylib.shimmy_energy("von_schlippe", 40 * a, np.radians(1), 1.5 * a,
    ...                             np.radians(150))
    >>> round(float(r["W"]), 3)
    2.077
    """
    if method not in ("auto", "analytic", "periodic"):
        raise ValueError(f"unknown method {method!r}; use 'auto', 'analytic' or 'periodic'")
    if on_failure not in ("raise", "nan"):
        raise ValueError(f"on_failure must be 'raise' or 'nan', got {on_failure!r}")
    if isinstance(model, str):
        _check_name(model)
    lam, A_, eta_, xi_ = _check_inputs(wavelength, A, eta, xi)
    is_string = isinstance(model, str) and model in STRING_MODELS
    if method == "analytic" and not is_string:
        raise ValueError(
            f"the analytic route needs a linear string model ({', '.join(STRING_MODELS)}), "
            f"got {model!r}"
        )
    if method == "analytic" or (method == "auto" and is_string):
        if solver:
            raise TypeError(f"unexpected options for the analytic route: {sorted(solver)}")
        return energy_components(model, lam, A_, eta_, xi_, params)
    obj, p = resolve_model(model, params)
    shape = np.broadcast_shapes(lam.shape, A_.shape, eta_.shape, xi_.shape)
    flat = [np.broadcast_to(v, shape).reshape(-1) for v in (lam, A_, eta_, xi_)]
    b = _batch(obj, p, *flat, **solver)
    if on_failure == "raise":
        _raise_failures(b, obj, "")
    W_y, W_z = b.work()
    W_y = np.where(b.converged, W_y, np.nan).reshape(shape)
    W_z = np.where(b.converged, W_z, np.nan).reshape(shape)
    return {"W": W_y + W_z, "W_y": W_y, "W_z": W_z}


# ----------------------------------------------------------------------------
# The plain check: simulate until the response repeats itself
# ----------------------------------------------------------------------------
def energy_by_simulation(
    model: Any,
    wavelength: float,
    A: float,
    eta: float,
    xi: float,
    params: Mapping[str, float] | None = None,
    *,
    max_periods: int = 400,
    rtol: float = 1e-11,
    atol: float = 1e-14,
    steady_tol: float = 1e-9,
    points_per_period: int = 2001,
    integrator: str = "LSODA",
) -> dict[str, float]:
    """Shimmy energy from a plain simulation run to the periodic steady state.

    The tyre starts undeformed at ``t = 0`` and is simulated period by period
    (:func:`scipy.integrate.solve_ivp`, DOP853; the Von Schlippe tyre with
    :func:`~shimmylib.tyres.string.simulate_von_schlippe` and its exact
    delay) until the energy of two successive periods agrees to
    ``steady_tol`` (relative). Slow; it checks :func:`periodic_response`.

    Parameters
    ----------
    model : str or TyreOnlyModel
        See :func:`resolve_model`.
    wavelength, A, eta, xi : float
        The input, as in :func:`shimmy_energy`.
    params : mapping, optional
        Parameter overrides.
    max_periods : int
        Give up (NoPeriodicResponseError) after this many periods.
    rtol, atol : float
        Integration tolerances.
    steady_tol : float
        Relative change of the energy between periods that counts as steady.
    points_per_period : int
        Samples per period for the power integral (Simpson's rule).
    integrator : str
        :func:`scipy.integrate.solve_ivp` method; ``"Radau"`` for stiff tyres
        (Kluiters has time constants ``a/V``).

    Returns
    -------
    dict
        ``"W", "W_y", "W_z"`` (J) of the last period and ``"periods"``.
    """
    from scipy.integrate import simpson, solve_ivp

    lam, A_, eta_, xi_ = (float(v) for v in _check_inputs(wavelength, A, eta, xi))
    obj, p = resolve_model(model, params)
    omega = 2.0 * np.pi * p["V"] / lam
    T = 2.0 * np.pi / omega
    n = len(obj.states)
    Y = A_ * eta_

    def u_of(t):
        t = np.asarray(t, dtype=float)
        s, c = np.sin(omega * t + xi_), np.cos(omega * t + xi_)
        sp, cp = np.sin(omega * t), np.cos(omega * t)
        return np.stack(
            [Y * s, Y * omega * c, -Y * omega**2 * s, A_ * sp, A_ * omega * cp, -A_ * omega**2 * sp]
        )

    def energies(t, Fy, Mz):
        u = u_of(t)
        return simpson(Fy * u[1], x=t), simpson(Mz * u[4], x=t)

    delayed = hasattr(obj, "forces_delayed")
    chunk = 10
    previous = None
    periods = 0
    x0 = np.zeros(n)
    while periods < max_periods:
        periods += chunk
        if delayed:
            from ..tyres.string import simulate_von_schlippe

            if getattr(obj, "name", "") != "von_schlippe":
                raise TypeError(
                    "plain simulation of delayed models is implemented for Von Schlippe only"
                )
            t = np.linspace((periods - 2) * T, periods * T, 2 * points_per_period - 1)
            r = simulate_von_schlippe(
                lambda tt: Y * np.sin(omega * tt + xi_),
                lambda tt: A_ * np.sin(omega * tt),
                t,
                p["V"],
                p,
                rtol=rtol,
                atol=atol,
            )
            Fy, Mz = r.Fy, r.Mz
        else:
            sol = solve_ivp(
                lambda tt, x: obj.rhs(x, u_of(tt), p),
                ((periods - chunk) * T, periods * T),
                x0,
                method=integrator,
                rtol=rtol,
                atol=atol,
                dense_output=True,
            )
            if not sol.success:
                raise NoPeriodicResponseError(f"simulation failed: {sol.message}")
            x0 = sol.y[:, -1]
            t = np.linspace((periods - 2) * T, periods * T, 2 * points_per_period - 1)
            X = sol.sol(t)
            Fy, Mz = obj.forces(X, u_of(t), p)
        k = points_per_period - 1
        e_prev = energies(t[: k + 1], Fy[: k + 1], Mz[: k + 1])
        e_last = energies(t[k:], Fy[k:], Mz[k:])
        W_prev, W_last = sum(e_prev), sum(e_last)
        scale = max(abs(e_last[0]) + abs(e_last[1]), 1e-300)
        if not np.all(np.isfinite([W_prev, W_last])):
            raise NoPeriodicResponseError("the simulated response is not finite")
        if abs(W_last - W_prev) <= steady_tol * scale and previous is not None:
            if abs(W_last - previous) <= steady_tol * scale:
                return {"W": W_last, "W_y": e_last[0], "W_z": e_last[1], "periods": periods}
        previous = W_last
    raise NoPeriodicResponseError(
        f"the simulated response did not become periodic within {max_periods} periods"
    )


# ----------------------------------------------------------------------------
# Zero-energy boundaries along rays of the polar plane
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class ZeroEnergyBoundary:
    """Zero-energy boundary in the polar plane ``(eta, xi)``.

    Attributes
    ----------
    model : str
    wavelength, A : float
        Path wavelength (m) and yaw amplitude (rad).
    xi : numpy.ndarray
        ``(n_xi,)`` ray angles (rad).
    eta : numpy.ndarray
        ``(n_xi, k)`` amplitude ratios of zero energy on each ray (m/rad),
        sorted, ``nan``-padded (``k`` the most crossings found on one ray).
    eta_max : float
        Outer end of the rays searched (m/rad).
    W_origin : float
        Energy of the pure yaw motion (``eta = 0``), J.
    evaluations : int
        Periodic solves (0 for the analytic route).
    failures : int
        Points of the ray search without a periodic response.
    solver : str
        "analytic", "radau" or "fourier".
    n_steps : int
        Radau steps per period (0 otherwise).
    W_error : float
        Change of ``W`` (J) when the Radau steps are doubled: the accuracy of
        ``W`` on the boundary (0 otherwise).
    """

    model: str
    wavelength: float
    A: float
    xi: np.ndarray
    eta: np.ndarray
    eta_max: float
    W_origin: float
    evaluations: int
    failures: int = 0
    solver: str = "analytic"
    n_steps: int = 0
    W_error: float = 0.0

    def curves(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Closed curves ``(xi, eta)`` for a polar plot, one per connected branch.

        Each ray contributes its inner and outer crossings; a circle not
        containing the origin is drawn as inner arc forward and outer arc
        backward, a circle around the origin as one closed outer curve.
        """
        eta = self.eta
        if eta.shape[1] == 0:
            return []
        xi = self.xi
        out = []
        n_roots = np.sum(np.isfinite(eta), axis=1)
        if np.all(n_roots == 1):
            e = eta[:, 0]
            return [(np.append(xi, xi[0] + 2 * np.pi), np.append(e, e[0]))]
        # split into runs of rays with roots
        has = n_roots > 0
        if not has.any():
            return []
        start = int(np.argmin(has)) if not has.all() else 0
        order = np.roll(np.arange(xi.size), -start)
        runs, cur = [], []
        for i in order:
            if has[i]:
                cur.append(i)
            elif cur:
                runs.append(cur)
                cur = []
        if cur:
            runs.append(cur)
        for run in runs:
            idx = np.array(run)
            inner = np.nanmin(eta[idx], axis=1)
            outer = np.nanmax(eta[idx], axis=1)
            xs = np.unwrap(xi[idx])
            ring_xi = np.concatenate([xs, xs[::-1], xs[:1]])
            ring_eta = np.concatenate([inner, outer[::-1], inner[:1]])
            out.append((ring_xi, ring_eta))
        return out

    def area(self) -> float:
        """Area of the positive-energy region in the ``(eta cos xi, eta sin xi)`` plane.

        The polygon of :meth:`curves` (shoelace formula), in (m/rad)^2: a
        measure of how many motions feed energy (converges with the ray count;
        a region cut off by ``eta_max`` counts up to ``eta_max``).
        """
        total = 0.0
        for xi, eta in self.curves():
            x, y = eta * np.cos(xi), eta * np.sin(xi)
            total += 0.5 * abs(float(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1])))
        return total


def _analytic_boundary(model, wavelength, A, xi, eta_max, params) -> ZeroEnergyBoundary:
    lo, hi = zero_energy_eta(model, wavelength, xi, params)
    eta = np.stack([lo, hi], axis=1)
    eta = np.where(eta <= eta_max, eta, np.nan)
    eta = np.sort(eta, axis=1)
    same = np.isclose(eta[:, 0], eta[:, 1], rtol=0, atol=0)
    eta[same, 1] = np.nan
    W0 = float(shimmy_energy(model, wavelength, A, 0.0, 0.0, params)["W"])
    return ZeroEnergyBoundary(model, float(wavelength), float(A), xi, eta, eta_max, W0, 0)


def _fourier_engine(obj, p, omega, A_, kw):
    """``solve(eta, xi, warm)`` by Fourier collocation (any model, delays included)."""
    kw = dict(kw)
    kw.setdefault("resolution_tol", 1e-7)
    n_work = int(kw.pop("n_points", 15)) | 1
    # warm starts are kept on the largest grid, so that all have one shape
    n_store = int(kw.setdefault("max_points", 511)) | 1

    def solve(eta_v, xi_v, x0):
        # the grid only grows: every solve starts on the finest grid needed so far
        nonlocal n_work
        if x0 is not None:
            x0 = fourier_interpolate(x0, n_work)
        b = solve_periodic_batch(
            obj, p, np.full(eta_v.size, omega), np.full(eta_v.size, A_), eta_v, xi_v,
            x0=x0, n_points=n_work, **kw,
        )  # fmt: skip
        Wy, Wz = b.work()
        n_work = max(n_work, b.n_points)
        return np.where(b.converged, Wy + Wz, np.nan), fourier_interpolate(b.x, n_store)

    return solve


def _radau_engine(obj, p, omega, A_, eta_max, n_steps, w_rtol, max_steps, kw):
    """``solve(eta, xi, warm)`` by Radau IIA collocation, with the step count chosen here.

    The step count doubles from ``n_steps`` until ``W`` at the origin and at
    ``eta_max/2`` on four rays changes by less than ``w_rtol`` of the largest
    ``|W|`` between ``N`` and ``2N`` steps. Returns the solver, ``N`` and the
    measured change (J).
    """
    xi_c = np.array([0.0, 0.0, 0.5, 1.0, 1.5]) * np.pi
    eta_c = np.array([0.0, 0.5, 0.5, 0.5, 0.5]) * eta_max

    def at(N):
        return solve_periodic_radau(obj, p, omega, A_, eta_c, xi_c, n_steps=N, **kw).W

    # judged on the points that converge on both grids; the origin must
    N = int(n_steps)
    W1 = at(N)
    while True:
        W2 = at(2 * N)
        both = np.isfinite(W1) & np.isfinite(W2)
        ok = bool(both[0])
        err = float(np.max(np.abs(W2 - W1)[both])) if ok else np.inf
        scale = float(np.max(np.abs(W2[both]))) if ok else np.inf
        if ok and err <= w_rtol * scale:
            break
        if 2 * N > max_steps:
            raise NoPeriodicResponseError(
                f"the periodic response of {getattr(obj, 'name', obj)!r} is not resolved by "
                f"{2 * N} Radau steps per period (change of W between {N} and {2 * N} steps: "
                f"{err:.3g} J of {scale:.3g} J); raise max_steps or w_rtol"
            )
        N, W1 = 2 * N, W2

    return _radau_solver(obj, p, omega, A_, N, kw), N, err


def _radau_solver(obj, p, omega, A_, N, kw):
    def solve(eta_v, xi_v, X0):
        r = solve_periodic_radau(obj, p, omega, A_, eta_v, xi_v, n_steps=N, X0=X0, **kw)
        return r.W, r.X

    return solve


def _radau_tangent(obj, p, omega, A_):
    def tangent(eta_v, xi_v, X):
        return eta_tangent(obj, p, omega, A_, eta_v, xi_v, X)

    return tangent


def _check_roots(obj, p, omega, A_, xi, rr, N, kw) -> tuple[float, float]:
    """``(max |W| at the roots on 2N steps, max |W| sampled)``; inf if a check fails."""
    scale = max(
        (float(np.nanmax(np.abs(w))) for _, w in rr.samples if np.any(np.isfinite(w))),
        default=abs(rr.W_origin),
    )
    ray, eta, X = rr.roots
    good = np.isfinite(eta)
    if not good.any():
        return 0.0, scale
    r = solve_periodic_radau(
        obj, p, omega, A_, eta[good], xi[ray[good]], n_steps=2 * N,
        X0=refine_steps(X[good]), **kw,
    )  # fmt: skip
    W = r.W
    return (float(np.max(np.abs(W))) if np.all(np.isfinite(W)) else np.inf), scale


def zero_energy_boundary(
    model: Any,
    wavelength: float,
    A: float,
    xi: npt.ArrayLike | None = None,
    params: Mapping[str, float] | None = None,
    *,
    eta_max: float = 1.0,
    n_eta: int = 6,
    method: str = "auto",
    solver: str = "auto",
    xtol: float = 1e-7,
    n_steps: int = 8,
    w_rtol: float = 1e-4,
    max_steps: int = 2048,
    **options: Any,
) -> ZeroEnergyBoundary:
    """Zero-energy boundary ``W(eta, xi) = 0`` at yaw amplitude ``A``.

    Linear string models use eq. 3.10 (``method="analytic"``, exact, the
    boundary does not depend on ``A``). Any other model (or
    ``method="rays"``) is searched along rays ``xi = const``
    (:func:`shimmylib.energy.rays.ray_roots`): ``W`` is sampled on
    ``n_eta`` points ``0 < eta <= eta_max`` for all rays at once, each solve
    warm-started from its neighbour on the ray, and every sign change is
    refined by regula falsi (Illinois), again for all brackets at once.

    The periodic responses come from Radau IIA collocation
    (:func:`~shimmylib.periodic.radau.solve_periodic_radau`, exact
    Jacobians, cost linear in the steps per period) or, for models with a
    delayed output, from Fourier collocation. With Radau the step count is
    doubled from ``n_steps`` until ``W`` changes by less than ``w_rtol`` of
    its size between ``N`` and ``2N`` steps; that change is reported as
    ``W_error`` and is also the tolerance on ``W`` at a root. Afterwards
    ``W`` is recomputed at every root on twice the steps; if it does not
    vanish there to ``w_rtol`` of the largest ``|W|`` sampled, the steps are
    doubled and the search repeated (a warning says when ``max_steps`` stops
    this). ``W_error`` is the larger of the two measured changes.

    Parameters
    ----------
    model : str or TyreOnlyModel
        See :func:`resolve_model`.
    wavelength : float
        Path wavelength (m).
    A : float
        Yaw amplitude (rad), > 0.
    xi : array_like, optional
        Ray angles (rad); default 72 rays over the full circle.
    params : mapping, optional
        Parameter overrides.
    eta_max : float
        Outer end of the rays (m/rad).
    n_eta : int
        Sample points per ray before refinement.
    method : {"auto", "analytic", "rays"}
    solver : {"auto", "radau", "fourier"}
        Periodic solver of the ray search; "auto" takes Radau unless the
        model has delayed outputs.
    xtol : float
        Absolute tolerance on ``eta`` relative to ``eta_max``.
    n_steps, w_rtol, max_steps : int, float, int
        Radau: first step count, accepted relative change of ``W`` on
        doubling, and the largest step count tried.
    **options
        Options of the periodic solver (Radau: ``tol`` defaults to
        ``min(1e-6, w_rtol / 100)``).

    Returns
    -------
    ZeroEnergyBoundary

    Raises
    ------
    NoPeriodicResponseError
        No periodic response to pure yaw, or (Radau) not resolved within
        ``max_steps``.
    """
    if method not in ("auto", "analytic", "rays"):
        raise ValueError(f"unknown method {method!r}; use 'auto', 'analytic' or 'rays'")
    if solver not in ("auto", "radau", "fourier"):
        raise ValueError(f"unknown solver {solver!r}; use 'auto', 'radau' or 'fourier'")
    lam, A_, _, _ = (float(v) for v in _check_inputs(wavelength, A, 0.0, 0.0))
    if not A_ > 0:
        raise ValueError("the yaw amplitude A must be positive for a zero-energy boundary")
    if not (math.isfinite(eta_max) and eta_max > 0):
        raise ValueError(f"eta_max must be positive, got {eta_max!r}")
    if int(n_eta) < 2:
        raise ValueError(f"n_eta must be at least 2, got {n_eta!r}")
    xi_ = (
        np.linspace(0.0, 2.0 * np.pi, 72, endpoint=False)
        if xi is None
        else np.atleast_1d(_as_float_array("xi", xi))
    )
    is_string = isinstance(model, str) and model in STRING_MODELS
    if isinstance(model, str):
        _check_name(model)
    if method == "analytic" or (method == "auto" and is_string):
        if not is_string:
            raise ValueError(f"the analytic boundary needs a linear string model, got {model!r}")
        return _analytic_boundary(model, lam, A_, xi_, eta_max, params)
    obj, p = resolve_model(model, params)
    name = str(getattr(obj, "name", type(obj).__name__))
    omega = 2.0 * np.pi * p["V"] / lam
    delayed = getattr(obj, "forces_delayed", None) is not None
    if solver == "radau" and delayed:
        raise ValueError(f"model {name!r} has a delayed output; use solver='fourier'")
    use_radau = solver == "radau" or (solver == "auto" and not delayed)
    W_err, N = 0.0, 0
    search = dict(n_eta=int(n_eta), xtol=xtol)
    try:
        if not use_radau:
            solve = _fourier_engine(obj, p, omega, A_, options)
            rr = ray_roots(solve, xi_, float(eta_max), **search)
        else:
            # Newton to a small fraction of the accuracy asked of W (not to rounding)
            options = {"tol": min(1e-6, 1e-2 * w_rtol), **options}
            solve, N, W_err = _radau_engine(
                obj, p, omega, A_, eta_max, n_steps, w_rtol, max_steps, options
            )
            while True:
                rr = ray_roots(
                    solve, xi_, float(eta_max), wtol=W_err,
                    tangent=_radau_tangent(obj, p, omega, A_), **search,
                )  # fmt: skip
                # a posteriori: W at the roots on twice the steps must vanish to
                # w_rtol of the largest |W| sampled (the steps were chosen on a
                # few test points only, which may miss a hard part of the plane)
                check, scale = _check_roots(obj, p, omega, A_, xi_, rr, N, options)
                if check <= w_rtol * scale or 4 * N > max_steps:
                    break
                N *= 2
                solve = _radau_solver(obj, p, omega, A_, N, options)
            W_err = max(W_err, check)
            if check > w_rtol * scale:
                warnings.warn(
                    f"zero_energy_boundary({name!r}): W at the roots changes by {check:.3g} J "
                    f"(of {scale:.3g} J) on doubling the steps from {N}; the boundary is "
                    "not resolved to w_rtol",
                    RuntimeWarning,
                    stacklevel=2,
                )
    except RuntimeError as exc:
        if isinstance(exc, NoPeriodicResponseError):
            raise
        raise NoPeriodicResponseError(f"{name!r}: {exc}") from None
    if rr.failures:
        warnings.warn(
            f"zero_energy_boundary({name!r}, wavelength={lam:.4g} m, A={A_:.4g} rad): no "
            f"periodic response at {rr.failures} of {rr.evaluations} points; rays through "
            "them may miss crossings",
            RuntimeWarning,
            stacklevel=2,
        )
    return ZeroEnergyBoundary(
        name, lam, A_, xi_, rr.eta, float(eta_max), rr.W_origin, rr.evaluations,
        failures=rr.failures, solver="radau" if use_radau else "fourier", n_steps=N,
        W_error=W_err,
    )  # fmt: skip


# ----------------------------------------------------------------------------
# Contact-line geometry of the Von Schlippe tyre (Figs 3.4-3.5)
# ----------------------------------------------------------------------------
def contact_line_snapshot(
    wavelength: float,
    lateral: float,
    yaw: float,
    xi: float,
    x_over_lambda: float,
    params: Mapping[str, float] | None = None,
    history: float | None = None,
) -> dict[str, np.ndarray | float]:
    """The Von Schlippe contact line and the path of its leading point at one instant.

    In the steady harmonic response the leading contact point follows
    ``(sigma/V) dy1/dt + y1 = y_w + (sigma + a) psi`` (eq. 2.12); the road
    keeps the path it has drawn, and the aft point lies on that path ``2a``
    behind the leading point (eq. 2.17). The input is
    ``y_w = lateral sin(omega t + xi)``, ``psi = yaw sin(omega t)``, so that a
    pure lateral motion (``yaw = 0``) can be drawn too.

    Parameters
    ----------
    wavelength : float
        Path wavelength (m).
    lateral, yaw : float
        Amplitudes of the lateral (m) and yaw (rad) motion, >= 0.
    xi : float
        Phase lead of the lateral motion (rad).
    x_over_lambda : float
        The instant, as travelled distance over the wavelength.
    params : mapping, optional
        String parameters; default :func:`shimmylib.load_parameters`.
    history : float, optional
        Length of the drawn path behind the leading point (m); default ``4a``.

    Returns
    -------
    dict
        ``"x"`` (m, path positions relative to the wheel centre, leading point
        at ``+a``), ``"y"`` (path, m), ``"y1"``, ``"y2"`` (leading and aft
        point, m), ``"y_w"`` (m), ``"psi"`` (rad), ``"Fy"`` (N), ``"Mz"`` (N m).
    """
    _check_inputs(wavelength, yaw, lateral, xi)
    st = StringTyre.from_params(_string_params(params))
    a, s = st.a, st.sigma
    p = 2j * np.pi / wavelength
    Y = lateral * np.exp(1j * xi)
    Y1 = (Y + (s + a) * yaw) / (s * p + 1.0)
    k = 2.0 * np.pi / wavelength
    X = x_over_lambda * wavelength  # wheel-centre position on the road
    L = 4.0 * a if history is None else float(history)
    x_rel = np.linspace(a - L, a, 200)
    # the road point at X + x_rel was passed by the leading point when the wheel
    # centre was at X + x_rel - a
    path = np.imag(Y1 * np.exp(1j * k * (X + x_rel - a)))
    y1 = float(np.imag(Y1 * np.exp(1j * k * X)))
    y2 = float(np.imag(Y1 * np.exp(1j * k * (X - 2 * a))))
    y_w = float(np.imag(Y * np.exp(1j * k * X)))
    psi = float(yaw * np.sin(k * X))
    return {
        "x": x_rel,
        "y": path,
        "y1": y1,
        "y2": y2,
        "y_w": y_w,
        "psi": psi,
        "Fy": st.c_v * (0.5 * (y1 + y2) - y_w),
        "Mz": st.c_beta * ((y1 - y2) / (2 * a) - psi),
    }
