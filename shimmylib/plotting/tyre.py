"""Plots of steady-state tyre characteristics (Magic Formula, Figs 4.1, 4.5)."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np

from ..tyres.magic_formula import magic_formula

__all__ = ["plot_mf_side_slip", "plot_mf_turn_slip", "style_axis"]


def style_axis(ax, xlabel, ylabel, xlim=None, ylim=None, xticks=None, yticks=None):
    """Labels, limits, ticks and a light grid, as on the thesis's figures."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if xlim is not None:
        ax.set_xlim(*xlim)
    if ylim is not None:
        ax.set_ylim(*ylim)
    if xticks is not None:
        ax.set_xticks(xticks)
    if yticks is not None:
        ax.set_yticks(yticks)
    ax.grid(True, color="0.85", lw=0.6)


def plot_mf_side_slip(
    F_z_values: Sequence[float] = (2000.0, 4000.0, 6000.0),
    *,
    phi: float = 0.0,
    params=None,
    axes=None,
    alpha_deg: np.ndarray | None = None,
    **mf_options,
):
    """Fy [kN] and Mz [N m] against side slip [deg] for several loads (Fig. 4.1).

    Returns the figure and the two axes.
    """
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
    fig = axes[0].figure
    a_deg = np.linspace(-20, 20, 801) if alpha_deg is None else alpha_deg
    for Fz in F_z_values:
        Fy, Mz = magic_formula(np.deg2rad(a_deg), Fz, phi, params, **mf_options)
        label = f"$F_z$ = {Fz / 1000:g} kN"
        axes[0].plot(a_deg, Fy / 1000, label=label)
        axes[1].plot(a_deg, Mz, label=label)
    style_axis(axes[0], "", "$F_y$ [kN]", (-20, 20), (-6, 6), yticks=[-6, -3, 0, 3, 6])
    style_axis(
        axes[1],
        r"$\alpha$ [deg]",
        "$M_z$ [N m]",
        (-20, 20),
        (-150, 150),
        xticks=[-20, -10, 0, 10, 20],
        yticks=[-150, -75, 0, 75, 150],
    )
    axes[0].legend(loc="lower right", fontsize="small")
    return fig, axes


def plot_mf_turn_slip(
    F_z: float = 4000.0,
    *,
    phi_values: Sequence[float] = tuple(range(-1, 8)),
    alpha_deg_values: Sequence[float] = (-4.0, 0.0, 4.0, 8.0),
    params=None,
    axes=None,
    **mf_options,
):
    """Fy and Mz against side slip at several turn slips, and against turn slip
    at several side slips (Fig. 4.5). Pure side slip and pure turn slip in black.

    Returns the figure and the 2 x 2 axes.
    """
    if axes is None:
        fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    fig = axes[0, 0].figure
    a_deg = np.linspace(-20, 20, 801)
    cmap = plt.get_cmap("viridis")
    for i, ph in enumerate(phi_values):
        Fy, Mz = magic_formula(np.deg2rad(a_deg), F_z, ph, params, **mf_options)
        kw = (
            {"color": "k", "lw": 2.0, "zorder": 3}
            if ph == 0
            else {"color": cmap(i / max(len(phi_values) - 1, 1)), "lw": 1.0}
        )
        axes[0, 0].plot(a_deg, Fy / 1000, label=rf"$\varphi$ = {ph:g}", **kw)
        axes[1, 0].plot(a_deg, Mz, **kw)
    phi = np.linspace(-1, 7, 801)
    for i, ad in enumerate(alpha_deg_values):
        Fy, Mz = magic_formula(np.deg2rad(ad), F_z, phi, params, **mf_options)
        kw = (
            {"color": "k", "lw": 2.0, "zorder": 3}
            if ad == 0
            else {"color": plt.get_cmap("plasma")(i / len(alpha_deg_values)), "lw": 1.0}
        )
        axes[0, 1].plot(phi, Fy / 1000, label=rf"$\alpha$ = {ad:g} deg", **kw)
        axes[1, 1].plot(phi, Mz, **kw)
    ticks_a = [-20, -10, 0, 10, 20]
    style_axis(axes[0, 0], r"$\alpha$ [deg]", "$F_y$ [kN]", (-20, 20), (-4, 4), ticks_a)
    style_axis(axes[1, 0], r"$\alpha$ [deg]", "$M_z$ [N m]", (-20, 20), (-300, 300), ticks_a)
    style_axis(axes[0, 1], r"$\varphi$ [rad/m]", "$F_y$ [kN]", (-1, 7), (-4, 4), [0, 2, 4, 6])
    style_axis(axes[1, 1], r"$\varphi$ [rad/m]", "$M_z$ [N m]", (-1, 7), (-100, 300), [0, 2, 4, 6])
    axes[0, 0].legend(fontsize="x-small", ncol=3, title=r"$\varphi$ [rad/m]", loc="lower right")
    axes[0, 1].legend(fontsize="x-small", loc="lower right")
    fig.tight_layout()
    return fig, axes
