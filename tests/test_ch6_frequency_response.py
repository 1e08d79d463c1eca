"""Exact linear frequency responses of the tyre-only models against time simulation."""

from __future__ import annotations

import numpy as np
import pytest

from shimmylib.analysis.frequency_response import frequency_response, response_by_simulation
from shimmylib.models import tyre_only


@pytest.mark.parametrize(
    ("name", "kind", "freq"),
    [("mct", "yaw", 30.0), ("mctr", "lateral", 30.0)],
)  # fmt: skip
def test_linear_response_equals_small_amplitude_simulation(name, kind, freq):
    tyre = tyre_only(name)
    exact = frequency_response(tyre, kind, [freq])
    amp = 1e-5 if kind == "lateral" else 1e-4  # 0.01 mm, 0.006 deg: linear range
    Fy, Mz = response_by_simulation(tyre, kind, freq, amp, periods_settle=20, periods_fit=1)
    # nonlinearity at this amplitude and the transient left after 20 periods (belt modes,
    # 5 % damped, decay to e^-8): < 0.1 %
    np.testing.assert_allclose(Fy, exact.Fy[0], rtol=1e-3)
    np.testing.assert_allclose(Mz, exact.Mz[0], rtol=1e-3)


def test_low_frequency_lateral_and_yaw_inputs_are_one_slip():
    # Slowly, only the side slip psi - dy_w/V matters (kinematics of Sec. 2.2), so
    # Fy/y_w -> -(i w / V) Fy/psi as f -> 0: a relation between the two inputs, not a fit.
    for name in ("mct", "mctr"):
        tyre = tyre_only(name)
        f = 1e-4
        w, V = 2 * np.pi * f, tyre.params["V"]
        lat = frequency_response(tyre, "lateral", [f])
        yaw = frequency_response(tyre, "yaw", [f])
        np.testing.assert_allclose(lat.Fy[0], -1j * w / V * yaw.Fy[0], rtol=1e-3)


def test_phase_wrapping():
    tyre = tyre_only("mct")
    fr = frequency_response(tyre, "yaw", np.geomspace(1, 100, 50))
    p360 = fr.phase_deg("Mz", "0-360")
    assert (p360 >= 0).all() and (p360 < 360).all()
    np.testing.assert_allclose(np.mod(fr.phase_deg("Mz") - p360, 360.0), 0.0, atol=1e-9)
