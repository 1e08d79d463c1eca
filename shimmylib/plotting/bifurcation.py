"""Bifurcation diagrams of continuation branches (matplotlib).

Stable parts are drawn solid, unstable parts dashed, and special points are
marked: pitchfork/branch point with a triangle, Hopf with a square, fold of
cycles with a circle (``MARKERS`` lists all kinds and may be changed).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..continuation import Branch

__all__ = ["MARKERS", "amplitude", "plot_branch", "plot_branches"]

MARKERS: dict[str, dict] = {
    "BP": dict(marker="^", ms=8, mfc="white", mec="k"),
    "H": dict(marker="s", ms=7, mfc="k", mec="k"),
    "LPC": dict(marker="o", ms=7, mfc="white", mec="k"),
    "LP": dict(marker="D", ms=6, mfc="white", mec="k"),
    "PD": dict(marker="v", ms=8, mfc="k", mec="k"),
    "NS": dict(marker="p", ms=8, mfc="white", mec="k"),
    "GH": dict(marker="*", ms=11, mfc="k", mec="k"),
    "BT": dict(marker="X", ms=8, mfc="k", mec="k"),
    "ZH": dict(marker="h", ms=8, mfc="white", mec="k"),
    "CP": dict(marker="P", ms=8, mfc="k", mec="k"),
    "LPPD": dict(marker="<", ms=8, mfc="white", mec="k"),
    "PDNS": dict(marker=">", ms=8, mfc="white", mec="k"),
    "LPNS": dict(marker="d", ms=8, mfc="k", mec="k"),
    "NSNS": dict(marker="8", ms=8, mfc="k", mec="k"),
    "R1": dict(marker="1", ms=10, mfc="k", mec="k"),
    "R2": dict(marker="2", ms=10, mfc="k", mec="k"),
    "R3": dict(marker="3", ms=10, mfc="k", mec="k"),
    "R4": dict(marker="4", ms=10, mfc="k", mec="k"),
    "UZ": dict(marker=".", ms=6, mfc="k", mec="k"),
}


def amplitude(branch: Branch, states: str | Sequence[str], scale: float = 1.0) -> np.ndarray:
    """max |x_i| over the chosen states: from the cycle extrema, or |x| for equilibria."""
    states = [states] if isinstance(states, str) else list(states)
    df = branch.points
    cols = []
    for s in states:
        if f"max_{s}" in df:
            cols.append(np.maximum(np.abs(df[f"max_{s}"]), np.abs(df[f"min_{s}"])))
        elif s in df:
            cols.append(np.abs(df[s]))
        else:
            raise KeyError(f"branch has no state {s!r}; states: {', '.join(branch.states)}")
    return scale * np.max(np.vstack(cols), axis=0)


def _values(branch: Branch, spec, scale: float) -> np.ndarray:
    df = branch.points
    if callable(spec):
        return scale * np.asarray(spec(df), dtype=float)
    if spec in df:
        return scale * df[spec].to_numpy(dtype=float)
    raise KeyError(f"no column {spec!r} in the branch points")


def plot_branch(
    branch: Branch,
    x: str | None = None,
    y: str | Callable[[pd.DataFrame], np.ndarray] | None = None,
    *,
    amplitude_of: str | Sequence[str] | None = None,
    ax: plt.Axes | None = None,
    xscale: float = 1.0,
    yscale: float = 1.0,
    color: str = "k",
    label: str | None = None,
    kinds: Iterable[str] | None = None,
    annotate: bool = False,
    lw: float = 1.5,
) -> plt.Axes:
    """Draw one branch: stable solid, unstable dashed, special points marked.

    Parameters
    ----------
    branch : Branch
    x : str, optional
        Column on the horizontal axis (default: the first continuation parameter).
    y : str or callable, optional
        Column (or ``f(points) -> values``) on the vertical axis.  Default: the
        second parameter for two-parameter curves, else the first state.
    amplitude_of : str or list of str, optional
        Plot ``max |x_i|`` over these states instead of ``y`` (cycle extrema).
    ax : Axes, optional
    xscale, yscale : float
        Unit factors (e.g. 3.6 for m/s -> km/h, 180/pi for rad -> deg).
    color, label, lw
        Line style.
    kinds : iterable of str, optional
        Special kinds to mark (default all but "UZ").
    annotate : bool
        Write the kind next to each marker.
    """
    if ax is None:
        _, ax = plt.subplots()
    x = x or branch.parameters[0]
    if amplitude_of is not None:
        yv = amplitude(branch, amplitude_of, yscale)
    else:
        if y is None:
            y = branch.parameters[1] if len(branch.parameters) > 1 else branch.states[0]
        yv = _values(branch, y, yscale)
    xv = _values(branch, x, xscale)
    stable = branch.points["stable"].to_numpy(dtype=bool)
    # Split where stability changes; neighbouring pieces share their end point.
    start = 0
    first = True
    for i in range(1, len(xv) + 1):
        if i == len(xv) or stable[i] != stable[start]:
            sl = slice(start, min(i + 1, len(xv)))
            ax.plot(
                xv[sl],
                yv[sl],
                color=color,
                lw=lw,
                ls="-" if stable[start] else "--",
                label=label if first else None,
            )
            first = False
            start = i
    kinds = set(MARKERS) - {"UZ"} if kinds is None else set(kinds)
    for sp in branch.special:
        if sp.kind not in kinds or sp.index < 0:
            continue
        st = MARKERS.get(sp.kind, dict(marker="o"))
        ax.plot(xv[sp.index], yv[sp.index], ls="none", zorder=5, **st)
        if annotate:
            ax.annotate(
                sp.kind,
                (xv[sp.index], yv[sp.index]),
                textcoords="offset points",
                xytext=(5, 5),
                fontsize=8,
            )
    ax.set_xlabel(x)
    if amplitude_of is not None:
        names = [amplitude_of] if isinstance(amplitude_of, str) else list(amplitude_of)
        ax.set_ylabel("max |" + ", ".join(names) + "|")
    elif isinstance(y, str):
        ax.set_ylabel(y)
    return ax


def plot_branches(branches: Iterable[Branch], ax: plt.Axes | None = None, **kwargs) -> plt.Axes:
    """Draw several branches on one axes (same keyword arguments as plot_branch)."""
    if ax is None:
        _, ax = plt.subplots()
    for br in branches:
        plot_branch(br, ax=ax, **kwargs)
    return ax
