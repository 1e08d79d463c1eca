"""sl.stability_map on chapter 2's string tyres: the continued map against the chapter 2 grid.

The chapter 2 route (``analysis.linear.eigenvalue_map``) evaluates the
symbolically derived linear trailing wheel on a grid; ``sl.stability_map``
continues the Hopf curves of the generated model of the same tyre on the
same suspension. Both must agree: the grids to rounding, and every stability
change of the grid must lie on a continued curve.
"""

from __future__ import annotations

import numpy as np
import pytest

import shimmylib as sl
from shimmylib.analysis.linear import eigenvalue_map


@pytest.mark.parametrize("tyre", ["straight_tangent", "kluiters"])
def test_stability_map_of_a_string_tyre_matches_the_chapter_2_grid(tyre):
    p = sl.load_parameters().replace(zeta_s=0.0, k_psi=20e3)
    model = sl.trailing_wheel(tyre, params=p)
    smap = sl.stability_map(model, ("e", -0.3, 0.6), ("V", 5.0, 40.0), grid=(19, 15))
    ga, gb, G = smap.grid
    ref = eigenvalue_map(tyre, False, ("e", ga), ("V", gb), p)
    np.testing.assert_allclose(G, ref.max_real, rtol=1e-9, atol=1e-9 * np.abs(G).max())
    assert smap.hopf, "no Hopf curve found"
    assert smap.unexplained.empty, smap.unexplained
    for h in smap.hopf:  # on each curve a complex pair sits on the imaginary axis
        for _, row in h.points.iloc[:: max(1, len(h.points) // 5)].iterrows():
            lam = np.linalg.eigvals(model.jac(model.equilibrium, {**model.params, "e": row.e,
                                                                   "V": row.V}))  # fmt: skip
            assert np.min(np.abs(lam - 1j * row.omega)) < 1e-6 * row.omega
