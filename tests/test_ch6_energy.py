"""Energy polar plots of chapter 6 (Figs 6.4-6.6): the case driver and the thesis's statements."""

from __future__ import annotations

import numpy as np
import pytest

from shimmylib.thesis.ch6_energy import RADIAL_LIMIT, energy_polar_cases


def test_worker_processes_give_the_serial_result():
    kw = dict(tyres=("mct",), frequencies=(10.0,), speeds_kmh=(150.0,), n_rays=12, n_eta=4,
              w_rtol=1e-3)  # fmt: skip
    lines = []
    par = energy_polar_cases(amplitudes_deg=(1.0, 8.0), workers=2, progress=lines.append, **kw)
    ser = energy_polar_cases(amplitudes_deg=(1.0, 8.0), workers=1, **kw)
    assert [c.label for c in par] == ["mct: 1; 150", "mct: 8; 150"] == [c.label for c in ser]
    for a, b in zip(par, ser, strict=True):
        np.testing.assert_array_equal(a.boundary.eta, b.boundary.eta)
        assert a.boundary.eta_max == RADIAL_LIMIT[10.0]
    assert len(lines) == 2 and "[2/2]" in lines[-1]


def test_thesis_statements_at_low_speed():
    """Sec. 6.1.2: at 50 km/h the belt barely matters at 5 Hz; at 20 Hz neither
    tyre has a positive-energy area at 1 deg (Fig. 6.6 lists no such curve)."""
    cases = energy_polar_cases(frequencies=(5.0, 20.0), speeds_kmh=(50.0,), amplitudes_deg=(1.0,),
                               n_rays=12, n_eta=5, w_rtol=1e-3)  # fmt: skip
    by = {(c.tyre, c.frequency): c.boundary for c in cases}
    for tyre in ("mct", "mctr"):
        assert np.all(np.isnan(by[(tyre, 20.0)].eta))
    a, b = by[("mct", 5.0)].eta, by[("mctr", 5.0)].eta
    assert a.shape == b.shape == (12, 1)  # one crossing per ray: the origin is inside
    assert np.nanmax(np.abs(a - b)) < 0.05 * np.nanmax(a)


def test_bad_input():
    with pytest.raises(ValueError, match="n_rays"):
        energy_polar_cases(n_rays=4)
    with pytest.raises(ValueError, match="workers"):
        energy_polar_cases(workers=0)
