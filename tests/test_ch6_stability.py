"""Hopf curves of chapter 6 against the eigenvalue sign on a grid."""

from __future__ import annotations

import numpy as np
import pytest

from shimmylib.thesis.ch6_stability import crossings, hopf_map


@pytest.mark.parametrize("tyre", ["mct"])
def test_hopf_curves_agree_with_eigenvalue_sign_on_grid(tyre):
    names = ("e", "k_psi")
    bounds = {"e": (0.0, 0.5), "k_psi": (8e3, 42e3)}
    e = np.linspace(0.0, 0.5, 101)
    k = np.array([12e3, 20e3, 30e3, 40e3])
    curves, G = hopf_map(tyre, names, bounds, seeds=[20e3, 40e3], grid=(e, k),
                         V=150 / 3.6, zeta_s=0.02)  # fmt: skip
    de = e[1] - e[0]
    for row, level in enumerate(k):
        sign = G[row] > 0
        changes = e[:-1][sign[:-1] != sign[1:]] + de / 2  # midpoints of sign changes
        cross = np.sort(np.concatenate([crossings(c, names, level) for c in curves]))
        cross = cross[(cross > e[0]) & (cross < e[-1])]
        # every sign change of max Re(lambda) has a Hopf curve crossing within one grid cell,
        # and every curve crossing a sign change: the two descriptions are one boundary
        assert len(cross) == len(changes), (level, cross, changes)
        np.testing.assert_allclose(cross, changes, atol=de)
