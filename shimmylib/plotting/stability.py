"""Stability charts of the trailing wheel (Figs. 2.9-2.13)."""

from __future__ import annotations

from collections.abc import Mapping

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Circle, FancyArrowPatch, Rectangle

from ..analysis.linear import EigenvalueMap, analytic_boundary_values, eigenvalues
from ..units import to_kN

__all__ = [
    "draw_trailing_wheel",
    "plot_analytic_lateral_boundaries",
    "plot_stability_line",
    "plot_eigenvalue_map",
]

_GREY = ListedColormap(["white", "0.72"])
_AXIS = {
    "e": ("mechanical trail $e$ [m]", 1.0),
    "V": ("forward velocity $V$ [km/h]", 3.6),
    "k_psi": (r"yaw stiffness $k_\psi$ [kNm/rad]", 1e-3),
    "k_y": ("lateral stiffness $k_y$ [kN/m]", 1e-3),
}


def _axis(name: str) -> tuple[str, float]:
    return _AXIS.get(name, (name, 1.0))


def plot_eigenvalue_map(
    smap: EigenvalueMap,
    ax: plt.Axes | None = None,
    boundaries: Mapping[str, np.ndarray | float] | None = None,
    title: str | None = None,
) -> plt.Axes:
    """Shade the unstable part of a :class:`~shimmylib.analysis.linear.EigenvalueMap` grey.

    Parameters
    ----------
    smap : EigenvalueMap
        Result of :func:`shimmylib.analysis.linear.eigenvalue_map`.
    ax : Axes, optional
    boundaries : mapping, optional
        Analytic boundaries drawn as dashed lines: a scalar is a vertical
        line at that ``x`` (SI), an array (same length as ``smap.x``) a curve
        ``y(x)`` (SI).
    title : str, optional
    """
    ax = ax if ax is not None else plt.gca()
    xl, xs = _axis(smap.x_name)
    yl, ys = _axis(smap.y_name)
    ax.pcolormesh(
        smap.x * xs,
        smap.y * ys,
        (~smap.stable).astype(float),
        cmap=_GREY,
        vmin=0,
        vmax=1,
        shading="nearest",
        rasterized=True,
    )
    ax.contour(smap.x * xs, smap.y * ys, smap.max_real, levels=[0.0], colors="k", linewidths=0.8)
    for name, val in (boundaries or {}).items():
        val = np.asarray(val, dtype=float)
        if val.ndim == 0:
            ax.axvline(float(val) * xs, color="tab:red", ls="--", lw=1.0, label=name)
        else:
            ax.plot(smap.x * xs, val * ys, color="tab:red", ls="--", lw=1.0, label=name)
    ax.set_xlim(smap.x[0] * xs, smap.x[-1] * xs)
    ax.set_ylim(smap.y[0] * ys, smap.y[-1] * ys)
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    if title:
        ax.set_title(title, fontsize="medium")
    return ax


def plot_stability_line(
    e: np.ndarray,
    params: Mapping[str, float] | None = None,
    tyre: str = "straight_tangent",
    fig: plt.Figure | None = None,
    **fixed: float,
) -> tuple[plt.Figure, np.ndarray]:
    """Fig. 2.10: stability along the mechanical trail, yaw only.

    Top: the ``e`` axis coloured by the computed character of the least
    stable mode (stable, oscillatory unstable, divergent unstable), with
    the analytic boundaries of eq. 2.29 marked. Bottom: the largest real part
    of the eigenvalues (1/s).
    """
    lam = eigenvalues(tyre, False, params, e=e, **fixed)
    lead = lam[..., 0]
    unstable = lead.real > 0
    oscill = np.abs(lead.imag) > 1e-9 * np.abs(lam).max(axis=-1)
    b = analytic_boundary_values(False, params, **fixed)
    fig = fig if fig is not None else plt.figure(figsize=(9.0, 3.8))
    ax, ax2 = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [1, 2]})
    colors = {"stable": "tab:green", "oscillatory": "tab:red", "divergent": "tab:purple"}
    kinds = {
        "stable": ~unstable,
        "oscillatory": unstable & oscill,
        "divergent": unstable & ~oscill,
    }
    labels = {
        "stable": "stable",
        "oscillatory": "unstable, oscillatory (shimmy)",
        "divergent": "unstable, divergent",
    }
    for kind, mask in kinds.items():
        ax.scatter(e[mask], np.zeros(mask.sum()), s=6, color=colors[kind], label=labels[kind])
    marks = {
        "divergence": r"$-(t_p + k_\psi/C_{F\alpha})$",
        "hopf_lower": r"$-t_p$",
        "hopf_upper": r"$\sigma + a$",
    }
    for key, tex in marks.items():
        x = float(b[key])
        for a in (ax, ax2):
            a.axvline(x, color="k", ls="--", lw=0.8)
        ax.annotate(tex, (x, 0.45), ha="center", fontsize="small")
    ax.axvline(0.0, color="0.5", lw=0.6)
    ax.set_ylim(-0.5, 1.0)
    ax.set_yticks([])
    ax.legend(
        loc="lower center", ncol=3, fontsize="small", frameon=False, bbox_to_anchor=(0.5, -0.1)
    )
    ax2.plot(e, lead.real, color="k", lw=1.0)
    ax2.axhline(0.0, color="0.5", lw=0.6)
    ax2.set_ylabel(r"max Re $\lambda$ [1/s]")
    ax2.set_xlabel("mechanical trail $e$ [m]")
    ax2.set_xlim(e[0], e[-1])
    fig.tight_layout()
    return fig, np.array([ax, ax2])


