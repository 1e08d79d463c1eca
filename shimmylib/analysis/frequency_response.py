"""Exact frequency responses of the linearised tyre-only models (thesis Sec. 6.1, Figs 6.2-6.3).

A tyre of :func:`shimmylib.tyre_only` is linearised at rest (straight running,
no slip) into ``xdot = A x + B u``, ``(Fy, Mz) = C x + D u`` with the
wheel-centre input ``u = [y_w, dy_w, ddy_w, psi, dpsi, ddpsi]``
(:mod:`shimmylib.tyres.protocol`). For a harmonic motion of the wheel centre
``y_w = Re(Y e^{i w t})`` the input vector is ``u = Y [1, i w, -w^2, 0, 0, 0]``,
and for a pure yaw motion ``psi = Re(Psi e^{i w t})`` it is
``u = Psi [0, 0, 0, 1, i w, -w^2]``; the steady-state response of the axle
load is then exactly

    H(i w) = C (i w I - A)^{-1} B u_hat + D u_hat,

with no truncation and no time integration. The loads are the generalised
forces ``Fya`` and ``Mza`` that the tyre exerts on the wheel at the axle
(Fig. 6.1), in N/m, N m/m (lateral input) and N/rad, N m/rad (yaw input).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pandas as pd

__all__ = ["FrequencyResponse", "frequency_response", "input_direction", "response_by_simulation"]

INPUTS = ("lateral", "yaw")


def input_direction(kind: str, omega: npt.ArrayLike) -> np.ndarray:
    """Complex input vector ``u_hat`` (6, m) of a unit harmonic wheel-centre motion.

    Parameters
    ----------
    kind : {"lateral", "yaw"}
        Pure lateral displacement ``y_w`` or pure yaw angle ``psi``.
    omega : array_like
        Angular frequencies (rad/s).

    Returns
    -------
    ndarray of complex, shape (6, m)
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    u = np.zeros((6, w.size), dtype=complex)
    if kind == "lateral":
        k = 0
    elif kind == "yaw":
        k = 3
    else:
        raise ValueError(f"input must be one of {INPUTS}, not {kind!r}")
    u[k] = 1.0
    u[k + 1] = 1j * w
    u[k + 2] = -(w**2)
    return u


@dataclass
class FrequencyResponse:
    """Complex axle-load responses to one harmonic input.

    Attributes
    ----------
    frequency : ndarray (m,)
        Excitation frequency (Hz).
    Fy, Mz : ndarray of complex (m,)
        Lateral force (N per unit input) and aligning moment (N m per unit
        input) on the wheel at the axle.
    input : str
        ``"lateral"`` (per metre of ``y_w``) or ``"yaw"`` (per radian of ``psi``).
    model : str
        Tyre model name.
    V : float
        Forward velocity (m/s).
    """

    frequency: np.ndarray
    Fy: np.ndarray
    Mz: np.ndarray
    input: str
    model: str
    V: float

    def magnitude(self, output: str) -> np.ndarray:
        """``|H|`` of ``"Fy"`` or ``"Mz"``."""
        return np.abs(getattr(self, output))

    def phase_deg(self, output: str, wrap: str = "pm180") -> np.ndarray:
        """Phase of ``"Fy"`` or ``"Mz"`` in degrees.

        ``wrap="pm180"`` gives (-180, 180], ``"0-360"`` gives [0, 360) (the way
        Sec. 6.1 discusses the phase of Mza against yaw), ``"unwrap"`` follows
        the phase continuously from the lowest frequency.
        """
        ph = np.angle(getattr(self, output))
        if wrap == "unwrap":
            return np.degrees(np.unwrap(ph))
        deg = np.degrees(ph)
        if wrap == "pm180":
            return deg
        if wrap == "0-360":
            return np.mod(deg, 360.0)
        raise ValueError(f"wrap must be 'pm180', '0-360' or 'unwrap', not {wrap!r}")

    def to_frame(self) -> pd.DataFrame:
        """Magnitudes and phases (deg, -180..180) by frequency."""
        return pd.DataFrame(
            {
                "frequency_hz": self.frequency,
                "Fy_mag": self.magnitude("Fy"),
                "Fy_phase_deg": self.phase_deg("Fy"),
                "Mz_mag": self.magnitude("Mz"),
                "Mz_phase_deg": self.phase_deg("Mz"),
            }
        )


