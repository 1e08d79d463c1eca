"""One problem, one front, one result: ``solve_periodic(problem, method=...)``.

As :func:`scipy.integrate.solve_ivp` puts several methods behind one call, the
forced periodic response has one problem object (:class:`PeriodicProblem`:
a tyre-only model, its parameters and the harmonic wheel-centre motions of
eq. 3.6), two solvers (:data:`METHODS`) and one result type
(:class:`PeriodicSolution`). The solvers' own results stay available as
``solution.engine`` for what only one of them has (the Fourier solver's grid
refinement, the Radau solver's stage states and Floquet multipliers).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .fourier import solve_periodic_batch
from .radau import solve_periodic_radau

__all__ = ["METHODS", "PeriodicProblem", "PeriodicSolution", "solve_periodic"]

#: the solvers, by name: what each is for
METHODS: dict[str, str] = {
    "fourier": "Fourier collocation: spectral accuracy for smooth, mildly nonlinear responses "
    "and for the delayed string tyres",
    "radau": "Radau IIA collocation in time with exact Jacobians: stiff and strongly "
    "saturating tyres (the contact patch of mct, slips past the force peak)",
}


@dataclass(frozen=True)
class PeriodicProblem:
    """A tyre-only model driven by ``M`` harmonic wheel-centre motions (eq. 3.6).

    ``y_w = A eta sin(omega t + xi)``, ``psi = A sin(omega t)``. The four
    arrays broadcast to one shape ``(M,)``.

    Parameters
    ----------
    model : TyreOnlyModel
        :func:`shimmylib.tyre_only`, a string tyre of
        :func:`shimmylib.tyres.linear_tyre_only.string_tyre_only`, or any
        object of the tyre-only protocol (:mod:`shimmylib.tyres.protocol`).
    omega : array_like
        Circular frequencies (rad/s), > 0.
    A : array_like
        Yaw amplitudes (rad), >= 0.
    eta : array_like
        Amplitude ratios (m/rad).
    xi : array_like
        Phase leads of the lateral motion (rad).
    params : mapping, optional
        Parameters; default ``model.params``.
    """

    model: Any
    omega: np.ndarray
    A: np.ndarray
    eta: np.ndarray
    xi: np.ndarray
    params: Mapping[str, float] | None = None

    def __post_init__(self) -> None:
        arrays = {}
        for name in ("omega", "A", "eta", "xi"):
            v = np.atleast_1d(np.asarray(getattr(self, name), dtype=float))
            if v.ndim != 1 or not np.all(np.isfinite(v)):
                raise ValueError(f"{name} must be finite numbers (a scalar or 1-D array)")
            arrays[name] = v
        try:
            b = np.broadcast_arrays(*arrays.values())
        except ValueError:
            shapes = ", ".join(f"{k} {v.shape}" for k, v in arrays.items())
            raise ValueError(f"omega, A, eta and xi do not broadcast: {shapes}") from None
        if not np.all(b[0] > 0):
            raise ValueError("omega must be positive (rad/s)")
        if not np.all(b[1] >= 0):
            raise ValueError("the yaw amplitude A must not be negative (rad)")
        for name, v in zip(arrays, b, strict=True):
            object.__setattr__(self, name, np.array(v))
        if self.params is None:
            object.__setattr__(self, "params", dict(self.model.params))

    def __len__(self) -> int:
        return self.omega.size


@dataclass
class PeriodicSolution:
    """The periodic responses of a :class:`PeriodicProblem`, whichever solver found them.

    Attributes
    ----------
    problem : PeriodicProblem
    method : str
    theta : ndarray (N,)
        Phases ``omega t`` of the samples (rad), ``k 2 pi / N``.
    x : ndarray (M, n, N)
        The tyre states at those phases.
    W_y, W_z : ndarray (M,)
        Work of ``Fy`` on ``dy_w/dt`` and of ``Mz`` on ``dpsi/dt`` over one
        period (J); NaN where not converged.
    converged : ndarray (M,) of bool
    message : list of str
        ``""`` or why no periodic response was found, per problem.
    iterations : ndarray (M,)
        Newton iterations.
    engine : object
        The solver's own result (``PeriodicBatch`` or ``RadauPeriodic``).
    """

    problem: PeriodicProblem
    method: str
    theta: np.ndarray
    x: np.ndarray
    W_y: np.ndarray
    W_z: np.ndarray
    converged: np.ndarray
    message: list[str]
    iterations: np.ndarray
    engine: Any

    @property
    def W(self) -> np.ndarray:
        """Shimmy energy ``W_y + W_z`` (J) per problem (eq. 3.5)."""
        return self.W_y + self.W_z

    def raise_failures(self) -> None:
        """Raise ``RuntimeError`` naming every problem without a periodic response."""
        bad = np.nonzero(~self.converged)[0]
        if bad.size:
            lines = [f"  problem {k}: {self.message[k] or 'not converged'}" for k in bad[:10]]
            raise RuntimeError(
                f"{bad.size} of {len(self.converged)} periodic responses not found "
                f"({self.method}):\n" + "\n".join(lines)
            )


def solve_periodic(
    problem: PeriodicProblem, method: str = "fourier", **options: Any
) -> PeriodicSolution:
    """The periodic responses of a tyre to harmonic wheel-centre motions.

    Parameters
    ----------
    problem : PeriodicProblem
    method : {"fourier", "radau"}
        See :data:`METHODS`.
    **options
        The solver's options: :func:`~shimmylib.periodic.fourier.solve_periodic_batch`
        (``n_points``, ``max_points``, ``tol``, ...) or
        :func:`~shimmylib.periodic.radau.solve_periodic_radau` (``n_steps``,
        ``tol``, ``multipliers``, ...).

    Returns
    -------
    PeriodicSolution
        Problems without a periodic response are marked in ``converged`` and
        ``message`` (never silently NaN); :meth:`PeriodicSolution.raise_failures`
        turns them into an error.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, not {method!r}")
    pb = problem
    args = (pb.model, pb.params, pb.omega, pb.A, pb.eta, pb.xi)
    if method == "fourier":
        r = solve_periodic_batch(*args, **options)
        W_y, W_z = r.work()
        ok = np.asarray(r.converged, dtype=bool)
        W_y, W_z = np.where(ok, W_y, np.nan), np.where(ok, W_z, np.nan)
        return PeriodicSolution(pb, method, r.theta, r.x, W_y, W_z, ok, list(r.message),
                                np.asarray(r.iterations), r)  # fmt: skip
    r = solve_periodic_radau(*args, **options)
    N = r.n_steps
    theta = 2.0 * np.pi * np.arange(N) / N
    return PeriodicSolution(pb, method, theta, r.x_grid(), r.W_y, r.W_z,
                            np.asarray(r.converged, dtype=bool), list(r.message),
                            np.asarray(r.iterations), r)  # fmt: skip