def plot_analytic_lateral_boundaries(
    e: np.ndarray,
    k_psi: np.ndarray,
    params: Mapping[str, float] | None = None,
    ax: plt.Axes | None = None,
) -> plt.Axes:
    """Fig. 2.12: the analytic boundaries ``P1``, ``P2``, ``L`` in the (e, k_psi) plane.

    The region where all Lienard-Chipart conditions hold (straight tangent,
    no damping) is shaded light green; ``k_psi < 0`` is grey.
    """
    from ..analysis.linear import hurwitz_stable

    ax = ax if ax is not None else plt.gca()
    b = analytic_boundary_values(True, params, e=e)
    E, K = np.meshgrid(e, k_psi)
    stable = hurwitz_stable(True, params, e=E, k_psi=np.maximum(K, 1.0)) & (K > 0)
    ax.contourf(E, to_kN(K), stable.astype(float), levels=[0.5, 1.5], colors=["#cfe8cf"])
    ax.axhspan(to_kN(min(k_psi.min(), 0.0)), 0.0, color="0.8", zorder=0)
    styles = {"P1": ("tab:blue", "-"), "P2": ("tab:orange", "-"), "L": ("tab:purple", "--")}
    for key, (c, ls) in styles.items():
        ax.plot(
            e,
            to_kN(b[key]),
            color=c,
            ls=ls,
            lw=1.4,
            label=rf"$k_\psi = {key[0]}_{key[1:]}(e)$" if len(key) > 1 else r"$k_\psi = L(e)$",
        )
    ax.set_xlim(e[0], e[-1])
    ax.set_ylim(to_kN(k_psi[0]), to_kN(k_psi[-1]))
    ax.set_xlabel("mechanical trail $e$ [m]")
    ax.set_ylabel(r"yaw stiffness $k_\psi$ [kNm/rad]")
    ax.legend(loc="upper left", fontsize="small")
    return ax


