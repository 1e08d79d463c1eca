"""Batched eigenvalue stability against the Hurwitz conditions and the thesis formulas."""

from __future__ import annotations

import numpy as np
import pytest

from shimmylib.analysis.linear import (
    analytic_boundary_values,
    eigenvalue_map,
    eigenvalues,
    hurwitz_stable,
    mode_properties,
    symbol_values,
    system_matrix,
)
from shimmylib.units import from_kmh


def _agree_off_boundary(lam, hurwitz):
    """Hurwitz verdict equals the eigenvalue sign wherever the leading real part is
    clearly nonzero; returns the number of points excluded as 'on the boundary'."""
    lead = lam[..., 0].real
    scale = np.abs(lam).max(axis=-1)
    off = np.abs(lead) > 1e-9 * scale
    assert np.array_equal(hurwitz[off], (lead < 0)[off])
    return int(np.count_nonzero(~off))


def test_hurwitz_vs_eigenvalues_yaw_only_dense():
    E, V = np.meshgrid(np.linspace(-0.9, 0.7, 401), from_kmh(np.linspace(2, 250, 120)))
    for k_psi in (5e3, 20e3, 40e3):
        lam = eigenvalues("straight_tangent", False, e=E, V=V, k_psi=k_psi)
        excluded = _agree_off_boundary(lam, hurwitz_stable(False, e=E, V=V, k_psi=k_psi))
        assert excluded <= 0.001 * E.size
    E, K = np.meshgrid(np.linspace(-0.9, 0.7, 321), np.linspace(0.5e3, 80e3, 200))
    lam = eigenvalues("straight_tangent", False, e=E, k_psi=K)
    assert _agree_off_boundary(lam, hurwitz_stable(False, e=E, k_psi=K)) <= 0.001 * E.size


def test_hurwitz_vs_eigenvalues_yaw_lateral_dense():
    E, K = np.meshgrid(np.linspace(-0.15, 0.6, 301), np.linspace(0.2e3, 100e3, 250))
    for V in from_kmh([10.0, 60.0, 120.0, 250.0]):
        lam = eigenvalues("straight_tangent", True, e=E, k_psi=K, V=V)
        excluded = _agree_off_boundary(lam, hurwitz_stable(True, e=E, k_psi=K, V=V))
        assert excluded <= 0.001 * E.size
    # other suspension stiffness and inertia
    lam = eigenvalues("straight_tangent", True, e=E, k_psi=K, k_y=1e5, I_sz=3.0)
    assert _agree_off_boundary(lam, hurwitz_stable(True, e=E, k_psi=K, k_y=1e5, I_sz=3.0)) <= 30


def test_thesis_formulas_on_the_reading_notes_grid():
    """Eq. 2.29 and eqs. 2.31-2.32 (typed here as printed, inertia condition aside)
    against eigenvalues: 71 x 60 grid, e in [-0.1, 0.25] m, k_psi in [0.5, 60] kNm/rad."""
    v = symbol_values()
    m, I_z, k_y, C_Fa, t_p = (float(v[k]) for k in ("m", "I_z", "k_y", "C_Fa", "t_p"))
    sa = float(v["sigma"] + v["a"])
    E, K = np.meshgrid(np.linspace(-0.1, 0.25, 71), np.linspace(0.5e3, 60e3, 60))
    P1 = -k_y * E**2 + k_y * E * sa + I_z * (C_Fa - E * k_y) / (m * sa) + I_z * k_y / m - C_Fa * t_p
    P2 = k_y * (E + t_p) * (I_z - E * m * t_p) / (m * t_p)
    L = -C_Fa * (E + t_p)
    thesis = (K > L) & (np.minimum(P1, P2) < K) & (K < np.maximum(P1, P2))
    lam = eigenvalues("straight_tangent", True, e=E, k_psi=K)
    assert np.count_nonzero(thesis == (lam[..., 0].real < 0)) == E.size  # 4260 of 4260
    # yaw only, eq. 2.29, over (e, k_psi)
    E, K = np.meshgrid(np.linspace(-0.9, 0.7, 161), np.linspace(1e3, 60e3, 60))
    thesis = ((-(t_p + K / C_Fa) < E) & (E < -t_p)) | (E > sa)
    lam = eigenvalues("straight_tangent", False, e=E, k_psi=K)
    assert np.array_equal(thesis, lam[..., 0].real < 0)


def test_analytic_boundary_values():
    v = symbol_values()
    b = analytic_boundary_values(False)
    assert b["hopf_lower"] == pytest.approx(-0.04515, abs=1e-5)
    assert b["hopf_upper"] == pytest.approx(0.498)
    assert b["divergence"] == pytest.approx(-(v["t_p"] + 40e3 / v["C_Fa"]))
    bl = analytic_boundary_values(True, e=np.array([0.0, 0.1]))
    assert bl["L"].shape == (2,) and np.all(bl["inertia"] > 0)


