"""Smoke tests of the chapter 3 plotting helpers (Agg backend)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from shimmylib import energy as en  # noqa: E402
from shimmylib.plotting import energy as pe  # noqa: E402

a = 0.05
DEG = np.pi / 180


def test_motion_and_power_figure():
    r = en.periodic_response("von_schlippe", 40 * a, DEG, 1.5 * a, 150 * DEG, n_points=61)
    fig = pe.plot_motion_and_power(r, a)
    assert len(fig.axes) == 4
    assert f"{r.W:.4g}" in fig.axes[0].get_title()
    plt.close(fig)
    no_line = en.periodic_response(en.resolve_model("kluiters")[0], 40 * a, DEG, 0.1, 1.0)
    assert no_line.y1 is not None  # Kluiters exposes its contact line too
    from shimmylib.tyres.examples import SaturatingStraightTangent

    sat = en.periodic_response(SaturatingStraightTangent(), 40 * a, DEG, 0.1, 1.0)
    with pytest.raises(ValueError, match="contact line"):
        pe.plot_motion_and_power(sat, a)


def test_polar_and_frequency_plots():
    b = [en.zero_energy_boundary("von_schlippe", k * a, DEG) for k in (10, 20, 40)]
    fig = plt.figure()
    ax = fig.add_subplot(projection="polar")
    pe.plot_zero_energy_polar(ax, b, ["10a", "20a", "40a"], marker=(1.5 * a, 150 * DEG))
    assert len(ax.get_lines()) >= 3
    plt.close(fig)
    fig, ax = plt.subplots()
    x = np.geomspace(1e-2, 1, 50)
    W = en.shimmy_energy("von_schlippe", a / x, DEG, 0.0, 0.0)["W"]
    pe.plot_energy_frequency_response(ax, x, {"yaw": W}, lambda0_a=19.2)
    plt.close(fig)


def test_contact_line_snapshot_geometry():
    """The aft point lies on the drawn path, 2a behind the leading point."""
    c = en.contact_line_snapshot(20 * a, 0.0, DEG, 0.0, 0.37)
    assert np.interp(-a, c["x"], c["y"]) == pytest.approx(c["y2"], rel=1e-4)
    assert c["y"][-1] == pytest.approx(c["y1"], rel=1e-12)
    fig, ax = plt.subplots()
    p = dict(c, psi_scaled=c["psi"], label="x", color="k")
    pe.plot_contact_line_snapshot(ax, [p], a, show="angle")
    plt.close(fig)
