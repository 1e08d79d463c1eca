"""Limit cycles with the tyre belt (Figs 6.15-6.17): continuation and its time-domain check.

:func:`cycle_from_simulation` finds a stable cycle of the laterally flexible
trailing wheel by simulating onto it and correcting the last period by
collocation (:func:`shimmylib.continuation.cycles`, with Floquet multipliers).
:func:`confirm_by_simulation` integrates the full nonlinear model, started on
one point of that orbit, for several periods with CVODE and the exact
Jacobian, and measures the period (upward zero crossings of the yaw angle) and
the amplitudes of the last period: an independent check of the collocation
solution, since the integrator knows nothing about the boundary-value problem.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import continuation as cont
from ..analysis.simulate import simulate
from .chapter5 import free_response, shimmy_model

__all__ = ["CycleCheck", "confirm_by_simulation", "cycle_from_simulation"]


def cycle_from_simulation(
    tyre: str,
    psi0_deg: float,
    t_end: float,
    *,
    ntst: int = 20,
    ncol: int = 4,
    rtol: float = 1e-6,
    **values: float,
) -> tuple[object, cont.Branch]:
    """A stable limit cycle: simulated onto the attractor, then solved by collocation.

    The free response from ``psi0_deg`` is integrated for ``t_end`` seconds
    (Radau, exact Jacobian); its last period (between upward zero crossings
    of the yaw angle) starts :func:`shimmylib.continuation.cycles`, which
    corrects it to the periodic orbit and computes its Floquet multipliers.

    Parameters
    ----------
    tyre : str
    psi0_deg : float
        Initial yaw angle (deg).
    t_end : float
        Simulated time before the orbit is taken (s).
    ntst, ncol : int
        Collocation mesh.
    rtol : float
        Relative tolerance of the transient simulation (only a start guess:
        the collocation solve fixes the accuracy).
    **values : float
        Parameters (SI), e.g. ``e=0.1, V=150 / 3.6, k_psi=20e3``.

    Returns
    -------
    (TrailingWheel, Branch)
        Row 0 of the branch is the corrected cycle at the given parameters.
    """
    model = shimmy_model(tyre, True, **values)
    hist = free_response(model, psi0_deg, t_end, n_out=4000, rtol=rtol, atol=1e-2 * rtol,
                         method="CVODE")  # fmt: skip
    t, X = hist.period_orbit(1)
    e = model.params["e"]
    br = cont.cycles(model, (t, X), "e", (e - 1e-4, e + 1e-4), ntst=ntst, ncol=ncol,
                     max_points=2, direction="+")  # fmt: skip
    return model, br


@dataclass
class CycleCheck:
    """A limit cycle from continuation against a time simulation started on it.

    Attributes
    ----------
    period_cont, period_sim : float
        Period (s) of the collocation orbit and of the simulation.
    amplitude_cont, amplitude_sim : dict state -> float
        ``max |x|`` over one period (SI).
    t, x : ndarray
        The simulated history (s; states x time).
    """

    period_cont: float
    period_sim: float
    amplitude_cont: dict[str, float]
    amplitude_sim: dict[str, float]
    t: np.ndarray
    x: np.ndarray


def confirm_by_simulation(
    model,
    orbit_t: np.ndarray,
    orbit_x: np.ndarray,
    periods: int = 10,
    *,
    rtol: float = 1e-8,
    atol: float = 1e-10,
) -> CycleCheck:
    """Simulate from the first point of a collocation orbit and measure the cycle again.

    Parameters
    ----------
    model : TrailingWheel
        With the parameters of the orbit.
    orbit_t : ndarray (m,)
        Times over one period (from ``Branch.orbit``), starting at 0.
    orbit_x : ndarray (m, n)
        States on the orbit.
    periods : int
        Number of periods to integrate.
    """
    T = float(orbit_t[-1] - orbit_t[0])
    t = np.linspace(0.0, periods * T, periods * 400 + 1)
    # a run that does not complete raises SimulationError, saying where it stopped
    run = simulate(model, periods * T, x0=orbit_x[0], t_eval=t, rtol=rtol, atol=atol,
                   blowup=np.inf, method="CVODE")  # fmt: skip
    x = run.x
    i_psi = model.states.index("psi")
    psi = x[i_psi]
    up = np.nonzero((psi[:-1] < 0) & (psi[1:] >= 0))[0]
    # linear interpolation of the crossing times
    tc = t[up] - psi[up] * (t[up + 1] - t[up]) / (psi[up + 1] - psi[up])
    period_sim = float(np.mean(np.diff(tc[-4:]))) if len(tc) >= 2 else np.nan
    last = t >= t[-1] - period_sim
    amp_c = {s: float(np.abs(orbit_x[:, k]).max()) for k, s in enumerate(model.states)}
    amp_s = {s: float(np.abs(x[k, last]).max()) for k, s in enumerate(model.states)}
    return CycleCheck(T, period_sim, amp_c, amp_s, t, x)
