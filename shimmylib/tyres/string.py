"""Stretched-string tyre models of S. Ran (2016), Sec. 2.3.

Four linear models of the lateral tyre behaviour, all built on the same
stretched string (half contact length ``a``, relaxation length ``sigma``,
lateral carcass stiffness per unit length ``c_c``):

``"segel"``
    the exact string (eq. 2.14),
``"von_schlippe"``
    the contact line as a straight line between the leading and the aft
    contact point, with the exact travel delay ``2a/V`` (eqs. 2.17-2.20),
``"kluiters"``
    Von Schlippe with the delay replaced by a second-order Pade filter
    (eqs. 2.21-2.22),
``"straight_tangent"``
    the contact line along the string slope at the leading point
    (eqs. 2.23-2.26).

Transfer functions are functions of ``p = s/V`` (1/m) only: the models are
path dependent. The sign conventions are those of Sec. 2.2.2: side slip
``alpha = psi - (dy_w/dt)/V``, turn slip ``phi = -(dpsi/dt)/V``; inputs
``y`` (lateral position of the wheel centre, m) and ``psi`` (yaw angle, rad)
follow eq. 2.16.

Numerics. The printed transfer functions contain ``(1 - exp(-2ap))/p`` and
similar quotients that cancel catastrophically for small ``|p|``. Here every
transfer function is rewritten (by hand, checked against the printed forms in
the tests) in terms of the entire functions

    g_k(p) = phi_k(-2 a p),   phi_k(x) = (e^x - sum_{j<k} x^j/j!) / x^k,

which are evaluated by their power series near zero. The results are accurate
down to and including ``p = 0``.

Public API
----------
:func:`string_transfer`, :class:`StringTyre`, :func:`steady_state_stiffnesses`,
:func:`tyre_state_space`, :func:`simulate_von_schlippe`, :data:`MODELS`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .registry import STRING_MODELS

__all__ = [
    "INPUTS",
    "MODELS",
    "OUTPUTS",
    "StateSpace",
    "Stiffnesses",
    "StringTyre",
    "VonSchlippeResult",
    "a_over_lambda_to_s_over_V",
    "simulate_von_schlippe",
    "steady_state_stiffnesses",
    "string_transfer",
    "tyre_state_space",
]

#: valid tyre model names (from the one registry, :mod:`shimmylib.tyres.registry`)
MODELS: tuple[str, ...] = STRING_MODELS
#: valid outputs
OUTPUTS: tuple[str, ...] = ("Fy", "Mz")
#: valid inputs: side slip (rad), turn slip (rad/m), lateral position (m), yaw angle (rad)
INPUTS: tuple[str, ...] = ("alpha", "phi", "y", "psi")


# ----------------------------------------------------------------------------
# Parameters
# ----------------------------------------------------------------------------
def _positive(name: str, value: float, what: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} {name} = {value!r} is not a number") from None
    if not math.isfinite(value) or not value > 0:
        raise ValueError(f"{what} {name} = {value!r} must be positive and finite")
    return value


def _check_velocity(V: float) -> float:
    return _positive("V", V, "the forward velocity")


def _check_model(model: str, allowed: tuple[str, ...] = MODELS) -> str:
    if model not in allowed:
        raise ValueError(
            f"unknown tyre model {model!r}; valid models are {', '.join(map(repr, allowed))}"
        )
    return model


@dataclass(frozen=True)
class StringTyre:
    """The stretched string: geometry and stiffness, SI units.

    Parameters
    ----------
    a : float
        Half of the contact length (m), > 0.
    sigma : float
        Relaxation length of the string (m), > 0.
    c_c : float
        Lateral carcass stiffness per unit length (N/m^2), > 0.
    """

    a: float
    sigma: float
    c_c: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "a", _positive("a", self.a, "the half contact length"))
        object.__setattr__(self, "sigma", _positive("sigma", self.sigma, "the relaxation length"))
        object.__setattr__(self, "c_c", _positive("c_c", self.c_c, "the carcass stiffness"))

    @classmethod
    def from_params(cls, params: Mapping[str, float] | StringTyre | None = None) -> StringTyre:
        """Build from a parameter mapping (``a``, ``sigma_string``, ``c_c``).

        ``None`` means the thesis values (Table II.2). A mapping may give the
        relaxation length as ``sigma_string`` or ``sigma``.
        """
        if isinstance(params, StringTyre):
            return params
        if params is None:
            from ..parameters import load_parameters

            params = load_parameters()
        try:
            sigma = params["sigma_string"] if "sigma_string" in params else params["sigma"]
            return cls(a=params["a"], sigma=sigma, c_c=params["c_c"])
        except KeyError as exc:
            raise KeyError(
                f"string tyre parameters need 'a', 'sigma_string' (or 'sigma') and 'c_c'; "
                f"missing {exc}"
            ) from None

    # eq. 2.15 (with the factor a of C_Ma that the text extraction drops)
    @property
    def C_Fa(self) -> float:
        """Cornering stiffness ``2 c_c (sigma + a)^2`` (N/rad), eq. 2.15."""
        return 2.0 * self.c_c * (self.sigma + self.a) ** 2

    @property
    def C_Ma(self) -> float:
        """Aligning stiffness ``-2 c_c a (sigma (sigma + a) + a^2/3)`` (N m/rad), eq. 2.15."""
        a, s = self.a, self.sigma
        return -2.0 * self.c_c * a * (s * (s + a) + a * a / 3.0)

    @property
    def t_p(self) -> float:
        """Pneumatic trail ``-C_Ma/C_Fa`` (m), eq. 2.8."""
        return -self.C_Ma / self.C_Fa

    @property
    def c_v(self) -> float:
        """Lateral contact-line stiffness of Von Schlippe ``2 c_c (sigma + a)`` (N/m), eq. 2.19."""
        return 2.0 * self.c_c * (self.sigma + self.a)

    @property
    def c_beta(self) -> float:
        """Yaw contact-line stiffness of Von Schlippe ``-C_Ma`` (N m/rad), eq. 2.19."""
        return -self.C_Ma


@dataclass(frozen=True)
class Stiffnesses:
    """Steady-state (p -> 0) stiffnesses of one string model.

    Attributes
    ----------
    C_Fa, C_Ma : float
        Side slip stiffnesses of force (N/rad) and moment (N m/rad).
    t_p : float
        Pneumatic trail (m).
    C_Fphi, C_Mphi : float
        Turn slip stiffnesses of force (N m/rad) and moment (N m^2/rad).
    """

    C_Fa: float
    C_Ma: float
    t_p: float
    C_Fphi: float
    C_Mphi: float


def steady_state_stiffnesses(
    model: str = "segel", params: Mapping[str, float] | StringTyre | None = None
) -> Stiffnesses:
    """Steady-state stiffnesses of a string model, from the string parameters.

    The side slip stiffnesses are the same for all four models (eq. 2.15);
    the turn slip stiffnesses differ, because each model approximates the
    contact line differently:

    * ``"segel"``: ``C_Fphi = 2 c_c a (sigma^2 + a sigma + a^2/3)``, ``C_Mphi = 0``;
    * ``"von_schlippe"``, ``"kluiters"``: ``C_Fphi = 2 c_c a sigma (sigma + a)``,
      ``C_Mphi = 0``;
    * ``"straight_tangent"``: ``C_Fphi = a C_Fa``, ``C_Mphi = a C_Ma``.

    Parameters
    ----------
    model : str
        One of :data:`MODELS`.
    params : mapping or StringTyre, optional
        String parameters; default the thesis values (Table II.2).

    Returns
    -------
    Stiffnesses
    """
    _check_model(model)
    st = StringTyre.from_params(params)
    a, s, cc = st.a, st.sigma, st.c_c
    if model == "segel":
        C_Fphi, C_Mphi = 2.0 * cc * a * (s * s + a * s + a * a / 3.0), 0.0
    elif model in ("von_schlippe", "kluiters"):
        C_Fphi, C_Mphi = 2.0 * cc * a * s * (s + a), 0.0
    else:
        C_Fphi, C_Mphi = a * st.C_Fa, a * st.C_Ma
    return Stiffnesses(st.C_Fa, st.C_Ma, st.t_p, C_Fphi, C_Mphi)


# ----------------------------------------------------------------------------
# Transfer functions
# ----------------------------------------------------------------------------
_NSERIES = 32
_FACT = np.array([math.factorial(j) for j in range(_NSERIES + 8)], dtype=float)


def _phi_k(k: int, x: np.ndarray) -> np.ndarray:
    """phi_k(x) = (e^x - sum_{j<k} x^j/j!)/x^k, accurate for all x (complex)."""
    x = np.asarray(x, dtype=complex)
    out = np.empty_like(x)
    small = np.abs(x) < 1.0
    xs = x[small]
    # series sum_j x^j/(j+k)!, Horner
    acc = np.zeros_like(xs)
    for j in range(_NSERIES, -1, -1):
        acc = acc * xs + 1.0 / _FACT[j + k]
    out[small] = acc
    xl = x[~small]
    poly = np.zeros_like(xl)
    for j in range(k):
        poly = poly + xl**j / _FACT[j]
    with np.errstate(over="ignore", invalid="ignore"):
        out[~small] = (np.exp(xl) - poly) / xl**k
    return out


def _g_exact(a: float, p: np.ndarray, kmax: int) -> list[np.ndarray]:
    """[g_1, ..., g_kmax] for the exact delay E = exp(-2 a p)."""
    x = -2.0 * a * p
    return [_phi_k(k, x) for k in range(1, kmax + 1)]


def _g_pade(a: float, p: np.ndarray) -> list[np.ndarray]:
    """[g_1, g_2, g_3] for the (2,2) Pade approximation of exp(-2 a p), eq. 2.21.

    With ``D = 1 + a p + (a p)^2/3``: ``g1 = 1/D``, ``g2 = (1 + a p/3)/(2 D)``,
    ``g3 = (2 + a p)/(12 D)``.
    """
    ap = a * p
    with np.errstate(divide="ignore", invalid="ignore"):
        D = 1.0 + ap + ap * ap / 3.0
        return [1.0 / D, (1.0 + ap / 3.0) / (2.0 * D), (2.0 + ap) / (12.0 * D)]


def _slip_tf(model: str, st: StringTyre, p: np.ndarray) -> dict[tuple[str, str], np.ndarray]:
    """Transfer functions from alpha and phi to Fy and Mz."""
    a, s, cc = st.a, st.sigma, st.c_c
    C_Fa, C_Ma = st.C_Fa, st.C_Ma
    with np.errstate(divide="ignore", invalid="ignore"):
        lag = 1.0 / (s * p + 1.0)
    if model == "straight_tangent":  # eq. 2.26
        return {
            ("Fy", "alpha"): C_Fa * lag,
            ("Mz", "alpha"): C_Ma * lag,
            ("Fy", "phi"): a * C_Fa * lag,
            ("Mz", "phi"): a * C_Ma * lag,
        }
    if model == "segel":  # eq. 2.14, rewritten with g_k
        g1, g2, g3, g4 = _g_exact(a, p, 4)
        Fa = cc * (2.0 * s * (s + a) + 2.0 * a * s * g1 + 4.0 * a * a * g2) * lag
        Ma = -cc * (2.0 * a * s * (s + a) * g1 + 4.0 * a**3 * (g2 - 2.0 * g3)) * lag
        Fphi = -Ma  # H_Fy,phi = -H_Mz,alpha for the exact string (reciprocity)
        # H_Mz,phi = (sigma + a) H_Mz,alpha + (H_Mz,alpha - C_Ma)/p
        dM = (
            -cc
            * (
                -4.0 * a * a * s * (s + a) * g2
                + 8.0 * a**4 * (2.0 * g4 - g3)
                - s * (2.0 * a * s * (s + a) + 2.0 * a**3 / 3.0)
            )
            * lag
        )
        Mphi = (s + a) * Ma + dM
        return {("Fy", "alpha"): Fa, ("Mz", "alpha"): Ma, ("Fy", "phi"): Fphi, ("Mz", "phi"): Mphi}
    # Von Schlippe (eq. 2.20) and Kluiters (eq. 2.20 with 2.21), rewritten with g_k
    g1, g2, g3 = _g_exact(a, p, 3) if model == "von_schlippe" else _g_pade(a, p)
    Fa = C_Fa * (s + a * g1) / (s + a) * lag
    Ma = C_Ma * g1 * lag
    Fphi = C_Fa * a * ((s + a) * g1 - 2.0 * a * g2) / (s + a) * lag
    Mphi = C_Ma * 2.0 * a * p * (2.0 * a * g3 - (s + a) * g2) * lag
    return {("Fy", "alpha"): Fa, ("Mz", "alpha"): Ma, ("Fy", "phi"): Fphi, ("Mz", "phi"): Mphi}


def string_transfer(
    model: str,
    output: str,
    input: str,  # noqa: A002 - the name is part of the public API
    s_over_V: npt.ArrayLike,
    params: Mapping[str, float] | StringTyre | None = None,
) -> np.ndarray:
    """Transfer function of a stretched-string tyre model.

    Parameters
    ----------
    model : str
        ``"segel"`` (exact, eq. 2.14), ``"von_schlippe"`` (eq. 2.20),
        ``"kluiters"`` (eqs. 2.20-2.21) or ``"straight_tangent"`` (eq. 2.26).
    output : str
        ``"Fy"`` (N) or ``"Mz"`` (N m).
    input : str
        ``"alpha"`` (side slip, rad), ``"phi"`` (turn slip, rad/m), ``"y"``
        (lateral position of the wheel centre, m) or ``"psi"`` (yaw angle,
        rad); the last two through eq. 2.16.
    s_over_V : array_like, complex
        Laplace variable divided by the forward velocity, ``p = s/V`` (1/m).
        For a frequency response use ``p = 2j*pi/lambda`` (path wavelength
        ``lambda``), see :func:`a_over_lambda_to_s_over_V`.
    params : mapping or StringTyre, optional
        String parameters ``a``, ``sigma_string``, ``c_c`` (SI); default the
        thesis values of Table II.2.

    Returns
    -------
    numpy.ndarray
        Complex array of the shape of ``s_over_V``: output per unit input,
        in SI units.

    Raises
    ------
    ValueError
        For an unknown model, output or input name, or a non-positive string
        parameter.

    Examples
    --------
    >>> import numpy as np
    >>> from shimmylib.tyres.string import string_transfer
    >>> round(float(string_transfer("segel", "Fy", "alpha", 0.0).real), 2)  # C_Fa, N/rad
    59520.96
    """
    _check_model(model)
    if output not in OUTPUTS:
        raise ValueError(f"unknown output {output!r}; valid outputs are {OUTPUTS}")
    if input not in INPUTS:
        raise ValueError(f"unknown input {input!r}; valid inputs are {INPUTS}")
    st = StringTyre.from_params(params)
    p = np.asarray(s_over_V, dtype=complex)
    shape = p.shape
    p = p.reshape(-1)
    tf = _slip_tf(model, st, p)
    if input == "alpha":
        h = tf[(output, "alpha")]
    elif input == "phi":
        h = tf[(output, "phi")]
    elif input == "y":  # alpha = -p y
        h = -p * tf[(output, "alpha")]
    else:  # alpha = psi, phi = -p psi
        h = tf[(output, "alpha")] - p * tf[(output, "phi")]
    return h.reshape(shape)


def a_over_lambda_to_s_over_V(
    a_over_lambda: npt.ArrayLike, params: Mapping[str, float] | StringTyre | None = None
) -> np.ndarray:
    """Path frequency ``p = s/V = 2j pi/lambda`` for given ``a/lambda`` (1/m).

    Parameters
    ----------
    a_over_lambda : array_like
        Normalised frequency ``a/lambda`` (the abscissa of Figs. 2.7-2.8).
    params : mapping or StringTyre, optional
        Supplies ``a``; default Table II.2.
    """
    st = StringTyre.from_params(params)
    return 2j * np.pi * np.asarray(a_over_lambda, dtype=float) / st.a


# ----------------------------------------------------------------------------
# State-space forms
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class StateSpace:
    """A linear time-invariant system ``x' = A x + B u``, ``y = C x + D u``.

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
    states, inputs, outputs : tuple of str
        Names of the entries of ``x``, ``u`` and ``y``.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]

    def transfer(self, s: npt.ArrayLike) -> np.ndarray:
        """Transfer matrix ``C (sI - A)^-1 B + D``, shape ``s.shape + (ny, nu)``."""
        s = np.asarray(s, dtype=complex)
        n = self.A.shape[0]
        M = s[..., None, None] * np.eye(n) - self.A
        return (
            self.C @ np.linalg.solve(M, np.broadcast_to(self.B, M.shape[:-1] + (self.B.shape[1],)))
            + self.D
        )


