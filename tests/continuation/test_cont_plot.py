"""Bifurcation-diagram helpers: line styles follow stability, markers follow kinds."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from cont_systems import hopf_normal_form  # noqa: E402

from shimmylib import continuation as cont  # noqa: E402
from shimmylib.plotting.bifurcation import MARKERS, amplitude, plot_branch  # noqa: E402


def test_plot_branch_styles_and_markers():
    import matplotlib.pyplot as plt

    sys = hopf_normal_form(1.0, 0.0, 1.0)  # subcritical: unstable cycles for mu < 0
    eq = cont.equilibria(sys, [0.0, 0.0], "mu", (-0.5, 0.5))
    lc = cont.cycles(sys, eq.of_kind("H")[0], "mu", (-0.5, 0.5))
    fig, ax = plt.subplots()
    plot_branch(eq, y="x", ax=ax)
    plot_branch(lc, amplitude_of=["x", "y"], ax=ax, xscale=2.0)
    styles = [ln.get_linestyle() for ln in ax.lines if ln.get_marker() in ("None", "")]
    assert "-" in styles and "--" in styles
    marks = [ln.get_marker() for ln in ax.lines if ln.get_marker() not in ("None", "")]
    assert marks == [MARKERS["H"]["marker"]]
    amp = amplitude(lc, ["x", "y"])
    assert np.allclose(amp[1:] ** 2, -lc.points.mu.iloc[1:], atol=1e-10)
    xdata = ax.lines[-2].get_xdata() if len(ax.lines) > 1 else None
    assert xdata is not None and np.min(xdata) >= -1.0
    plt.close(fig)
