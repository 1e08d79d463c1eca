"""The ray search of the zero-energy boundary, on energies with known zeros."""

from __future__ import annotations

import numpy as np

from shimmylib.energy.rays import ray_roots


def _island(eps: float):
    """W = -eps + eta cos(xi) - eta^2: a positive island through near the origin.

    On a ray with cos(xi) > 2 sqrt(eps) the zeros are
    (cos xi -+ sqrt(cos^2 xi - 4 eps)) / 2; the "states" are just eta.
    """

    def W(eta, xi):
        return -eps + eta * np.cos(xi) - eta**2

    def solve(eta, xi, warm):
        return W(eta, xi), eta[:, None].copy()

    def tangent(eta, xi, X):
        return np.ones_like(X), np.cos(xi) - 2 * eta

    def exact(xi):
        c = np.cos(xi)
        disc = c**2 - 4 * eps
        ok = (c > 0) & (disc > 0)  # zeros at eta > 0
        r = np.sqrt(np.where(ok, disc, 0.0))
        return ok, (c - r) / 2, (c + r) / 2

    return solve, tangent, exact


def test_island_inside_the_first_step_is_found_with_the_slope_at_the_origin():
    solve, tangent, exact = _island(1e-4)
    xi = np.linspace(0, 2 * np.pi, 36, endpoint=False)
    # first step 0.4: the island's outer zero (< 0.5 cos xi) lies inside it on
    # rays with cos(xi) < 0.8, where sampling alone sees W < 0 at both ends
    rr = ray_roots(solve, xi, 2.0, n_eta=5, xtol=1e-12, tangent=tangent)
    ok, lo, hi = exact(xi)
    n = np.sum(np.isfinite(rr.eta), axis=1)
    np.testing.assert_array_equal(n, np.where(ok, 2, 0))
    np.testing.assert_allclose(rr.eta[ok, 0], lo[ok], atol=1e-9)
    np.testing.assert_allclose(rr.eta[ok, 1], hi[ok], atol=1e-9)
    blind = ray_roots(solve, xi, 2.0, n_eta=5, xtol=1e-12)
    missed = np.sum(np.isfinite(blind.eta), axis=1) < n
    assert missed.any()  # what the slope adds


def test_root_refinement_stops_at_the_energy_tolerance():
    solve, tangent, exact = _island(1e-2)
    xi = np.array([0.0])
    coarse = ray_roots(solve, xi, 1.0, n_eta=4, wtol=1e-3, tangent=tangent)
    fine = ray_roots(solve, xi, 1.0, n_eta=4, xtol=1e-14, tangent=tangent)
    assert coarse.evaluations < fine.evaluations
    ok, lo, hi = exact(xi)
    # |W'| is about 1 near the zeros, so |W| <= 1e-3 puts them within about 1e-3
    np.testing.assert_allclose(coarse.eta[0], [lo[0], hi[0]], atol=2e-3)
