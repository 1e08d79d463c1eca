"""Time-domain forms of the string models: state space and the Von Schlippe simulator."""

from __future__ import annotations

import numpy as np
import pytest

from shimmylib.tyres.string import (
    StringTyre,
    simulate_von_schlippe,
    string_transfer,
    tyre_state_space,
)

ST = StringTyre.from_params(None)


@pytest.mark.parametrize("model", ["kluiters", "straight_tangent"])
@pytest.mark.parametrize("V", [5.0, 27.8, 60.0])
def test_state_space_reproduces_transfer_functions(model, V):
    ss = tyre_state_space(model, V)
    assert ss.inputs == ("y_w", "dy_w", "psi", "dpsi") and ss.outputs == ("Fy", "Mz")
    p = np.array([0.1j, 1j, 5j, 20j, 0.5 + 3j])
    G = ss.transfer(p * V)  # (n, 2, 4)
    s = (p * V)[:, None]
    Hy = G[:, :, 0] + s * G[:, :, 1]  # y_w input: y and its derivative
    Hpsi = G[:, :, 2] + s * G[:, :, 3]
    for k, out in enumerate(("Fy", "Mz")):
        np.testing.assert_allclose(Hy[:, k], string_transfer(model, out, "y", p), rtol=1e-10)
        np.testing.assert_allclose(Hpsi[:, k], string_transfer(model, out, "psi", p), rtol=1e-10)
    assert np.all(np.linalg.eigvals(ss.A).real < 0)


def test_von_schlippe_step_exact_delay():
    """Step in yaw angle from an undeformed tyre: closed-form solution.

    y1(t) = (sigma+a) psi0 - sigma psi0 exp(-V t/sigma); y2(t) = y1(t - 2a/V), with the
    undeformed contact line as history. The kink of Fy at t = 2a/V is the delay.
    """
    V, psi0 = 20.0, 0.01
    a, s = ST.a, ST.sigma
    t = np.linspace(0, 0.3, 3001)
    res = simulate_von_schlippe(lambda t: 0 * t, lambda t: psi0 + 0 * t, t, V)
    tau = 2 * a / V
    assert res.delay == pytest.approx(tau)

    def y1(tt):
        return np.where(
            tt >= 0, (s + a) * psi0 - s * psi0 * np.exp(-V * tt / s), (a + V * tt) * psi0
        )

    np.testing.assert_allclose(res.y1, y1(t), atol=1e-12)
    np.testing.assert_allclose(res.y2, y1(t - tau), atol=1e-12)
    assert res.Fy[0] == pytest.approx(0, abs=1e-9) and res.Mz[0] == pytest.approx(0, abs=1e-9)
    # steady state: Fy -> C_Fa psi0, Mz -> C_Ma psi0
    assert res.Fy[-1] == pytest.approx(ST.C_Fa * psi0, rel=1e-3)
    assert res.Mz[-1] == pytest.approx(ST.C_Ma * psi0, rel=1e-3)


@pytest.mark.parametrize("a_over_lambda", [0.01, 0.04, 0.2])
def test_von_schlippe_sine_matches_transfer_function(a_over_lambda):
    """After transients, the simulated forces equal the frequency response of eq. 2.20."""
    V = 27.8
    lam = ST.a / a_over_lambda
    w = 2 * np.pi * V / lam
    A, B, th = 0.01, 0.02, 0.7
    T = 2 * np.pi / w
    t0 = 20 * ST.sigma / V + 2 * T
    t = np.linspace(t0, t0 + 3 * T, 600, endpoint=False)
    res = simulate_von_schlippe(lambda t: A * np.sin(w * t), lambda t: B * np.sin(w * t + th), t, V)
    p = 1j * w / V
    for out, sim in (("Fy", res.Fy), ("Mz", res.Mz)):
        Hy, Hp = (string_transfer("von_schlippe", out, i, p) for i in ("y", "psi"))
        want = np.imag(A * Hy * np.exp(1j * w * t) + B * Hp * np.exp(1j * (w * t + th)))
        scale = np.max(np.abs(want))
        np.testing.assert_allclose(sim, want, atol=1e-6 * scale)


def test_simulator_history_and_input_checks():
    t = np.linspace(0, 0.05, 11)
    res = simulate_von_schlippe(
        lambda t: 0 * t, lambda t: 0 * t, t, 10.0, history=lambda tt: 0.001 + 0 * tt
    )
    # a straight offset contact line relaxes to zero force
    assert res.Fy[0] == pytest.approx(ST.c_v * 0.001)
    with pytest.raises(ValueError, match="forward velocity"):
        simulate_von_schlippe(lambda t: 0 * t, lambda t: 0 * t, t, 0.0)
    with pytest.raises(ValueError, match="increasing"):
        simulate_von_schlippe(lambda t: 0 * t, lambda t: 0 * t, t[::-1], 10.0)