def tyre_state_space(
    model: str, V: float, params: Mapping[str, float] | StringTyre | None = None
) -> StateSpace:
    """State-space form of the Kluiters or straight tangent tyre (time domain).

    The inputs are the motion of the wheel centre ``(y_w, dy_w/dt, psi,
    dpsi/dt)`` so that the tyre can be coupled to a suspension whose state
    holds these; the outputs are ``(Fy, Mz)``.

    * ``"straight_tangent"`` (eq. 2.24): state ``alpha'`` (deformation angle),
      ``sigma dalpha'/dt + V alpha' = V psi - dy_w/dt - a dpsi/dt``,
      ``Fy = C_Fa alpha'``, ``Mz = C_Ma alpha'``.
    * ``"kluiters"`` (eq. 2.22): states ``(q, dq/dt, d2q/dt2)``,
      ``(sigma a^2/(3V^3)) q''' + ((sigma a + a^2/3)/V^2) q'' + ((sigma+a)/V) q' + q
      = y_w + (sigma + a) psi``, ``Fy = C_Fa/(sigma+a) (q + (a/V)^2 q''/3 - y_w)``,
      ``Mz = -C_Ma (q'/V - psi)``.

    Parameters
    ----------
    model : str
        ``"kluiters"`` or ``"straight_tangent"`` (the other two have a delay).
    V : float
        Forward velocity (m/s), > 0.
    params : mapping or StringTyre, optional
        String parameters; default Table II.2.

    Returns
    -------
    StateSpace
    """
    if model in ("segel", "von_schlippe"):
        raise ValueError(
            f"tyre model {model!r} has a pure delay and no finite state-space form; "
            "state-space forms exist for 'kluiters' and 'straight_tangent' "
            "(use simulate_von_schlippe for the Von Schlippe time domain)"
        )
    _check_model(model)
    V = _check_velocity(V)
    st = StringTyre.from_params(params)
    a, s = st.a, st.sigma
    inputs = ("y_w", "dy_w", "psi", "dpsi")
    outputs = ("Fy", "Mz")
    if model == "straight_tangent":
        A = np.array([[-V / s]])
        B = np.array([[0.0, -1.0 / s, V / s, -a / s]])
        C = np.array([[st.C_Fa], [st.C_Ma]])
        D = np.zeros((2, 4))
        return StateSpace(A, B, C, D, ("alpha_p",), inputs, outputs)
    c3 = s * a * a / (3.0 * V**3)
    c2 = (s * a + a * a / 3.0) / V**2
    c1 = (s + a) / V
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0 / c3, -c1 / c3, -c2 / c3]])
    B = np.zeros((3, 4))
    B[2, 0] = 1.0 / c3
    B[2, 2] = (s + a) / c3
    cv = st.C_Fa / (s + a)
    C = np.array([[cv, 0.0, cv * a * a / (3.0 * V * V)], [0.0, -st.C_Ma / V, 0.0]])
    D = np.zeros((2, 4))
    D[0, 0] = -cv
    D[1, 2] = st.C_Ma
    return StateSpace(A, B, C, D, ("q", "dq", "ddq"), inputs, outputs)


