"""Characteristic roots of the trailing wheel with the exact-delay Von Schlippe tyre."""

from __future__ import annotations

import numpy as np
import pytest

from shimmylib.analysis.linear import eigenvalues, symbol_values, von_schlippe_eigenvalues
from shimmylib.symbolic.trailing_wheel import trailing_wheel_equations
from shimmylib.symbolic.tyre import SYMBOLS as S
from shimmylib.tyres.string import string_transfer
from shimmylib.units import from_kmh


def _singular(lateral, s, **point):
    """Smallest singular value of M s^2 + D s + K - B H(s) T, relative to its terms."""
    vals = symbol_values(**point)
    sub = {S[k]: float(v) for k, v in vals.items()}
    tw = trailing_wheel_equations(lateral)
    lin = tw.linear
    M, D, K, B = (np.array(x.subs(sub), dtype=float) for x in (lin.M, lin.D, lin.K, lin.B))
    T = np.array(tw.y_w.col_join(tw.psi).subs(sub), dtype=float)
    p = s / vals["V"]
    H = np.array(
        [[string_transfer("von_schlippe", o, i, p) for i in ("y", "psi")] for o in ("Fy", "Mz")]
    )
    terms = (M * s**2, D * s, K, B @ H @ T)
    Z = terms[0] + terms[1] + terms[2] - terms[3]
    return np.linalg.svd(Z, compute_uv=False)[-1] / sum(np.linalg.norm(x) for x in terms)


@pytest.mark.parametrize("lateral", [False, True])
def test_roots_solve_the_delay_characteristic_equation(lateral):
    point = {"e": 0.1, "k_psi": 45e3, "V": from_kmh(60.0), "d_psi": 2.0}
    roots = von_schlippe_eigenvalues(lateral, **point)
    finite = roots[np.isfinite(roots)]
    assert finite.size >= (3 if lateral else 2)
    for s in finite:
        assert _singular(lateral, s, **point) < 1e-10
    # distinct roots only
    assert len({(round(z.real, 6), round(z.imag, 6)) for z in finite}) == finite.size


def test_close_to_kluiters_at_long_wavelengths():
    """At 200 km/h the shimmy wavelength is ~ 80 contact lengths: Pade is excellent."""
    e = np.linspace(-0.05, 0.45, 6)
    vs = von_schlippe_eigenvalues(True, e=e, V=from_kmh(200.0), k_psi=20e3)
    kl = eigenvalues("kluiters", True, e=e, V=from_kmh(200.0), k_psi=20e3)
    # the two least stable (suspension) pairs
    np.testing.assert_allclose(vs[:, :4], kl[:, :4], rtol=2e-4)


def test_kluiters_boundary_shift_of_fig_2_13_is_real():
    """Fig. 2.13: at e = 0.1 m, k_psi = 45 kNm/rad, 60 km/h the straight tangent tyre
    is unstable (above P2) while Kluiters is stable; the exact delay agrees with Kluiters."""
    point = {"e": 0.1, "k_psi": 45e3, "V": from_kmh(60.0)}
    st = eigenvalues("straight_tangent", True, **point)[0]
    kl = eigenvalues("kluiters", True, **point)[0]
    vs = von_schlippe_eigenvalues(True, **point)[0]
    assert st.real > 0 and kl.real < 0 and vs.real < 0
    assert vs == pytest.approx(kl, rel=1e-4)


def test_stability_verdict_grid_agrees_with_kluiters():
    E, K = np.meshgrid(np.linspace(-0.1, 0.25, 15), np.linspace(1e3, 60e3, 12))
    vs = von_schlippe_eigenvalues(True, e=E, k_psi=K, V=from_kmh(120.0))
    kl = eigenvalues("kluiters", True, e=E, k_psi=K, V=from_kmh(120.0))
    assert np.all(np.isfinite(vs[..., 0]))
    off = np.abs(kl[..., 0].real) > 0.05  # away from the boundary
    assert np.array_equal((vs[..., 0].real < 0)[off], (kl[..., 0].real < 0)[off])


def test_rejects_varying_string_parameters():
    with pytest.raises(ValueError, match="same string parameters"):
        von_schlippe_eigenvalues(False, sigma_string=np.array([0.4, 0.5]))
