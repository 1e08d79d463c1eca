"""Figures of chapter 5: bifurcation diagrams in e, stability maps, time histories.

Conventions of the thesis: stable solutions solid, unstable dashed; Hopf
points as squares, the pitchfork as a right-pointing triangle and the fold of
cycles (cyclic fold) as an upward triangle; grey areas are unstable straight
running, solid Hopf curves for zeta_s = 0 and dashed ones for zeta_s = 0.02.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import matplotlib.pyplot as plt
import numpy as np

from ..analysis.bifurcation import cycle_table
from ..continuation import Branch, SpecialPoint

__all__ = [
    "THESIS_MARKERS",
    "mark",
    "plot_amplitude",
    "plot_equilibria",
    "plot_frequency",
    "plot_hopf_curves",
    "shade_unstable",
    "styled_line",
]

#: marker styles of the thesis's figures, by special-point kind
THESIS_MARKERS: dict[str, dict] = {
    "BP": dict(marker=">", ms=8, mfc="white", mec="k"),
    "H": dict(marker="s", ms=6, mfc="white", mec="k"),
    "LPC": dict(marker="^", ms=7, mfc="white", mec="k"),
}


def styled_line(
    ax: plt.Axes,
    x: np.ndarray,
    y: np.ndarray,
    stable: np.ndarray,
    *,
    color: str = "k",
    label: str | None = None,
    lw: float = 1.4,
) -> None:
    """Draw ``y(x)`` solid where ``stable`` and dashed elsewhere (pieces share end points)."""
    x, y = np.asarray(x), np.asarray(y)
    stable = np.asarray(stable, dtype=bool)
    start = 0
    for i in range(1, len(x) + 1):
        if i == len(x) or stable[i] != stable[start]:
            sl = slice(start, min(i + 1, len(x)))
            ax.plot(x[sl], y[sl], color=color, lw=lw, ls="-" if stable[start] else "--")
            start = i
    if label is not None:  # the legend shows the colour, solid
        ax.plot([], [], color=color, lw=lw, label=label)


def mark(ax: plt.Axes, kind: str, x: float, y: float, color: str = "k") -> None:
    """Draw one special point with the thesis's marker for ``kind``."""
    st = dict(THESIS_MARKERS.get(kind, dict(marker="o", ms=6, mfc="white")))
    st["mec"] = color
    ax.plot([x], [y], ls="none", zorder=6, **st)


def plot_equilibria(
    ax: plt.Axes,
    branch: Branch,
    state: str = "psi",
    *,
    color: str = "k",
    label: str | None = None,
    xscale: float = 1.0,
    kinds: Iterable[str] = ("BP", "H"),
) -> None:
    """An equilibrium branch: ``state`` in degrees against the parameter, special points marked."""
    df = branch.points
    name = branch.parameters[0]
    x = xscale * df[name].to_numpy()
    y = np.degrees(df[state].to_numpy())
    styled_line(ax, x, y, df["stable"].to_numpy(), color=color, label=label)
    for sp in branch.special:
        if sp.kind in kinds and sp.index >= 0:
            mark(ax, sp.kind, x[sp.index], y[sp.index], color)


def plot_amplitude(
    ax: plt.Axes,
    branch: Branch,
    state: str = "psi",
    *,
    color: str = "k",
    label: str | None = None,
    xscale: float = 1.0,
    hopf: Sequence[SpecialPoint] = (),
    zero_line: bool = True,
) -> None:
    """Limit-cycle amplitude ``max |state|`` (deg, or rad/m for turn slip) against the parameter.

    Hopf points in ``hopf`` are marked (squares) on the zero line and the folds
    of cycles of the branch (upward triangles). With ``zero_line`` the
    equilibrium at zero is drawn between and beyond the Hopf points, solid
    where straight running is stable (from the branch's Hopf points only, so
    pass the equilibrium branch's Hopf points).
    """
    tab = cycle_table(branch, [state])
    name = branch.parameters[0]
    col = [c for c in tab.columns if c.startswith(state)][0]
    x = xscale * tab[name].to_numpy()
    y = tab[col].to_numpy()
    styled_line(ax, x, y, tab["stable"].to_numpy(), color=color, label=label)
    for sp in branch.special:
        if sp.kind == "LPC" and sp.index >= 0:
            mark(ax, "LPC", x[sp.index], y[sp.index], color)
    for h in hopf:
        mark(ax, "H", xscale * h.params[name], 0.0, color)


def plot_frequency(
    ax: plt.Axes,
    branch: Branch,
    *,
    color: str = "k",
    label: str | None = None,
    xscale: float = 1.0,
    hopf: Sequence[SpecialPoint] = (),
) -> None:
    """Frequency (Hz) of the cycles of a branch; Hopf points at ``omega / 2 pi``."""
    tab = cycle_table(branch, [])
    name = branch.parameters[0]
    x = xscale * tab[name].to_numpy()
    styled_line(ax, x, tab["frequency_hz"].to_numpy(), tab["stable"].to_numpy(), color=color,
                label=label)  # fmt: skip
    for h in hopf:
        mark(ax, "H", xscale * h.params[name], h.data["omega"] / (2 * np.pi), color)


def shade_unstable(
    ax: plt.Axes,
    values: tuple[np.ndarray, np.ndarray],
    max_real: np.ndarray,
    *,
    xscale: float = 1.0,
    yscale: float = 1.0,
    color: str = "0.8",
) -> None:
    """Grey where ``max_real > 0`` on a grid of ``stability_grid`` (analysis.bifurcation)."""
    X, Y = np.meshgrid(xscale * np.asarray(values[0]), yscale * np.asarray(values[1]))
    Z = np.where(np.isfinite(max_real), max_real, -1.0)
    ax.contourf(X, Y, Z, levels=[0.0, np.inf], colors=[color], zorder=0)


def plot_hopf_curves(
    ax: plt.Axes,
    curves: Iterable[Branch],
    *,
    color: str = "k",
    ls: str = "-",
    label: str | None = None,
    xscale: float = 1.0,
    yscale: float = 1.0,
    lw: float = 1.4,
) -> None:
    """Hopf curves in a parameter plane (one line per curve)."""
    for k, c in enumerate(curves):
        a, b = c.parameters
        df = c.points
        ax.plot(xscale * df[a], yscale * df[b], color=color, ls=ls, lw=lw,
                label=label if k == 0 else None)  # fmt: skip
