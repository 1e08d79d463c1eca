"""Bode plots of the stretched-string tyre models (Figs. 2.7 and 2.8)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np

from ..tyres.string import (
    StringTyre,
    a_over_lambda_to_s_over_V,
    steady_state_stiffnesses,
    string_transfer,
)

__all__ = ["MODEL_LABELS", "MODEL_STYLES", "plot_string_bode"]

#: legend names as in the thesis
MODEL_LABELS = {
    "straight_tangent": "Straight Tangent",
    "kluiters": "Kluiters",
    "von_schlippe": "Von Schlippe",
    "segel": "Segel",
}
#: line styles per model
MODEL_STYLES = {
    "straight_tangent": {"color": "tab:red", "ls": "-.", "lw": 1.4},
    "kluiters": {"color": "tab:green", "ls": "--", "lw": 1.4},
    "von_schlippe": {"color": "tab:blue", "ls": ":", "lw": 2.0},
    "segel": {"color": "k", "ls": "-", "lw": 1.0},
}


def _label_tex(output: str, input_: str) -> tuple[str, str]:
    sym = {"alpha": r"\alpha", "phi": r"\varphi"}[input_]
    if input_ == "alpha":
        norm = {"Fy": r"F_y/C_{F\alpha}", "Mz": r"M_z/|C_{M\alpha}|"}[output]
    else:
        norm = {"Fy": r"F_y/(a C_{F\alpha})", "Mz": r"M_z/(a |C_{M\alpha}|)"}[output]
    return sym, norm


def plot_string_bode(
    input: str = "alpha",  # noqa: A002 - mirrors string_transfer
    params: Mapping[str, float] | StringTyre | None = None,
    a_over_lambda: np.ndarray | None = None,
    models: Sequence[str] = ("straight_tangent", "kluiters", "von_schlippe", "segel"),
    fig: plt.Figure | None = None,
) -> tuple[plt.Figure, np.ndarray]:
    """Magnitude and phase of ``Fy`` and ``Mz`` against ``a/lambda``.

    Magnitudes are normalised as in the thesis: by ``C_Fa`` and ``|C_Ma|`` for
    side slip (Fig. 2.7), by ``a C_Fa`` and ``a |C_Ma|`` for turn slip
    (Fig. 2.8). Phases are those of the transfer functions themselves, in
    degrees wrapped to (-180, 180].

    Parameters
    ----------
    input : str
        ``"alpha"`` or ``"phi"``.
    params : mapping or StringTyre, optional
        String parameters; default Table II.2.
    a_over_lambda : ndarray, optional
        Normalised frequencies; default 400 points from 0.01 to 1.
    models : sequence of str
        Models to draw.
    fig : Figure, optional
        Figure to draw in.

    Returns
    -------
    (Figure, ndarray of Axes)
        Axes ``[[mag Fy, mag Mz], [phase Fy, phase Mz]]``.
    """
    if input not in ("alpha", "phi"):
        raise ValueError(f"Figs. 2.7/2.8 show side slip 'alpha' or turn slip 'phi', not {input!r}")
    st = StringTyre.from_params(params)
    x = np.geomspace(1e-2, 1.0, 400) if a_over_lambda is None else np.asarray(a_over_lambda)
    p = a_over_lambda_to_s_over_V(x, st)
    k = steady_state_stiffnesses("segel", st)
    scale = {"Fy": k.C_Fa, "Mz": abs(k.C_Ma)}
    if input == "phi":
        scale = {key: st.a * v for key, v in scale.items()}
    if fig is None:
        fig = plt.figure(figsize=(9.0, 5.6))
    axes = fig.subplots(2, 2, sharex=True)
    for j, out in enumerate(("Fy", "Mz")):
        sym, norm = _label_tex(out, input)
        for model in models:
            h = string_transfer(model, out, input, p, st)
            style = MODEL_STYLES[model]
            axes[0, j].loglog(x, np.abs(h) / scale[out], label=MODEL_LABELS[model], **style)
            axes[1, j].semilogx(x, np.degrees(np.angle(h)), **style)
        axes[0, j].set_title(rf"${out[0]}_{out[1]}$ vs. ${sym}$")
        axes[0, j].set_ylabel(rf"mag. ${norm}$")
        axes[0, j].set_ylim(1e-3, 1e1)
        axes[1, j].set_ylabel(rf"phase ${out[0]}_{out[1]}$ [deg]")
        axes[1, j].set_ylim(-180, 180)
        axes[1, j].set_yticks([-180, -90, 0, 90, 180])
        axes[1, j].set_xlabel(r"normalized frequency $a/\lambda$")
        axes[1, j].set_xlim(x[0], x[-1])
        for ax in axes[:, j]:
            ax.grid(True, which="major", color="0.85", lw=0.6)
            ax.axvline(0.04, color="0.6", lw=0.8, ls=(0, (1, 2)))
    axes[0, 1].legend(loc="lower left", fontsize="small")
    fig.tight_layout()
    return fig, axes
