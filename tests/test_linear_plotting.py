"""Smoke tests of the chapter-2 plotting helpers (they draw without error)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from shimmylib.analysis.linear import eigenvalue_map  # noqa: E402
from shimmylib.plotting.stability import (  # noqa: E402
    draw_trailing_wheel,
    plot_analytic_lateral_boundaries,
    plot_eigenvalue_map,
    plot_stability_line,
)
from shimmylib.plotting.string import plot_string_bode  # noqa: E402


@pytest.mark.parametrize("inp", ["alpha", "phi"])
def test_bode(inp):
    fig, axes = plot_string_bode(inp, a_over_lambda=np.geomspace(1e-2, 1, 20))
    assert axes.shape == (2, 2) and len(axes[0, 0].lines) >= 4
    plt.close(fig)
    with pytest.raises(ValueError, match="side slip"):
        plot_string_bode("y")


def test_maps_and_sketch():
    smap = eigenvalue_map(
        "straight_tangent", False, ("e", np.linspace(-0.6, 0.6, 30)), ("V", np.linspace(2, 50, 10))
    )
    fig, ax = plt.subplots()
    plot_eigenvalue_map(smap, ax, boundaries={"-t_p": -0.045, "curve": np.zeros(30)})
    draw_trailing_wheel(ax=ax)
    plot_analytic_lateral_boundaries(np.linspace(-0.2, 1, 30), np.linspace(-1e4, 8e4, 20), ax=ax)
    fig2, axes = plot_stability_line(np.linspace(-0.9, 0.7, 50))
    assert len(axes) == 2
    plt.close("all")
