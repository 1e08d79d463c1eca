"""The Fig. 6.17 limit cycle: collocation against an independent time simulation."""

from __future__ import annotations

import numpy as np

from shimmylib.thesis.ch6_cycles import confirm_by_simulation, cycle_from_simulation


def test_fig_6_17_cycle_period_and_amplitude_agree_with_simulation():
    model, br = cycle_from_simulation("mctr", 8.0, 0.5, rtol=1e-5, e=0.1, V=150 / 3.6, k_psi=20e3,
                                      zeta_s=0.02)  # fmt: skip
    assert bool(br.points["stable"].iloc[0])
    t, X = br.orbit(0, n_per_interval=16)
    check = confirm_by_simulation(model, t, X, periods=3)
    # the integrator (rtol 1e-8) repeats the collocation orbit (20 x 4 mesh, adapted):
    # period to 1e-4 relative, amplitudes to 1e-3 relative
    np.testing.assert_allclose(check.period_sim, check.period_cont, rtol=1e-4)
    for s in ("psi", "y_s", "y_b", "psi_b", "gamma_b"):
        np.testing.assert_allclose(check.amplitude_sim[s], check.amplitude_cont[s], rtol=1e-3)
    # and the period is the thesis's T = 0.0719 s to within 1 % (our model, our k_cy)
    np.testing.assert_allclose(check.period_cont, 0.0719, rtol=1e-2)
