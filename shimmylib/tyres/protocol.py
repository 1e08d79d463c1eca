"""The tyre-only protocol: a tyre driven by prescribed wheel-centre motion.

Chapter 3's energy method (eq. 3.5-3.6) and chapter 6's frequency responses
need a tyre on its own, with the wheel centre moved along a prescribed path
instead of a suspension. Any object with the members below can be handed to
:func:`shimmylib.shimmy_energy` and to the frequency-response tools.

The input vector ``u`` holds the wheel-centre motion and its first two time
derivatives, in this order (SI: m, m/s, m/s^2, rad, rad/s, rad/s^2)::

    u = [y_w, dy_w/dt, d2y_w/dt2, psi, dpsi/dt, d2psi/dt2]

``y_w`` is the lateral displacement of the wheel centre in the inertial frame
and ``psi`` the yaw angle (sign conventions of Sec. 2.2.2). Accelerations are
part of ``u`` because a tyre with mass (contact patch, rigid ring) feels them.

Arrays broadcast: ``x`` may be ``(n,)`` or ``(n, m)`` and ``u`` ``(6,)`` or
``(6, m)``, for m time points at once (collocation evaluates whole meshes).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["INPUT_NAMES", "TyreOnlyModel"]

#: names of the components of the input vector ``u``
INPUT_NAMES: tuple[str, ...] = ("y_w", "dy_w", "ddy_w", "psi", "dpsi", "ddpsi")


@runtime_checkable
class TyreOnlyModel(Protocol):
    """A tyre model whose input is the wheel-centre motion.

    Attributes
    ----------
    name : str
        Short model name ("m", "mc", "mct", "mctr", "kluiters", ...).
    states : sequence of str
        Names of the tyre's internal states ``x``.
    params : mapping
        Parameter values (SI) the model uses by default.
    """

    name: str
    states: Sequence[str]
    params: Mapping[str, float]

    def rhs(self, x: np.ndarray, u: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        """dx/dt of the tyre states for wheel-centre input ``u``."""
        ...

    def forces(
        self, x: np.ndarray, u: np.ndarray, p: Mapping[str, float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(Fy, Mz)`` acting on the wheel at its centre (N, N m)."""
        ...
