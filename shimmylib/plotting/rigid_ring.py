"""Figures of chapter 6: frequency responses, tracked modes, stability maps, belt motion.

Conventions of the thesis's chapter 6: model mct grey, mctr black; V = 50 km/h
solid, 150 km/h dashed (Figs 6.2-6.6); modes keep their marker along a sweep
(Figs 6.7-6.11).
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np

from ..analysis.frequency_response import FrequencyResponse
from ..analysis.modes import ModeSweep

__all__ = [
    "MODEL_COLORS",
    "MODE_MARKERS",
    "plot_bode_pair",
    "plot_energy_polar_set",
    "plot_mode_sweep",
]

#: colour per tyre model (thesis: mct grey, mctr black)
MODEL_COLORS: dict[str, str] = {"mct": "0.55", "mctr": "k"}

#: marker per mode name, kept along a sweep
MODE_MARKERS: dict[str, str] = {
    "suspension yaw": "o",
    "suspension lateral": "s",
    "belt lateral": "^",
    "belt yaw": "v",
    "belt camber": "D",
    "contact patch": "*",
}


def plot_bode_pair(
    responses: Sequence[FrequencyResponse],
    axes: np.ndarray | None = None,
    *,
    linestyles: dict[float, str] | None = None,
    mz_phase: str = "pm180",
) -> np.ndarray:
    """Figs 6.2 / 6.3: magnitude and phase of Fya (left) and Mza (right) against frequency.

    Parameters
    ----------
    responses : sequence of FrequencyResponse
        Same input kind; colour by model, line style by speed.
    axes : ndarray of Axes (2, 2), optional
        Rows magnitude, phase; columns Fy, Mz.
    linestyles : dict V (m/s) -> style, optional
        Default: the lowest speed solid, others dashed.
    mz_phase : {"pm180", "0-360", "unwrap"}
        Wrapping of the phase of Mz.

    Returns
    -------
    ndarray of Axes
    """
    if axes is None:
        _, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True)
    speeds = sorted({r.V for r in responses})
    if linestyles is None:
        linestyles = {v: ("-" if k == 0 else "--") for k, v in enumerate(speeds)}
    unit = "m" if responses[0].input == "lateral" else "rad"
    for r in responses:
        c = MODEL_COLORS.get(r.model, None)
        ls = linestyles[r.V]
        for col, out in enumerate(("Fy", "Mz")):
            wrap = mz_phase if out == "Mz" else "pm180"
            axes[0, col].loglog(r.frequency, r.magnitude(out), color=c, ls=ls)
            ph = r.phase_deg(out, wrap)
            if wrap != "unwrap":  # do not draw the jumps of the wrapped phase
                jump = np.abs(np.diff(ph)) > 180
                ph = ph.copy()
                ph[1:][jump] = np.nan
            axes[1, col].semilogx(r.frequency, ph, color=c, ls=ls)
    for col, (out, u) in enumerate((("F_y", "N"), ("M_z", "N m"))):
        axes[0, col].set_ylabel(rf"mag. ${out}$ [{u}/{unit}]")
        axes[1, col].set_ylabel(rf"phase ${out}$ [deg]")
        axes[1, col].set_xlabel("frequency [Hz]")
        axes[0, col].set_xlim(1, 100)
        axes[0, col].grid(True, which="both", lw=0.3)
        axes[1, col].grid(True, which="both", lw=0.3)
    axes[1, 0].set_ylim(-180, 180)
    axes[1, 0].set_yticks([-180, -90, 0, 90, 180])
    if mz_phase == "0-360":
        axes[1, 1].set_ylim(0, 360)
        axes[1, 1].set_yticks([0, 90, 180, 270, 360])
    elif mz_phase == "pm180":
        axes[1, 1].set_ylim(-180, 180)
        axes[1, 1].set_yticks([-180, -90, 0, 90, 180])
    for m in sorted({r.model for r in responses}):
        axes[0, 0].plot([], [], color=MODEL_COLORS.get(m), label=m)
    for v in speeds:
        axes[0, 0].plot([], [], color="0.3", ls=linestyles[v], label=f"V = {3.6 * v:.0f} km/h")
    axes[0, 0].legend(fontsize="small")
    return axes


def plot_mode_sweep(
    sweep: ModeSweep,
    axes: Sequence[plt.Axes] | None = None,
    *,
    fmax: float = 100.0,
    tracks: Sequence[int] | None = None,
    xscale: float = 1.0,
    color: str = "k",
    label_prefix: str = "",
    every: int = 4,
    legend: bool = True,
) -> Sequence[plt.Axes]:
    """Figs 6.7-6.11: damped frequency and damping ratio (%) of the tracked modes.

    Parameters
    ----------
    sweep : ModeSweep
    axes : (Axes, Axes), optional
        Frequency and damping-ratio axes.
    fmax : float
        Only tracks with damped frequency below ``fmax`` (Hz) somewhere.
    tracks : sequence of int, optional
        Explicit tracks to draw (default :meth:`ModeSweep.below`).
    xscale : float
        Multiplies the swept values (e.g. 3.6 for m/s -> km/h).
    color, label_prefix : str
        Line colour and legend prefix (e.g. the model name).
    every : int
        A marker every ``every`` points.
    legend : bool
    """
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(11, 4))
    ax_f, ax_z = axes
    x = xscale * sweep.values
    use = list(tracks) if tracks is not None else sweep.below(fmax)
    f, z = sweep.frequency, 100.0 * sweep.damping_ratio
    for j in use:
        name = sweep.names[j]
        mk = MODE_MARKERS.get(name, "x")
        lab = f"{label_prefix}{name}"
        kw = dict(color=color, marker=mk, markevery=every, ms=5, mfc="white", lw=1.1)
        ax_f.plot(x, f[:, j], label=lab, **kw)
        ax_z.plot(x, z[:, j], **kw)
    ax_f.set_ylabel(r"damped frequency $|\mathrm{Im}\,\lambda|/2\pi$ [Hz]")
    ax_z.set_ylabel(r"damping ratio $-\mathrm{Re}\,\lambda/|\lambda|$ [%]")
    ax_z.axhline(0.0, color="0.5", lw=0.6)
    for ax in axes:
        ax.grid(True, lw=0.3)
    if legend:
        ax_f.legend(fontsize="x-small", ncol=2)
    return axes


def plot_energy_polar_set(
    ax: plt.Axes,
    cases: Sequence,
    rmax: float,
    rticks: Sequence[float] | None = None,
) -> plt.Axes:
    """Zero-energy boundaries of several tyre models in one polar plot (Figs 6.4-6.6).

    The thesis's conventions: mct grey, mctr black; 50 km/h solid, 150 km/h
    dashed; 8 deg thick, 1 deg thin; angle ``xi`` 0-330 deg every 30 deg,
    radius ``eta`` in m/rad. Enclosed areas have ``W > 0``. Cases without a
    crossing (no positive-energy area within ``rmax``) are left out of the
    legend, as the thesis does.

    Parameters
    ----------
    ax : matplotlib polar Axes
    cases : sequence of :class:`~shimmylib.thesis.ch6_energy.EnergyPolarCase`
    rmax : float
        Radial limit (m/rad).
    rticks : sequence of float, optional
        Radial tick values.
    """
    for c in sorted(cases, key=lambda c: (c.tyre, -c.A_deg, -c.V_kmh)):
        style = {
            "color": MODEL_COLORS.get(c.tyre, "C0"),
            "ls": "-" if c.V_kmh < 100 else "--",
            "lw": 2.4 if c.A_deg > 4 else 1.0,
        }
        first = True
        for xi, eta in c.boundary.curves():
            ax.plot(xi, eta, label=f"{c.label} km/h" if first else None, **style)
            first = False
    ax.set_rmax(rmax)
    ax.set_rmin(0.0)
    if rticks is not None:
        ax.set_rticks(list(rticks))
    ax.set_thetagrids(np.arange(0, 360, 30))
    ax.set_rlabel_position(90)
    ax.text(np.radians(45), 1.12 * rmax, r"$\xi$", fontsize=12)
    ax.text(np.radians(97), 0.55 * rmax, r"$\eta$ [m/rad]", fontsize=9, rotation=90)
    ax.legend(loc="upper left", bbox_to_anchor=(1.08, 1.02), fontsize=8,
              title="model: A [deg]; V", title_fontsize=8)  # fmt: skip
    return ax
