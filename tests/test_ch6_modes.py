"""Mode tracking of chapter 6: identity kept through a frequency crossing, energy shares."""

from __future__ import annotations

import numpy as np
import pytest

from shimmylib.analysis.modes import kinetic_energy_shares, mode_sweep, track_modes


def _two_dof(k1: float, coupling: float = 0.0) -> np.ndarray:
    """State matrix of two lightly damped oscillators (unit masses), k2 = 100."""
    K = np.array([[k1 + coupling, -coupling], [-coupling, 100.0 + coupling]])
    C = np.diag([0.2, 0.5])
    Z, I2 = np.zeros((2, 2)), np.eye(2)
    return np.block([[Z, I2], [-K, -C]])


def test_identity_kept_through_exact_crossing():
    # Uncoupled: mode 1 lives on coordinate 0 with sqrt(k1), mode 2 on coordinate 1 at 10 rad/s.
    # The frequencies cross at k1 = 100; sorting by frequency would swap them there.
    k1 = np.linspace(50.0, 150.0, 41)
    sweep = track_modes(_two_dof, k1, 2, np.eye(2), coordinates=["a", "b"], parameter="k1")
    assert sweep.eigenvalues.shape[1] == 2  # no track was lost or restarted
    ja = sweep.names.index("a")
    jb = sweep.names.index("b")
    # independent truth: the eigenvalues of each uncoupled oscillator, closed form
    c1, c2 = 0.2, 0.5
    exact_a = -c1 / 2 + 1j * np.sqrt(k1 - c1**2 / 4)
    exact_b = -c2 / 2 + 1j * np.sqrt(100.0 - c2**2 / 4)
    np.testing.assert_allclose(sweep.eigenvalues[:, ja], exact_a, rtol=1e-10)
    np.testing.assert_allclose(sweep.eigenvalues[:, jb], exact_b, rtol=1e-10)
    # the shares stay on their own coordinate all along
    np.testing.assert_allclose(sweep.shares[:, ja, 0], 1.0, atol=1e-10)
    # sorting by frequency would have swapped: the lower frequency changes owner
    f = sweep.frequency
    assert (f[0, ja] < f[0, jb]) and (f[-1, ja] > f[-1, jb])


def test_identity_kept_through_veering_with_weak_coupling():
    # A weak coupling turns the crossing into a narrow veering; tracked by eigenvector,
    # each mode keeps its dominant coordinate on both sides far from the veering.
    k1 = np.linspace(50.0, 150.0, 201)
    sweep = track_modes(lambda k: _two_dof(k, 0.05), k1, 2, np.eye(2), coordinates=["a", "b"])
    ja = sweep.names.index("a")
    assert sweep.shares[0, ja, 0] > 0.99 and sweep.shares[-1, ja, 0] > 0.99


def test_energy_shares_sum_to_one_and_match_diagonal_mass():
    M = np.diag([2.0, 3.0])
    q = np.array([1.0 + 0.5j, -0.3j])
    s = kinetic_energy_shares(q, 2.0 + 10j, M)
    T = np.array([2.0 * abs(q[0]) ** 2, 3.0 * abs(q[1]) ** 2])
    np.testing.assert_allclose(s, T / T.sum(), rtol=1e-12)


@pytest.fixture(scope="module")
def mctr_sweep():
    from shimmylib.models import trailing_wheel

    m = trailing_wheel("mctr", True)
    p = {**m.params, "k_psi": 20e3, "V": 150 / 3.6}
    return m, p, mode_sweep(m, "e", np.linspace(-0.2, 0.6, 81), p)


def test_mctr_tracks_equal_eigenvalues_and_have_no_gaps(mctr_sweep):
    m, p, sweep = mctr_sweep
    low = sweep.below(100.0)
    assert len(low) >= 5
    # every tracked eigenvalue is an eigenvalue of the Jacobian at that e (rtol 1e-9)
    for i in (0, 40, 80):
        lam = np.linalg.eigvals(m.jac(np.zeros(len(m.states)), {**p, "e": sweep.values[i]}))
        for j in low:
            assert np.min(np.abs(lam - sweep.eigenvalues[i, j])) < 1e-9 * abs(lam).max()
    # no track is lost along the fine sweep (none of these modes turns real)
    assert not np.isnan(sweep.eigenvalues[:, low]).any()
    # the mode that goes unstable is the suspension yaw mode, below 20 Hz (Sec. 6.2.1)
    cross = sweep.crossing_unstable()
    assert set(cross["name"]) == {"suspension yaw"}
    assert (cross["frequency_hz"] < 20.0).all()