# ----------------------------------------------------------------------------
# Von Schlippe in the time domain, exact delay
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class VonSchlippeResult:
    """Time response of the Von Schlippe tyre to a prescribed wheel motion.

    Attributes
    ----------
    t : ndarray
        Times (s).
    y_w, psi : ndarray
        Prescribed lateral position (m) and yaw angle (rad) of the wheel centre.
    y1, y2 : ndarray
        Lateral positions of the leading and the aft contact point in the
        inertial frame (m); ``y2(t) = y1(t - 2a/V)`` exactly.
    Fy, Mz : ndarray
        Lateral force (N) and aligning moment (N m), eq. 2.18.
    delay : float
        The travel time ``2a/V`` (s).
    """

    t: np.ndarray
    y_w: np.ndarray
    psi: np.ndarray
    y1: np.ndarray
    y2: np.ndarray
    Fy: np.ndarray
    Mz: np.ndarray
    delay: float


def simulate_von_schlippe(
    y_w: Callable[[np.ndarray], Any],
    psi: Callable[[np.ndarray], Any],
    t: npt.ArrayLike,
    V: float,
    params: Mapping[str, float] | StringTyre | None = None,
    history: Callable[[np.ndarray], Any] | None = None,
    rtol: float = 1e-10,
    atol: float = 1e-14,
) -> VonSchlippeResult:
    """Von Schlippe tyre driven by a prescribed wheel motion, exact delay.

    The leading contact point obeys eq. 2.12,
    ``(sigma/V) dy1/dt + y1 = y_w + (sigma + a) psi``, which is integrated
    with :func:`scipy.integrate.solve_ivp` (dense output). The aft contact
    point is the leading point one travel time earlier, ``y2(t) = y1(t -
    2a/V)`` (eq. 2.17), read from the dense solution, so the delay is exact
    (to the integration tolerance) and not approximated. Forces from eq. 2.18.

    Parameters
    ----------
    y_w, psi : callable
        Vectorised functions of time (s) giving the lateral position (m) and
        yaw angle (rad) of the wheel centre for ``t >= 0``.
    t : array_like
        Increasing output times (s), ``t[0] >= 0``; integration starts at 0.
    V : float
        Forward velocity (m/s), > 0.
    params : mapping or StringTyre, optional
        String parameters; default Table II.2.
    history : callable, optional
        ``y1(t)`` for ``-2a/V <= t <= 0``. Default: the undeformed tyre that
        rolled straight up to ``t = 0`` with the initial yaw angle,
        ``y1(t) = y_w(0) + (a + V t) psi(0)``.
    rtol, atol : float
        Integration tolerances.

    Returns
    -------
    VonSchlippeResult
    """
    from scipy.integrate import solve_ivp

    V = _check_velocity(V)
    st = StringTyre.from_params(params)
    a, s = st.a, st.sigma
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0 or t[0] < 0 or np.any(np.diff(t) < 0):
        raise ValueError("t must be a non-empty, increasing 1-D array of times >= 0")
    tau = 2.0 * a / V
    yw0 = float(np.asarray(y_w(np.array([0.0])), dtype=float).reshape(-1)[0])
    psi0 = float(np.asarray(psi(np.array([0.0])), dtype=float).reshape(-1)[0])
    if history is None:

        def history(tt):
            return yw0 + (a + V * np.asarray(tt, dtype=float)) * psi0

    y10 = float(np.asarray(history(np.array([0.0])), dtype=float).reshape(-1)[0])

    def rhs(tt, y):
        u = y_w(tt) + (s + a) * psi(tt)
        return (V / s) * (np.asarray(u, dtype=float) - y)

    t_end = float(t[-1])
    if t_end > 0:
        sol = solve_ivp(
            rhs,
            (0.0, t_end),
            [y10],
            method="DOP853",
            dense_output=True,
            rtol=rtol,
            atol=atol,
            max_step=min(tau, s / V) / 4.0,
        )
        if not sol.success:
            raise RuntimeError(f"Von Schlippe integration failed: {sol.message}")

        def y1_of(tt):
            tt = np.asarray(tt, dtype=float)
            out = np.empty_like(tt)
            past = tt < 0
            out[past] = np.asarray(history(tt[past]), dtype=float)
            out[~past] = sol.sol(tt[~past])[0]
            return out
    else:

        def y1_of(tt):
            tt = np.asarray(tt, dtype=float)
            out = np.full_like(tt, y10)
            past = tt < 0
            out[past] = np.asarray(history(tt[past]), dtype=float)
            return out

    yw = np.broadcast_to(np.asarray(y_w(t), dtype=float), t.shape).copy()
    ps = np.broadcast_to(np.asarray(psi(t), dtype=float), t.shape).copy()
    y1 = y1_of(t)
    y2 = y1_of(t - tau)
    Fy = st.c_v * (0.5 * (y1 + y2) - yw)
    Mz = st.c_beta * ((y1 - y2) / (2.0 * a) - ps)
    return VonSchlippeResult(t, yw, ps, y1, y2, Fy, Mz, tau)
