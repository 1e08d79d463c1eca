"""A simple nonlinear tyre-only model for the energy tools' tests and benchmarks.

:class:`SaturatingStraightTangent` is the straight tangent tyre of eq. 2.24
with the steady-state characteristic bent into a saturating curve before the
relaxation, in the spirit of the single-contact-point models of chapter 4:

    sigma dFy/dt + V Fy = V F_max tanh(C_Fa alpha_in / F_max),
    alpha_in = psi - (dy_w/dt + a dpsi/dt)/V,
    Mz = -t_p Fy / (1 + (Fy/F_max)^2)      (the trail shrinks as the force saturates).

(With ``Mz`` kept proportional to ``Fy`` the zero-energy boundary would not
depend on the amplitude at all, although ``W`` does.)

Its linearisation is the straight tangent tyre exactly, so at small
amplitudes its shimmy energy tends to the analytic one; at large amplitudes
the force saturates and the zero-energy boundary shrinks. It is not a model
of the thesis; it lets the time-domain route be tested without the chapter 4
models.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .string import StringTyre

__all__ = ["SaturatingStraightTangent"]


class SaturatingStraightTangent:
    """Straight tangent tyre with a saturating force (tyre-only protocol).

    Parameters
    ----------
    F_max : float
        Saturation force (N), > 0; ``mu Fz`` in spirit (default 4000 N).
    params : mapping, optional
        ``a``, ``sigma_string``, ``c_c``, ``V``; default
        :func:`shimmylib.load_parameters`.
    """

    name = "saturating_straight_tangent"
    states = ("Fy",)

    def __init__(self, F_max: float = 4000.0, params: Mapping[str, float] | None = None) -> None:
        if params is None:
            from ..parameters import load_parameters

            params = load_parameters()
        if not F_max > 0:
            raise ValueError(f"F_max must be positive, got {F_max!r}")
        self.params = {k: float(v) for k, v in params.items()}
        self.params["F_max"] = float(F_max)

    @staticmethod
    def _consts(p: Mapping[str, float]) -> tuple[float, float, float, float, float, float]:
        st = StringTyre.from_params(p)
        return st.a, st.sigma, st.C_Fa, st.t_p, float(p["V"]), float(p["F_max"])

    def rhs(self, x: np.ndarray, u: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        """dFy/dt = (V/sigma) (F_max tanh(C_Fa alpha_in/F_max) - Fy)."""
        a, s, C, _, V, Fm = self._consts(p)
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        alpha = u[3] - (u[1] + a * u[4]) / V
        return ((V / s) * (Fm * np.tanh(C * alpha / Fm) - x[0]))[None, ...]

    def forces(
        self, x: np.ndarray, u: np.ndarray, p: Mapping[str, float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """(Fy, -t_p Fy / (1 + (Fy/F_max)^2))."""
        _, _, _, tp, _, Fm = self._consts(p)
        Fy = np.asarray(x, dtype=float)[0]
        return Fy, -tp * Fy / (1.0 + (Fy / Fm) ** 2)
