"""The linear string tyres of Sec. 2.3 as tyre-only models (wheel-centre motion in).

Adapters from the string models of :mod:`shimmylib.tyres.string` to the
tyre-only protocol of :mod:`shimmylib.tyres.protocol`, so that the time-domain
tools (periodic response, shimmy energy) can drive them exactly as they drive
the nonlinear models of chapter 4:

* :class:`LinearStringTyreOnly` wraps the finite state-space forms
  (``"kluiters"``, ``"straight_tangent"``, see
  :func:`~shimmylib.tyres.string.tyre_state_space`);
* :class:`VonSchlippeTyreOnly` keeps the exact travel delay ``2a/V`` of the Von
  Schlippe tyre. Its state is the lateral position ``y1`` of the leading
  contact point; the aft point is ``y2(t) = y1(t - 2a/V)``. Because the forces
  need that delayed state, it implements the *delayed-output* extension of the
  protocol (``delay(p)`` and ``forces_delayed(x, x_delayed, u, p)``). On a
  periodic orbit the delay is a plain time shift of the periodic solution,
  which the periodic solver of :mod:`shimmylib.periodic.fourier`
  applies exactly in Fourier space.

Both also give the position of the contact line (``contact_line``), which the
chapter 3 figures draw.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .string import StringTyre, tyre_state_space

__all__ = ["LinearStringTyreOnly", "VonSchlippeTyreOnly", "string_tyre_only"]


def _default_params(params: Mapping[str, float] | None) -> dict[str, float]:
    if params is None:
        from ..parameters import load_parameters

        params = load_parameters()
    return {k: float(v) for k, v in params.items()}


def _speed(p: Mapping[str, float]) -> float:
    try:
        V = float(p["V"])
    except KeyError:
        raise KeyError("tyre-only string models need the forward velocity 'V' (m/s)") from None
    if not np.isfinite(V) or V <= 0:
        raise ValueError(f"the forward velocity V = {V!r} must be positive and finite")
    return V


class LinearStringTyreOnly:
    """Kluiters or straight tangent tyre driven by wheel-centre motion.

    Parameters
    ----------
    model : str
        ``"kluiters"`` (states ``q, dq/dt, d2q/dt2``, eq. 2.22) or
        ``"straight_tangent"`` (state ``alpha'``, eq. 2.24).
    params : mapping, optional
        Parameters with ``a``, ``sigma_string``, ``c_c`` and ``V``; default
        :func:`shimmylib.load_parameters`.

    Notes
    -----
    ``rhs`` and ``forces`` follow :class:`~shimmylib.tyres.protocol.TyreOnlyModel`
    and broadcast over a trailing axis. The state-space matrices are cached per
    parameter values.
    """

    def __init__(self, model: str, params: Mapping[str, float] | None = None) -> None:
        if model not in ("kluiters", "straight_tangent"):
            raise ValueError(
                f"unknown finite-state string model {model!r}; valid are 'kluiters', "
                "'straight_tangent' (use VonSchlippeTyreOnly for 'von_schlippe')"
            )
        self.name = model
        self.params = _default_params(params)
        self._cache: dict[tuple[float, ...], Any] = {}
        ss = self._ss(self.params)
        self.states = ss.states

    def _ss(self, p: Mapping[str, float]):
        st = StringTyre.from_params(p)
        V = _speed(p)
        key = (st.a, st.sigma, st.c_c, V)
        if key not in self._cache:
            self._cache[key] = (tyre_state_space(self.name, V, st), st)
        return self._cache[key][0]

    @staticmethod
    def _u4(u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        return u[[0, 1, 3, 4]]

    def rhs(self, x: np.ndarray, u: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        """dx/dt = A x + B (y_w, dy_w, psi, dpsi)."""
        ss = self._ss(p)
        return np.tensordot(ss.A, x, 1) + np.tensordot(ss.B, self._u4(u), 1)

    def forces(
        self, x: np.ndarray, u: np.ndarray, p: Mapping[str, float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """(Fy, Mz) = C x + D (y_w, dy_w, psi, dpsi)."""
        ss = self._ss(p)
        y = np.tensordot(ss.C, x, 1) + np.tensordot(ss.D, self._u4(u), 1)
        return y[0], y[1]

    def contact_line(
        self, x: np.ndarray, u: np.ndarray, p: Mapping[str, float]
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Lateral positions ``(y1, y2)`` of the leading and aft contact point (m).

        Kluiters: ``y1,2 = q +- (a/V) q' + (a/V)^2 q''/3``. Straight tangent:
        the contact line is the string tangent at the leading point, which
        lies at ``y_w + a psi + sigma alpha'``; the aft point follows along the
        tangent, ``y2 = y1 - 2a (psi - alpha')``.
        """
        st = StringTyre.from_params(p)
        V = _speed(p)
        a = st.a
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        if self.name == "kluiters":
            q, dq, ddq = x[0], x[1], x[2]
            common = q + (a / V) ** 2 * ddq / 3.0
            return common + a * dq / V, common - a * dq / V
        alpha = x[0]
        y1 = u[0] + a * u[3] + st.sigma * alpha
        return y1, y1 - 2.0 * a * (u[3] - alpha)


class VonSchlippeTyreOnly:
    """Von Schlippe tyre with its exact travel delay, driven by wheel-centre motion.

    State ``y1`` (leading contact point, inertial frame, m):
    ``(sigma/V) dy1/dt + y1 = y_w + (sigma + a) psi`` (eq. 2.12). Forces
    (eq. 2.18) use the aft point ``y2(t) = y1(t - 2a/V)``:
    ``Fy = c_v ((y1 + y2)/2 - y_w)``, ``Mz = c_beta ((y1 - y2)/(2a) - psi)``.

    Parameters
    ----------
    params : mapping, optional
        ``a``, ``sigma_string``, ``c_c`` and ``V``; default
        :func:`shimmylib.load_parameters`.
    """

    name = "von_schlippe"
    states = ("y1",)

    def __init__(self, params: Mapping[str, float] | None = None) -> None:
        self.params = _default_params(params)
        StringTyre.from_params(self.params)
        _speed(self.params)

    def delay(self, p: Mapping[str, float]) -> float:
        """Travel time ``2a/V`` of a road point from the leading to the aft contact point (s)."""
        return 2.0 * StringTyre.from_params(p).a / _speed(p)

    def rhs(self, x: np.ndarray, u: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        """dy1/dt = (V/sigma) (y_w + (sigma + a) psi - y1)."""
        st = StringTyre.from_params(p)
        V = _speed(p)
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        return (V / st.sigma) * (u[0] + (st.sigma + st.a) * u[3] - x[0])[None, ...]

    def forces_delayed(
        self, x: np.ndarray, x_delayed: np.ndarray, u: np.ndarray, p: Mapping[str, float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """(Fy, Mz) from the present state ``y1`` and the delayed one ``y2``."""
        st = StringTyre.from_params(p)
        y1, y2 = np.asarray(x, dtype=float)[0], np.asarray(x_delayed, dtype=float)[0]
        u = np.asarray(u, dtype=float)
        Fy = st.c_v * (0.5 * (y1 + y2) - u[0])
        Mz = st.c_beta * ((y1 - y2) / (2.0 * st.a) - u[3])
        return Fy, Mz

    def forces(
        self, x: np.ndarray, u: np.ndarray, p: Mapping[str, float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Not available without the delayed state: use :meth:`forces_delayed`."""
        raise TypeError(
            "the Von Schlippe forces need the delayed state y1(t - 2a/V); call "
            "forces_delayed(x, x_delayed, u, p), or let shimmylib.shimmy_energy handle it"
        )

    def contact_line_delayed(
        self, x: np.ndarray, x_delayed: np.ndarray, u: np.ndarray, p: Mapping[str, float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Lateral positions ``(y1, y2)`` of the leading and aft contact point (m)."""
        return np.asarray(x, dtype=float)[0], np.asarray(x_delayed, dtype=float)[0]


def string_tyre_only(
    model: str, params: Mapping[str, float] | None = None
) -> LinearStringTyreOnly | VonSchlippeTyreOnly:
    """A string tyre of chapter 2 as a tyre-only model.

    Parameters
    ----------
    model : str
        ``"von_schlippe"``, ``"kluiters"`` or ``"straight_tangent"``. The exact
        string (``"segel"``) has no finite state nor a single delay and is only
        available through its transfer functions.
    params : mapping, optional
        Default :func:`shimmylib.load_parameters`.

    Returns
    -------
    LinearStringTyreOnly or VonSchlippeTyreOnly
    """
    if model == "von_schlippe":
        return VonSchlippeTyreOnly(params)
    if model in ("kluiters", "straight_tangent"):
        return LinearStringTyreOnly(model, params)
    valid = "'von_schlippe', 'kluiters', 'straight_tangent'"
    if model == "segel":
        raise ValueError(
            "the exact string ('segel') has no time-domain tyre-only form here; "
            f"use its transfer functions, or one of {valid}"
        )
    raise ValueError(f"unknown string tyre model {model!r}; valid are {valid}")