def test_batched_equals_pointwise():
    e = np.linspace(-0.3, 0.6, 7)
    V = from_kmh(np.array([20.0, 90.0, 180.0]))[:, None]
    A = system_matrix("kluiters", True, e=e, V=V)
    assert A.shape == (3, 7, 7, 7)
    for i in range(3):
        for j in range(7):
            Aij = system_matrix("kluiters", True, e=e[j], V=float(V[i, 0]))
            np.testing.assert_array_equal(A[i, j], Aij)
    lam = eigenvalues("kluiters", True, e=e, V=V)
    assert np.all(np.diff(lam.real, axis=-1) <= 0)


def test_stability_map_yaw_only_shimmy_interval():
    """Straight tangent, yaw only: oscillatory instability exactly on (-t_p, sigma + a),
    divergence below -(t_p + k_psi/C_Fa), at every speed (Fig. 2.10/2.11)."""
    e = np.linspace(-0.6, 0.6, 241)
    V = from_kmh(np.linspace(5, 200, 40))
    smap = eigenvalue_map("straight_tangent", False, ("e", e), ("V", V), k_psi=20e3)
    assert smap.stable.shape == (40, 241)
    v = symbol_values(k_psi=20e3)
    tp, sa, div = float(v["t_p"]), float(v["sigma"] + v["a"]), float(-(v["t_p"] + 20e3 / v["C_Fa"]))
    osc = (e > -tp) & (e < sa)
    assert np.all(smap.kind[:, osc] == "oscillatory")
    assert np.all(smap.kind[:, e < div] == "divergent")
    assert np.all(smap.stable[:, ((e > div) & (e < -tp)) | (e > sa)])
    # frequency and damping of the least stable mode
    assert np.all(smap.damping_ratio[:, osc] < 0) and np.all(smap.frequency[:, osc] > 0)


def test_kluiters_approaches_straight_tangent_at_speed():
    """Thesis Sec. 2.4.1: Kluiters differs from the straight tangent at low speed only.
    Computed: lower shimmy boundary at 0.27 m (20 km/h), -0.030 m (100 km/h),
    -0.0415 m (200 km/h) against -t_p = -0.0451 m; the upper boundary stays at sigma + a."""
    e = np.linspace(-0.3, 0.6, 9001)
    lower = {}
    for kmh in (20.0, 100.0, 200.0):
        lam = eigenvalues("kluiters", False, e=e, V=from_kmh(kmh), k_psi=20e3)
        unst = lam[:, 0].real > 0
        lower[kmh] = e[np.argmax(unst)]
        assert e[len(e) - 1 - np.argmax(unst[::-1])] == pytest.approx(0.498, abs=2e-4)
    assert lower[20.0] > 0.2
    assert lower[20.0] > lower[100.0] > lower[200.0] > -0.0452
    assert lower[200.0] == pytest.approx(-0.0415, abs=1e-3)


def test_mode_properties():
    f, z = mode_properties(np.array([-1 + 2j * np.pi, 3.0, -2.0]))
    np.testing.assert_allclose(f, [1.0, 0.0, 0.0])
    np.testing.assert_allclose(z, [1 / np.sqrt(1 + 4 * np.pi**2), -1.0, 1.0])


def test_bad_input():
    with pytest.raises(ValueError, match="unknown tyre model 'von_schlippe'.*'kluiters'"):
        eigenvalues("von_schlippe", False)
    with pytest.raises(ValueError, match="unknown parameter 'kpsi'.*k_psi"):
        eigenvalues("kluiters", False, kpsi=1.0)
    with pytest.raises(ValueError, match="V must be positive"):
        eigenvalues("kluiters", False, V=np.array([10.0, 0.0]))
    with pytest.raises(ValueError, match="sigma_string must be positive"):
        eigenvalues("straight_tangent", False, sigma_string=-0.1)


def test_hurwitz_vs_eigenvalues_with_damping():
    """The machinery is general: with yaw and lateral damping the (unfactored)
    Lienard-Chipart conditions still agree with the eigenvalues."""
    E, K = np.meshgrid(np.linspace(-0.6, 0.7, 131), np.linspace(1e3, 80e3, 40))
    d = {"d_psi": 8.0}
    lam = eigenvalues("straight_tangent", False, e=E, k_psi=K, **d)
    h = hurwitz_stable(False, damping=True, e=E, k_psi=K, **d)
    assert _agree_off_boundary(lam, h) <= 0.001 * E.size
    assert not np.array_equal(h, hurwitz_stable(False, e=E, k_psi=K))  # damping matters
    E, K = np.meshgrid(np.linspace(-0.15, 0.6, 76), np.linspace(1e3, 100e3, 50))
    d = {"d_psi": 5.0, "d_y": 200.0, "V": from_kmh(80.0)}
    lam = eigenvalues("straight_tangent", True, e=E, k_psi=K, **d)
    h = hurwitz_stable(True, damping=True, e=E, k_psi=K, **d)
    assert _agree_off_boundary(lam, h) <= 0.001 * E.size
