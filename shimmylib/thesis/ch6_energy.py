"""Energy polar plots with the tyre belt (Figs 6.4-6.6).

Zero-energy boundaries ``W(eta, xi) = 0`` (eqs 3.5-3.6 and 6.3) of the
tyre-only models mct and mctr at one excitation frequency, for the speeds and
yaw amplitudes of the thesis. Every boundary is one call of
:func:`shimmylib.energy.zero_energy_boundary` (Radau collocation of
the forced periodic response, root finding along rays); this module only
sets up the grid of cases, times them and reports progress.
"""

from __future__ import annotations

import multiprocessing
import threading
import time
import warnings
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass

import numpy as np

from ..energy import ZeroEnergyBoundary, zero_energy_boundary
from ..parameters import load_parameters
from ..processes import default_workers
from ..units import from_deg, from_kmh

__all__ = ["EnergyPolarCase", "RADIAL_LIMIT", "RayEnergy", "energy_polar_cases", "ray_energy"]

#: radial axis limit of Figs 6.4, 6.5 and 6.6 (m/rad) by excitation frequency (Hz)
RADIAL_LIMIT: dict[float, float] = {5.0: 1.5, 10.0: 1.0, 20.0: 0.6}


@dataclass(frozen=True)
class EnergyPolarCase:
    """One boundary of an energy polar plot and what it cost.

    Attributes
    ----------
    tyre : str
        "mct" or "mctr".
    frequency : float
        Excitation frequency (Hz); the wavelength is ``V / frequency``.
    V_kmh : float
        Forward speed (km/h).
    A_deg : float
        Yaw amplitude (deg).
    boundary : ZeroEnergyBoundary
    seconds : float
        Wall time of the boundary.
    """

    tyre: str
    frequency: float
    V_kmh: float
    A_deg: float
    boundary: ZeroEnergyBoundary
    seconds: float

    @property
    def label(self) -> str:
        """Legend text in the thesis's convention: "model: amplitude [deg]; V [km/h]"."""
        return f"{self.tyre}: {self.A_deg:g}; {self.V_kmh:g}"


def _one_case(case: tuple, P: Mapping[str, float], xi: np.ndarray, options: dict):
    """One boundary (run in a worker process); returns the case and its warnings."""
    from ..models import tyre_only  # the chapter 4 models (generated code, cached)

    tyre, V_kmh, f, A_deg = case
    p = {**P, "V": from_kmh(V_kmh)}
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        b = zero_energy_boundary(
            tyre_only(tyre, p), p["V"] / f, from_deg(A_deg), xi,
            eta_max=RADIAL_LIMIT.get(f, 1.0), **options,
        )  # fmt: skip
    out = EnergyPolarCase(tyre, f, V_kmh, A_deg, b, time.perf_counter() - t0)
    return out, [str(w.message) for w in caught]


def _worker_context() -> multiprocessing.context.BaseContext:
    """How the workers start: forked from this process only while it runs no other thread.

    Forking a process that runs other threads (a Jupyter kernel, a pytest-xdist
    worker) copies it with whatever locks those threads held at that moment,
    held for ever in the child, which then hangs. There the workers are forked
    from a fresh single-threaded server instead, which imports this module and
    the models once. A plain script is single-threaded and forks as before, where
    fork is the default start method (a fork server, like spawn, would run an
    unguarded script's body again in every worker). Without a fork server
    (Windows) every worker is spawned.
    """
    default = multiprocessing.get_context()  # Python's default, or what the user set
    if default.get_start_method() == "fork" and threading.active_count() == 1:
        return default
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload([__name__, "shimmylib.models"])
    return ctx