def draw_trailing_wheel(
    params: Mapping[str, float] | None = None,
    psi: float = np.deg2rad(-12.0),
    ax: plt.Axes | None = None,
) -> plt.Axes:
    """Fig. 2.9: top view of the trailing wheel, to scale from the parameters.

    The wheel (diameter ``2 R_0``), the arm of length ``e`` to the hinge, the
    lateral spring/damper ``k_y, d_y`` at the hinge, the yaw spring ``k_psi``,
    the forward velocity, the tyre force and moment. ``psi`` (rad) is the
    drawn yaw angle (exaggerated for legibility).
    """
    if params is None:
        from ..parameters import load_parameters

        params = load_parameters()
    ax = ax if ax is not None else plt.gca()
    e, R = float(params["e"]), float(params["R_0"])
    width = 0.08 * R / 0.3135 * 2.5  # drawn tyre width
    c, s = np.cos(psi), np.sin(psi)
    xw = np.array([0.0, 0.0])  # wheel centre (origin of the drawing)
    fwd = np.array([c, s])
    lat = np.array([-s, c])
    hinge = xw + e * fwd
    # wheel: rectangle along the wheel plane
    corner = xw - R * fwd - 0.5 * width * lat
    ax.add_patch(Rectangle(corner, 2 * R, width, angle=np.degrees(psi), fc="0.85", ec="k", lw=1.2))
    ax.plot(*np.c_[xw - 1.3 * R * fwd, xw + 1.5 * R * fwd], color="0.5", lw=0.6, ls="-.")
    ax.plot(*np.c_[xw, hinge], color="k", lw=3)
    ax.add_patch(Circle(hinge, 0.012, fc="w", ec="k", lw=1.2, zorder=5))
    ax.add_patch(Circle(xw, 0.008, fc="k", zorder=5))
    # lateral spring (zig-zag) and damper from the hinge to the ground
    y0 = hinge[1] + 0.32
    zz = np.linspace(hinge[1] + 0.03, y0 - 0.05, 13)
    xs = hinge[0] - 0.05 + 0.02 * np.array([0, 1, -1] * 4 + [0])[: len(zz)]
    ax.plot(xs, zz, color="k", lw=0.9)
    ax.plot([hinge[0] + 0.05] * 2, [hinge[1] + 0.03, y0 - 0.15], color="k", lw=0.9)
    ax.add_patch(Rectangle((hinge[0] + 0.03, y0 - 0.17), 0.04, 0.1, fc="w", ec="k", lw=0.9))
    ax.plot([hinge[0] - 0.05, hinge[0] + 0.05], [hinge[1] + 0.03] * 2, color="k", lw=0.9)
    ax.plot([hinge[0] - 0.09, hinge[0] + 0.09], [y0 - 0.05] * 2, color="k", lw=1.2)
    ax.annotate(r"$k_y$", (hinge[0] - 0.13, y0 - 0.2), fontsize="small")
    ax.annotate(r"$d_y$", (hinge[0] + 0.08, y0 - 0.2), fontsize="small")
    ax.annotate(r"$k_\psi, d_\psi$", hinge + np.array([0.03, -0.06]), fontsize="small")
    # velocity
    ax.add_patch(
        FancyArrowPatch(
            hinge + [0.05, 0.0], hinge + [0.3, 0.0], arrowstyle="-|>", mutation_scale=12, color="k"
        )
    )
    ax.annotate("$V$", hinge + [0.17, 0.02], fontsize="small")
    # tyre force (along the wheel's lateral axis) and moment
    ax.add_patch(
        FancyArrowPatch(
            xw, xw + 0.22 * lat, arrowstyle="-|>", mutation_scale=12, color="tab:red", lw=1.4
        )
    )
    ax.annotate("$F_y$", xw + 0.24 * lat, color="tab:red", fontsize="small")
    th = np.linspace(-0.6, 2.2, 40)
    ax.plot(0.09 * np.cos(th), 0.09 * np.sin(th), color="tab:red", lw=1.2)
    ax.add_patch(
        FancyArrowPatch(
            (0.09 * np.cos(2.2), 0.09 * np.sin(2.2)),
            (0.09 * np.cos(2.4), 0.09 * np.sin(2.4)),
            arrowstyle="-|>",
            mutation_scale=10,
            color="tab:red",
        )
    )
    ax.annotate("$M_z$", (-0.16, 0.06), color="tab:red", fontsize="small")
    # dimension e and labels
    off = -0.09 * lat
    ax.annotate("", xw + off, hinge + off, arrowprops={"arrowstyle": "<->", "lw": 0.8})
    ax.annotate(f"$e$ = {e:g} m", 0.5 * (xw + hinge) + 1.8 * off, ha="center", fontsize="small")
    ax.annotate(r"$m_w + m_s$, $I_{wz} + I_{sz}$", xw + np.array([-R, -0.22]), fontsize="small")
    ax.annotate(r"$y_w$", xw + np.array([-0.05, 0.12]), fontsize="small")
    ax.annotate(
        rf"$\psi$ = {np.degrees(psi):.0f} deg (drawn)", xw + np.array([-R, 0.3]), fontsize="small"
    )
    ax.set_aspect("equal")
    ax.set_xlim(-1.2 * R - 0.05, e + 0.4)
    ax.set_ylim(-0.35, y0 + 0.05)
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    return ax
