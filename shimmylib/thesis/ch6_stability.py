"""Stability maps of chapter 6 (Figs 6.12-6.14): Hopf curves, grids and analytic boundaries.

Thin helpers over :mod:`shimmylib.thesis.chapter5`: the
trailing wheel with lateral flexibility is built for mct or mctr with some
parameters changed, every Hopf curve met in a parameter window is continued
in two parameters, and the largest real part of the eigenvalues on a grid
gives the grey (unstable) area. The analytic straight-tangent boundaries drawn
dashed in Fig. 6.12 are those of chapter 2
(:func:`shimmylib.analysis.linear.analytic_boundary_values`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from .. import continuation as cont
from .chapter5 import hopf_curves, shimmy_model, stability_grid

__all__ = ["crossings", "hopf_map"]


def hopf_map(
    tyre: str,
    names: tuple[str, str],
    bounds: Mapping[str, tuple[float, float]],
    seeds: Sequence[float],
    grid: tuple[npt.ArrayLike, npt.ArrayLike] | None = None,
    options: Mapping[str, float] | None = None,
    **values: float,
) -> tuple[list[cont.Branch], np.ndarray | None]:
    """Hopf curves (and optionally the unstable-area grid) of the laterally flexible wheel.

    Parameters
    ----------
    tyre : {"mct", "mctr", ...}
    names : (str, str)
        The two parameters, e.g. ``("e", "k_psi")`` (SI).
    bounds : dict
        Window of both parameters.
    seeds : sequence of float
        Values of ``names[1]`` at which ``names[0]`` is swept for Hopf points.
    grid : (array, array), optional
        Grid values of both parameters for :func:`stability_grid`.
    options : dict, optional
        Passed to :func:`shimmylib.continuation.hopf_curve` (e.g. ``ds_max``).
    **values : float
        Fixed parameters (SI), e.g. ``V=150 / 3.6, zeta_s=0.02``.

    Returns
    -------
    (list of Branch, ndarray or None)
        The Hopf curves and ``max Re(lambda)`` on the grid (rows ``names[1]``).
    """
    start = dict(values)
    start.setdefault(names[0], 0.5 * sum(bounds[names[0]]))
    model = shimmy_model(tyre, True, **start)
    curves = hopf_curves(model, names, bounds, seeds=seeds, **dict(options or {}))
    G = stability_grid(model, names, grid) if grid is not None else None
    return curves, G


def crossings(curve: cont.Branch, names: tuple[str, str], level: float) -> np.ndarray:
    """Values of ``names[0]`` where a Hopf curve crosses ``names[1] = level`` (linear)."""
    df = curve.points
    a = df[names[0]].to_numpy()
    b = df[names[1]].to_numpy() - level
    out = []
    for i in range(len(b) - 1):
        if b[i] == 0.0:
            out.append(a[i])
        elif b[i] * b[i + 1] < 0:
            t = b[i] / (b[i] - b[i + 1])
            out.append(a[i] + t * (a[i + 1] - a[i]))
    return np.asarray(out)
