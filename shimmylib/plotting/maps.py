"""Stability maps of a model in two parameters (:class:`shimmylib.StabilityMap`).

Draws what :func:`shimmylib.stability_map` computed and nothing more: the
unstable region from its eigenvalue grid, shaded; its Hopf and divergence
curves; its special points. Axis scales convert SI at the edge (e.g.
``xscale=1e3`` for mm, ``yscale=3.6`` for km/h).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .shimmy import shade_unstable

__all__ = ["SPECIAL_MARKERS", "plot_stability_map"]

#: marker style by special-point kind (turning points by their prefix)
SPECIAL_MARKERS: dict[str, dict] = {
    "GH": dict(marker="*", ms=10, mfc="tab:red", mec="k"),
    "BT": dict(marker="D", ms=7, mfc="tab:orange", mec="k"),
    "ZH": dict(marker="P", ms=8, mfc="tab:purple", mec="k"),
    "min": dict(marker="v", ms=7, mfc="white", mec="k"),
    "max": dict(marker="^", ms=7, mfc="white", mec="k"),
}


def plot_stability_map(
    smap,
    ax: plt.Axes | None = None,
    *,
    xscale: float = 1.0,
    yscale: float = 1.0,
    xlabel: str | None = None,
    ylabel: str | None = None,
    color: str = "k",
    shade: str = "0.8",
    special: bool = True,
) -> plt.Axes:
    """Shade the unstable region of a stability map, draw its boundaries and special points.

    Parameters
    ----------
    smap : StabilityMap
        From :func:`shimmylib.stability_map`.
    ax : Axes, optional
    xscale, yscale : float
        Factors from SI to the axis units.
    xlabel, ylabel : str, optional
        Default: the parameter names (SI).
    color, shade : str
        Line colour of the curves, fill colour of the unstable region.
    special : bool
        Mark the special points (GH, BT, ZH, turning points).

    Returns
    -------
    Axes
    """
    ax = ax or plt.gca()
    a, b = smap.names
    ga, gb, G = smap.grid
    shade_unstable(ax, (ga, gb), G, xscale=xscale, yscale=yscale, color=shade)
    for k, h in enumerate(smap.hopf):
        ax.plot(xscale * h.points[a], yscale * h.points[b], color=color, lw=1.4,
                label="Hopf" if k == 0 else None)  # fmt: skip
    for k, d in enumerate(smap.divergence):
        ax.plot(xscale * d[a], yscale * d[b], color=color, lw=1.4, ls="--",
                label="divergence" if k == 0 else None)  # fmt: skip
    if special and len(smap.special):
        for _, row in smap.special.iterrows():
            style = SPECIAL_MARKERS.get(row["kind"], SPECIAL_MARKERS.get(row["kind"][:3]))
            if style is not None:
                ax.plot(xscale * row[a], yscale * row[b], ls="none", zorder=5, **style)
    ax.set_xlim(xscale * np.asarray(smap.bounds[a]))
    ax.set_ylim(yscale * np.asarray(smap.bounds[b]))
    ax.set_xlabel(xlabel or a)
    ax.set_ylabel(ylabel or b)
    return ax
