"""Plots of chapter 3: shimmy energy, zero-energy polar plots, motion and power.

Thin matplotlib helpers; all numbers come from :mod:`shimmylib.energy`.
Colours follow the thesis: red where energy flows from the forward motion into
the lateral/yaw motion (positive power), green where it flows back.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np

__all__ = [
    "GAIN",
    "LOSS",
    "plot_contact_line_snapshot",
    "plot_energy_frequency_response",
    "plot_motion_and_power",
    "plot_zero_energy_polar",
]

#: fill colour of positive power (energy into lateral/yaw motion)
GAIN = "tab:red"
#: fill colour of negative power (energy back into forward motion)
LOSS = "tab:green"


def plot_energy_frequency_response(
    ax: plt.Axes,
    a_over_lambda: np.ndarray,
    curves: dict[str, np.ndarray],
    lambda0_a: float | None = None,
    ylim: tuple[float, float] = (-0.5, 0.5),
) -> plt.Axes:
    """Shimmy energy against the normalised frequency ``a/lambda`` (Fig. 3.2 style).

    Parameters
    ----------
    ax : matplotlib Axes
    a_over_lambda : array
        Abscissa (log scale).
    curves : dict
        Label -> energy (J) on ``a_over_lambda``.
    lambda0_a : float, optional
        Critical wavelength over ``a``; marked with a vertical line at ``1/lambda0_a``.
    ylim : (float, float)
        Energy axis range (J).
    """
    for label, W in curves.items():
        ax.semilogx(a_over_lambda, W, label=label)
    ax.axhline(0.0, color="k", lw=0.6)
    if lambda0_a is not None:
        ax.axvline(1.0 / lambda0_a, color="k", ls=":", lw=1)
        ax.annotate(
            r"$\lambda_0$",
            (1.0 / lambda0_a, ylim[1] * 0.85),
            xytext=(4, 0),
            textcoords="offset points",
        )
    ax.text(0.98, 0.96, r"forward $\to$ lateral/yaw ($W>0$)", transform=ax.transAxes,
            ha="right", va="top", fontsize=8)  # fmt: skip
    ax.text(0.98, 0.04, r"lateral/yaw $\to$ forward ($W<0$)", transform=ax.transAxes,
            ha="right", va="bottom", fontsize=8)  # fmt: skip
    ax.set_xlim(a_over_lambda.min(), a_over_lambda.max())
    ax.set_ylim(*ylim)
    ax.set_xlabel(r"normalised frequency $a/\lambda$ [-]")
    ax.set_ylabel("shimmy energy [J]")
    ax.legend(loc="lower left")
    return ax


def plot_zero_energy_polar(
    ax: plt.Axes,
    boundaries: Sequence,
    labels: Sequence[str],
    styles: Sequence[dict] | None = None,
    marker: tuple[float, float] | None = None,
    rmax: float = 1.0,
) -> plt.Axes:
    """Zero-energy boundaries in the polar plane (Figs 3.3, 6.4-6.6 style).

    Parameters
    ----------
    ax : matplotlib polar Axes
    boundaries : sequence of ZeroEnergyBoundary
    labels : sequence of str
    styles : sequence of dict, optional
        Line keyword arguments per boundary.
    marker : (eta, xi), optional
        A point to mark (circle with a cross), eta in m/rad, xi in rad.
    rmax : float
        Radial limit (m/rad).
    """
    styles = styles or [{} for _ in boundaries]
    for b, label, st in zip(boundaries, labels, styles, strict=True):
        first = True
        for xi, eta in b.curves():
            ax.plot(xi, eta, label=label if first else None, **st)
            first = False
    if marker is not None:
        eta, xi = marker
        ax.plot([xi], [eta], marker="o", mfc="none", mec="k", ms=9, ls="none")
        ax.plot([xi], [eta], marker="x", color="k", ms=7, ls="none")
    ax.set_rmax(rmax)
    ax.set_rlabel_position(90)
    ax.set_xlabel(r"$\xi$ (angle), $\eta$ [m/rad] (radius)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    return ax


def _shade(ax: plt.Axes, x: np.ndarray, P: np.ndarray) -> None:
    ax.plot(x, P, color="k", lw=0.8)
    ax.fill_between(x, P, 0, where=P >= 0, color=GAIN, alpha=0.6, interpolate=True, lw=0)
    ax.fill_between(x, P, 0, where=P <= 0, color=LOSS, alpha=0.6, interpolate=True, lw=0)
    ax.axhline(0.0, color="k", lw=0.5)


def _arrows(ax, x, start, end, every):
    for i in range(0, x.size, every):
        d = end[i] - start[i]
        if abs(d) > 1e-12:
            ax.annotate("", xy=(x[i], end[i]), xytext=(x[i], start[i]),
                        arrowprops=dict(arrowstyle="->", color="tab:blue", lw=0.8))  # fmt: skip


def plot_motion_and_power(
    resp,
    a: float,
    fig: plt.Figure | None = None,
    arrows: int = 16,
    ylims: dict[str, float] | None = None,
) -> plt.Figure:
    """Motion, contact line, forces and power over one period (Figs 3.6-3.7 style).

    Four panels against ``x/lambda``: lateral motion of the wheel centre
    (solid) and of the contact-line centre (dashed) with arrows for the
    force on the wheel (they point from the wheel to the contact line, since
    ``Fy`` is proportional to the offset); the lateral power with positive
    and negative areas shaded; the same for yaw (contact-line angle, moment).

    Parameters
    ----------
    resp : PeriodicResponse
        With the contact line (``y1``, ``y2``), e.g. the Von Schlippe tyre.
    a : float
        Half contact length (m): the contact-line angle is ``(y1 - y2)/(2a)``.
    fig : matplotlib Figure, optional
    arrows : int
        Number of force/moment arrows per period.
    ylims : dict, optional
        Symmetric axis limits by panel: ``"y"`` (mm), ``"P_y"`` (W), ``"psi"``
        (deg), ``"P_z"`` (W); default: the power axes symmetric around the data.
    """
    if resp.y1 is None:
        raise ValueError("the response has no contact line (y1, y2) to draw")
    fig = fig or plt.figure(figsize=(7.0, 7.5))
    axs = fig.subplots(4, 1, sharex=True)
    # close the period for drawing
    x = np.append(resp.x_over_lambda, 1.0)

    def c(v):
        return np.append(v, v[0])

    yc = 0.5 * (resp.y1 + resp.y2)
    beta = (resp.y1 - resp.y2) / (2.0 * a)
    every = max(1, resp.t.size // arrows)
    ax = axs[0]
    ax.plot(x, c(resp.y_w) * 1e3, "k-", label="wheel centre")
    ax.plot(x, c(yc) * 1e3, "k--", label="contact line (centre)")
    _arrows(ax, x, c(resp.y_w) * 1e3, c(yc) * 1e3, every)
    ax.set_ylabel(r"$y$ [mm]")
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title(rf"$\lambda = {resp.wavelength / a:.0f}a$;  $W = {resp.W:.4g}$ J")
    _shade(axs[1], x, c(resp.P_y))
    axs[1].set_ylabel(r"$P_y$ [W]")
    axs[1].text(0.01, 0.92, rf"$W_y = \int F_y \dot y_w\,dt = {resp.W_y:.4g}$ J",
                transform=axs[1].transAxes, va="top", fontsize=8)  # fmt: skip
    ax = axs[2]
    ax.plot(x, np.degrees(c(resp.psi)), "k-", label="wheel")
    ax.plot(x, np.degrees(c(beta)), "k--", label="contact line")
    _arrows(ax, x, np.degrees(c(resp.psi)), np.degrees(c(beta)), every)
    ax.set_ylabel(r"$\psi$ [deg]")
    ax.legend(loc="upper right", fontsize=7)
    _shade(axs[3], x, c(resp.P_z))
    axs[3].set_ylabel(r"$P_z$ [W]")
    axs[3].text(0.01, 0.92, rf"$W_z = \int M_z \dot\psi\,dt = {resp.W_z:.4g}$ J",
                transform=axs[3].transAxes, va="top", fontsize=8)  # fmt: skip
    axs[3].set_xlabel(r"normalised distance $x/\lambda$ [-]")
    axs[3].set_xlim(0, 1)
    for ax in axs[1::2]:
        m = np.abs(ax.get_ylim()).max()
        ax.set_ylim(-m, m)
    for key, ax in zip(("y", "P_y", "psi", "P_z"), axs, strict=True):
        if ylims and key in ylims:
            ax.set_ylim(-ylims[key], ylims[key])
    fig.align_ylabels(axs)
    return fig


def plot_contact_line_snapshot(
    ax: plt.Axes,
    paths: Sequence[dict],
    a: float,
    title: str = "",
    show: str = "offset",
) -> plt.Axes:
    """The wheel and its contact line at one instant (Fig. 3.5 style).

    Parameters
    ----------
    ax : matplotlib Axes
    paths : sequence of dict
        Per wavelength: ``"x"`` (road distance of the leading-point path,
        m, relative to the wheel centre), ``"y"`` (its lateral position),
        ``"y1"``, ``"y2"`` (leading and aft point now), ``"y_w"``,
        ``"psi_scaled"`` (wheel yaw angle divided by the lateral scale, 1/m),
        ``"label"``, ``"color"``. Lateral positions may be normalised; the same
        scale applies to all.
    a : float
        Half contact length (m): leading point at ``x = a``, aft at ``-a``.
    title : str
    show : {"offset", "angle"}
        Mark the lateral offset of the contact-line centre from the wheel
        centre (what the force follows) or extend the contact line to show its
        angle to the wheel plane (what the moment follows).
    """
    L = 3.0
    for k, p in enumerate(paths):
        col = p.get("color")
        ax.plot(p["x"] / a, p["y"], ls=":", color=col, lw=1)
        ax.plot([1.0, -1.0], [p["y1"], p["y2"]], "-", color=col, lw=2.5, label=p["label"])
        slope = p["psi_scaled"] * a
        ax.plot([-L, L], [p["y_w"] - L * slope, p["y_w"] + L * slope], "k-", lw=0.8,
                label="wheel plane" if k == 0 else None)  # fmt: skip
        if show == "offset":
            yc = 0.5 * (p["y1"] + p["y2"])
            ax.annotate("", xy=(0.0, yc), xytext=(0.0, p["y_w"]),
                        arrowprops=dict(arrowstyle="->", color=col, lw=1.2))  # fmt: skip
        else:
            d = 0.5 * (p["y1"] - p["y2"])  # per unit x/a
            yc = 0.5 * (p["y1"] + p["y2"])
            ax.plot([-L, L], [yc - L * d, yc + L * d], "--", color=col, lw=0.8)
    ax.set_xlabel(r"$x/a$ (wheel centre at 0, moving right)")
    ax.set_ylabel("normalised lateral position")
    ax.set_title(title)
    ax.legend(fontsize=7, loc="best")
    return ax
