"""Shimmy bifurcation studies of a suspension on top of :mod:`shimmylib.continuation`.

The functions here turn the generic continuation solver into the questions
one asks of a wheel suspension (chapter 5 of the thesis asks them of the
trailing wheel; its ranges and analytic positions are in
:mod:`shimmylib.thesis.chapter5`):

* :func:`equilibrium_branch` / :func:`hopf_points` follow straight running in
  one parameter and locate its Hopf points and the pitchfork;
* :func:`limit_cycle_branch` continues the periodic orbits born at a Hopf
  point, and :func:`cycle_table` gives their amplitude (deg, or rad/m for turn
  slip) and frequency (Hz);
* :func:`hopf_curves` continues every Hopf point of a one-parameter sweep in
  two parameters; :func:`stability_grid` is the brute-force check (largest
  real part of the eigenvalues on a grid), used for shading and in the tests;
* :func:`positive_peaks` reads the peaks of a time history
  (:func:`shimmylib.simulate`).

All parameters are SI by their ``data/`` names (``V`` in m/s, ``F_z`` in N,
``k_psi`` in N m/rad); conversion to km/h, kN or degrees happens in the
plotting and in the notebooks only.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from .. import continuation as cont
from ..models import TrailingWheel

__all__ = [
    "cycle_table",
    "equilibrium_branch",
    "hopf_curves",
    "hopf_points",
    "limit_cycle_branch",
    "positive_peaks",
    "stability_grid",
]


def equilibrium_branch(
    model: TrailingWheel,
    name: str,
    bounds: tuple[float, float],
    **options,
) -> cont.Branch:
    """Straight running (x = 0) continued in one parameter, with its BP and H points.

    Parameters
    ----------
    model : TrailingWheel
    name : str
        Continuation parameter (default the mechanical trail ``e``).
    bounds : (lo, hi)
    **options
        Passed to :func:`shimmylib.continuation.equilibria`.

    Returns
    -------
    Branch

    Notes
    -----
    x = 0 is an equilibrium for every parameter value, so the branch starts at
    the model's current value of ``name`` clipped into ``bounds``.
    """
    start = float(np.clip(model.params[name], *bounds))
    if start != model.params[name]:
        model = model.replace(**{name: start})  # the caller's model stays as it is
    return cont.equilibria(model, model.equilibrium, name, bounds, **options)


def hopf_points(
    model: TrailingWheel,
    name: str,
    bounds: tuple[float, float],
    **options,
) -> list[cont.SpecialPoint]:
    """The Hopf points of straight running along one parameter, in order of the parameter."""
    br = equilibrium_branch(model, name, bounds, **options)
    return sorted(br.of_kind("H"), key=lambda s: s.params[name])


def limit_cycle_branch(
    model: TrailingWheel,
    start: cont.SpecialPoint | tuple[np.ndarray, np.ndarray],
    name: str,
    bounds: tuple[float, float],
    *,
    ntst: int = 20,
    ncol: int = 4,
    max_points: int = 300,
    **options,
) -> cont.Branch:
    """Limit cycles born at a Hopf point (or from a simulated orbit), continued in one parameter.

    Parameters
    ----------
    model : TrailingWheel
    start : SpecialPoint or (t, X)
        A Hopf point of :func:`hopf_points`, or one period of an orbit.
    name : str
    bounds : (lo, hi)
    ntst, ncol, max_points
        Collocation mesh and branch length (defaults suit the trailing wheel).
    **options
        Passed to :func:`shimmylib.continuation.cycles` (``ds``, ``ds_max``, ...).

    Returns
    -------
    Branch
        A cycle branch; its stop reason says why it ended (back at a Hopf
        point for the closed curves of Fig. 5.3, or at a bound).
    """
    options.setdefault("ds_max", 0.5)
    return cont.cycles(
        model, start, name, bounds, ntst=ntst, ncol=ncol, max_points=max_points, **options
    )


def _amplitude(df: pd.DataFrame, state: str) -> np.ndarray:
    return np.maximum(np.abs(df[f"max_{state}"]), np.abs(df[f"min_{state}"])).to_numpy()


def cycle_table(
    branch: cont.Branch, states: Sequence[str] = ("psi",), name: str | None = None
) -> pd.DataFrame:
    """Amplitude and frequency of the cycles of a branch, in the thesis's units.

    Parameters
    ----------
    branch : Branch
        A cycle branch.
    states : sequence of str
        States whose amplitude ``max |x|`` over the orbit to report; angles
        (``psi``, ``alpha*``) in degrees as ``<state>_deg``, turn slip ``phi``
        in rad/m, displacements in mm as ``<state>_mm``.
    name : str, optional
        Continuation parameter column to keep (default the branch's).

    Returns
    -------
    DataFrame
        Columns: the parameter, ``frequency_hz``, ``period``, ``stable`` and the
        amplitudes.
    """
    df = branch.points
    name = name or branch.parameters[0]
    out = pd.DataFrame({name: df[name].to_numpy()})
    out["period"] = df["period"].to_numpy()
    out["frequency_hz"] = 1.0 / out["period"]
    out["stable"] = df["stable"].to_numpy(dtype=bool)
    for s in states:
        a = _amplitude(df, s)
        if s.startswith("phi"):
            out[s] = a
        elif s.startswith(("psi", "alpha", "gamma")):
            out[f"{s}_deg"] = np.degrees(a)
        else:
            out[f"{s}_mm"] = 1e3 * a
    return out


def _near(df: pd.DataFrame, pt: Mapping[str, float], names, scales) -> bool:
    """Whether ``pt`` lies on the polyline of a curve's points, within its vertex spacing."""
    if not len(df):
        return False
    d = np.zeros(len(df))
    for n, s in zip(names, scales, strict=True):
        d = d + ((df[n].to_numpy() - pt[n]) / s) ** 2
    if len(df) < 2:
        return bool(np.sqrt(d.min()) < 1e-3)
    steps = np.zeros(len(df) - 1)
    for n, s in zip(names, scales, strict=True):
        steps = steps + (np.diff(df[n].to_numpy()) / s) ** 2
    return bool(np.sqrt(d.min()) <= max(np.sqrt(steps.max()), 1e-3))


def _distance(curves, pt: Mapping[str, float], names, scales) -> float:
    """Scaled distance from ``pt`` to the nearest point of any curve (DataFrames of points)."""
    best = np.inf
    for df in curves:
        d = np.zeros(len(df))
        for n, s in zip(names, scales, strict=True):
            d = d + ((df[n].to_numpy() - pt[n]) / s) ** 2
        if len(df):
            best = min(best, float(np.sqrt(d.min())))
    return best


def hopf_curves(
    model: TrailingWheel,
    names: tuple[str, str],
    bounds: Mapping[str, tuple[float, float]],
    seeds: Sequence[float] | None = None,
    grid: tuple[Sequence[float], Sequence[float]] | None = None,
    max_real: np.ndarray | None = None,
    **options,
) -> list[cont.Branch]:
    """All Hopf curves of straight running in two parameters.

    The first parameter is swept at each seed value of the second; every Hopf
    point found that is not already on a computed curve is continued in both
    parameters with :func:`shimmylib.continuation.hopf_curve`.

    Parameters
    ----------
    model : TrailingWheel
    names : (str, str)
        E.g. ``("e", "F_z")``.
    bounds : dict
        ``{name: (lo, hi)}`` for both parameters.
    seeds : sequence of float, optional
        Values of ``names[1]`` at which to look for Hopf points (default: its
        current value, the centre and both ends of its range).
    grid : (array, array), optional
        A coarse grid of both parameters. After the seeds, every change of
        stability along ``names[0]`` on this grid (:func:`stability_grid`) that
        no computed curve passes near is swept as a further seed, so isolated
        unstable islands are not missed.
    max_real : ndarray, optional
        :func:`stability_grid` on ``grid``, when the caller has it already.
    **options
        Passed to :func:`shimmylib.continuation.hopf_curve`.

    Returns
    -------
    list of Branch
        One Hopf curve per connected component met.
    """
    a, b = names
    lo_b, hi_b = bounds[b]
    if seeds is None:
        seeds = [model.params[b], 0.5 * (lo_b + hi_b), lo_b + 0.02 * (hi_b - lo_b),
                 hi_b - 0.02 * (hi_b - lo_b)]  # fmt: skip
    scales = [bounds[a][1] - bounds[a][0], hi_b - lo_b]
    curves: list[cont.Branch] = []
    todo = [float(v) for v in seeds]
    if grid is not None:
        g0 = np.asarray(grid[0], dtype=float)
        g1 = np.asarray(grid[1], dtype=float)
        G = stability_grid(model, names, (g0, g1)) if max_real is None else max_real
    tried: set[int] = set()
    rounds = 0
    while todo:
        v = todo.pop(0)
        hs = hopf_points(model.replace(**{b: float(v)}), a, bounds[a])
        for h in hs:
            if any(_near(c.points, h.params, names, scales) for c in curves):
                continue
            options.setdefault("ds_max", 0.05)
            curves.append(cont.hopf_curve(model, h, names, bounds, **options))
        if not todo and grid is not None and rounds < 6:
            rounds += 1
            tol = 2.0 * max(np.diff(g0).max() / scales[0], np.diff(g1).max() / scales[1])
            for j, vb in enumerate(g1):
                if j in tried:
                    continue
                row = np.sign(np.nan_to_num(G[j], nan=-1.0))
                pts = [{a: 0.5 * (g0[i] + g0[i + 1]), b: vb} for i in np.nonzero(np.diff(row))[0]]
                done = [c.points for c in curves]
                if any(_distance(done, q, names, scales) > tol for q in pts):
                    tried.add(j)
                    todo.append(float(vb))
                    break
    return curves


def stability_grid(
    model: TrailingWheel,
    names: tuple[str, str],
    values: tuple[Sequence[float], Sequence[float]],
) -> np.ndarray:
    """Largest real part of the eigenvalues of straight running on a parameter grid.

    Parameters
    ----------
    model : TrailingWheel
    names : (str, str)
        The two parameters, e.g. ``("e", "F_z")``.
    values : (array, array)
        Grid values of each (SI).

    Returns
    -------
    ndarray, shape (len(values[1]), len(values[0]))
        ``max Re(lambda)`` (1/s); positive where straight running is unstable.
        NaN where the parameters are not admissible.
    """
    v0 = np.asarray(values[0], dtype=float)
    v1 = np.asarray(values[1], dtype=float)
    G0, G1 = np.meshgrid(v0, v1)
    names_all = list(getattr(model, "param_names", model.params))
    Pbase = np.array([model.params[n] for n in names_all])
    P = np.repeat(Pbase[:, None], G0.size, axis=1)
    P[names_all.index(names[0])] = G0.ravel()
    P[names_all.index(names[1])] = G1.ravel()
    out = np.full(G0.size, np.nan)
    if hasattr(model, "admissible"):  # batched over parameter vectors (generated models)
        ok = model.admissible(P)
        if ok.any():
            X = np.repeat(model.equilibrium[:, None], int(ok.sum()), axis=1)
            lam = np.linalg.eigvals(model.jac_batch(X, P[:, ok]))
            out[ok] = lam.real.max(axis=1)
    else:
        x0 = model.equilibrium
        for k in range(G0.size):
            p = dict(zip(names_all, P[:, k], strict=True))
            try:
                out[k] = np.linalg.eigvals(model.jac(x0, p)).real.max()
            except ValueError:
                pass
    return out.reshape(G0.shape)


def positive_peaks(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the positive local maxima of a sampled signal (parabolic fit)."""
    y = np.asarray(y)
    i = np.nonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (y[1:-1] > 0))[0] + 1
    ym, y0, yp = y[i - 1], y[i], y[i + 1]
    den = ym - 2 * y0 + yp
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(den != 0, 0.5 * (ym - yp) / den, 0.0)
    dt = t[1] - t[0]
    return t[i] + d * dt, y0 - 0.25 * (ym - yp) * d