def frequency_response(
    tyre,
    kind: str,
    frequency: npt.ArrayLike,
    params: Mapping[str, float] | None = None,
) -> FrequencyResponse:
    """Exact steady-state response of the axle loads to a harmonic wheel-centre motion.

    Parameters
    ----------
    tyre : TyreOnly
        A model of :func:`shimmylib.tyre_only` (any object with
        ``state_space(p) -> (A, B, C, D)`` and ``name``).
    kind : {"lateral", "yaw"}
        Pure lateral displacement or pure yaw angle of the wheel centre.
    frequency : array_like
        Frequencies (Hz).
    params : mapping, optional
        Parameters (SI, e.g. ``V`` in m/s); default the model's own.

    Returns
    -------
    FrequencyResponse
    """
    f = np.atleast_1d(np.asarray(frequency, dtype=float))
    w = 2.0 * np.pi * f
    A, B, C, D = tyre.state_space(params)
    u = input_direction(kind, w)  # (6, m)
    n = A.shape[0]
    # (i w I - A)^{-1} B u for every frequency at once
    lhs = 1j * w[:, None, None] * np.eye(n)[None] - A[None]
    rhs = np.einsum("ij,jm->mi", B, u)[..., None]
    x = np.linalg.solve(lhs, rhs)[..., 0]  # (m, n)
    H = np.einsum("ij,mj->im", C, x) + D @ u  # (2, m)
    p = tyre.params if params is None else params
    return FrequencyResponse(f, H[0], H[1], kind, getattr(tyre, "name", "?"), float(p["V"]))


def response_by_simulation(
    tyre,
    kind: str,
    frequency: float,
    amplitude: float,
    params: Mapping[str, float] | None = None,
    *,
    periods_settle: int = 20,
    periods_fit: int = 4,
    samples: int = 64,
    rtol: float = 1e-10,
    atol: float = 1e-6,
    method: str = "CVODE",
) -> tuple[complex, complex]:
    """First harmonic of the axle loads from a time simulation (the independent check).

    The nonlinear tyre is driven by ``amplitude * sin``-type harmonic motion
    (``Re(A e^{i w t})``) for ``periods_settle`` periods, then the first
    Fourier coefficient of ``Fy`` and ``Mz`` over ``periods_fit`` further
    periods is divided by the amplitude. For a small amplitude it tends to
    :func:`frequency_response`.

    The integrator is :func:`shimmylib.simulate`'s ``method``: CVODE by default,
    at ``rtol`` 1e-10, as accurate here as Radau at 1e-8 and 2.4x quicker
    (mct yaw and mctr lateral at 30 Hz: 1.0 and 1.1 s against 2.8 and 2.3 s).

    Returns
    -------
    (complex, complex)
        ``Fy`` and ``Mz`` per unit input.
    """
    from .simulate import simulate

    p = dict(tyre.params if params is None else params)
    w = 2.0 * np.pi * frequency
    d = input_direction(kind, [w])[:, 0] * amplitude

    def u(t: float) -> np.ndarray:
        return (d * np.exp(1j * w * t)).real

    T = 1.0 / frequency
    n_fit = periods_fit * samples
    t_fit = (periods_settle + np.arange(n_fit) / samples) * T
    res = simulate(
        tyre,
        t_fit[-1] + T / samples,
        x0=np.zeros(len(tyre.states)),
        params=p,
        u=u,
        t_eval=t_fit,
        rtol=rtol,
        atol=atol * amplitude,
        max_step=T / 16,
        method=method,
    )
    U = np.stack([u(t) for t in res.t], axis=1)
    Fy, Mz = tyre.forces(res.x, U, p)
    phasor = np.exp(-1j * w * res.t)
    return (2.0 * np.mean(Fy * phasor) / amplitude, 2.0 * np.mean(Mz * phasor) / amplitude)