def energy_polar_cases(
    frequencies: Iterable[float] = (5.0, 10.0, 20.0),
    *,
    tyres: Iterable[str] = ("mct", "mctr"),
    speeds_kmh: Iterable[float] = (50.0, 150.0),
    amplitudes_deg: Iterable[float] = (1.0, 8.0),
    n_rays: int = 36,
    params: Mapping[str, float] | None = None,
    workers: int | None = None,
    progress: Callable[[str], None] | None = None,
    **options: float,
) -> list[EnergyPolarCase]:
    """Zero-energy boundaries of the tyre-only models for Figs 6.4-6.6.

    Parameters
    ----------
    frequencies : iterable of float
        Excitation frequencies (Hz). The search radius is the thesis's radial
        axis limit (:data:`RADIAL_LIMIT`), 1.0 m/rad for other frequencies.
    tyres, speeds_kmh, amplitudes_deg : iterables
        The cases; every combination is computed.
    n_rays : int
        Rays ``xi = const``, evenly spaced over a full turn.
    params : mapping, optional
        SI parameters; default :func:`shimmylib.load_parameters`.
    workers : int, optional
        Worker processes (the cases are independent); default
        :func:`shimmylib.processes.default_workers` (one per CPU, at most 4, or
        ``$SHIMMYLIB_WORKERS``). ``1`` computes in this process.
    progress : callable, optional
        Called with one line of text after every boundary (e.g. ``print``).
    **options
        Passed to :func:`~shimmylib.energy.zero_energy_boundary`
        (``n_eta``, ``w_rtol``, ...).

    Returns
    -------
    list of EnergyPolarCase
        In the order tyre, speed, frequency, amplitude. Warnings of the
        boundary search (points without a periodic response, unresolved
        roots) are re-issued here.
    """
    if int(n_rays) < 8:
        raise ValueError(f"n_rays must be at least 8 for a closed curve, got {n_rays!r}")
    P = dict(load_parameters() if params is None else params)
    xi = np.linspace(0.0, 2.0 * np.pi, int(n_rays), endpoint=False)
    cases = [
        (str(t), float(V), float(f), float(A))
        for t in tyres
        for V in speeds_kmh
        for f in frequencies
        for A in amplitudes_deg
    ]
    n_workers = default_workers(cap=4) if workers is None else int(workers)
    if n_workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers!r}")
    done: dict[tuple, EnergyPolarCase] = {}

    def report(c: EnergyPolarCase, msgs: list[str]) -> None:
        done[(c.tyre, c.V_kmh, c.frequency, c.A_deg)] = c
        for m in msgs:
            warnings.warn(m, RuntimeWarning, stacklevel=3)
        if progress is not None:
            b = c.boundary
            progress(
                f"[{len(done)}/{len(cases)}] {c.frequency:4.0f} Hz  {c.label:<16s} "
                f"{c.seconds:5.1f} s  N = {b.n_steps:4d}  W(0) = {b.W_origin:+.4f} J"
            )

    if n_workers == 1 or len(cases) == 1:
        for case in cases:
            report(*_one_case(case, P, xi, options))
    else:
        # the large amplitudes of the belt model take longest: submit them first
        order = sorted(cases, key=lambda c: (-c[3], c[0] != "mctr"))
        ctx = _worker_context()
        try:
            with ProcessPoolExecutor(min(n_workers, len(cases)), mp_context=ctx) as pool:
                futures = [pool.submit(_one_case, c, P, xi, options) for c in order]
                for fut in as_completed(futures):
                    report(*fut.result())
        except BrokenProcessPool as exc:
            hint = (
                " A script that calls this while other threads run starts its workers "
                "afresh, and they run the script's body again: put it under "
                '`if __name__ == "__main__":`, or pass workers=1.'
                if ctx.get_start_method() != "fork"
                else ""
            )
            raise RuntimeError(
                f"a worker process of energy_polar_cases ended abruptly ({exc}).{hint}"
            ) from exc
    return [done[c] for c in cases]


@dataclass(frozen=True)
class RayEnergy:
    """Energy and slip along one ray ``xi = const`` of the polar plane.

    Attributes
    ----------
    eta : numpy.ndarray
        Amplitude ratios (m/rad).
    W : numpy.ndarray
        Shimmy energy per period (J); ``nan`` where no periodic response.
    W_per_A2 : numpy.ndarray
        ``W / A^2`` (J/rad^2): independent of ``A`` for a linear tyre.
    max_slip_deg : numpy.ndarray
        Largest ``|alpha_c|`` of the contact patch over the period (deg).
    max_Fyc : numpy.ndarray
        Largest ``|F_yc|`` at the contact patch over the period (N).
    """

    eta: np.ndarray
    W: np.ndarray
    W_per_A2: np.ndarray
    max_slip_deg: np.ndarray
    max_Fyc: np.ndarray


def ray_energy(
    tyre: str,
    frequency: float,
    V_kmh: float,
    A_deg: float,
    xi: float,
    eta: np.ndarray,
    *,
    n_steps: int = 32,
    params: Mapping[str, float] | None = None,
) -> RayEnergy:
    """``W`` along the ray ``xi`` (rad) by Radau collocation, all points in one batch.

    Parameters
    ----------
    tyre : {"mct", "mctr"}
    frequency, V_kmh, A_deg : float
        Excitation frequency (Hz), speed (km/h), yaw amplitude (deg).
    xi : float
        Phase lead of the lateral motion (rad).
    eta : array_like
        Increasing amplitude ratios (m/rad), starting at or near 0.
    n_steps : int
        Radau steps per period.
    params : mapping, optional

    Returns
    -------
    RayEnergy
    """
    from ..models import tyre_only
    from ..periodic.fourier import wheel_input
    from ..periodic.radau import solve_periodic_radau

    eta = np.asarray(eta, dtype=float)
    if eta.ndim != 1 or np.any(np.diff(eta) <= 0) or eta[0] < 0:
        raise ValueError("eta must be a 1-D array of increasing values >= 0")
    P = dict(load_parameters() if params is None else params)
    p = {**P, "V": from_kmh(float(V_kmh))}
    m = tyre_only(tyre, p)
    om, A = 2.0 * np.pi * float(frequency), from_deg(float(A_deg))
    # all points at once (a batch is far cheaper than one solve after another);
    # the amplitude homotopy of the solver takes care of the hard ones
    r = solve_periodic_radau(m, m.params, om, A, eta, xi, n_steps=n_steps)
    x = r.x_grid()  # (M, n, N)
    th = 2.0 * np.pi * np.arange(x.shape[2]) / x.shape[2]
    u = wheel_input(th, r.omega, r.A, r.eta, r.xi)  # (6, M, N)
    out = m.outputs(x.transpose(1, 0, 2), u)
    ok = r.converged
    slip = np.where(ok, np.max(np.abs(out["alpha_c_deg"]), axis=-1), np.nan)
    Fyc = np.where(ok, np.max(np.abs(out["Fyc"]), axis=-1), np.nan)
    return RayEnergy(eta, r.W, r.W / A**2, slip, Fyc)
