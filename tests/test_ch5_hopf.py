"""Chapter 5: Hopf points, pitchfork and Hopf curves against formulas and eigenvalue grids."""

import numpy as np
import pytest

from shimmylib import continuation as cont
from shimmylib.thesis import chapter5 as sb


@pytest.fixture(scope="module")
def m0():
    return sb.shimmy_model("m", zeta_s=0.0, e=-0.1)


def test_hopf_points_of_m_are_minus_tp_and_sigma(m0):
    """Sec. 5.1.1: without damping the Hopf points of model m sit at -t_p and sigma."""
    e1, e2 = sb.hopf_trails(m0)
    assert e1 == pytest.approx(-0.03762, abs=1e-12)  # t_p = D_t0 at 4 kN (reading notes)
    hs = sb.hopf_points(m0, "e", (-0.9, 0.7))
    assert len(hs) == 2
    assert hs[0].params["e"] == pytest.approx(e1, abs=1e-8)
    assert hs[1].params["e"] == pytest.approx(e2, abs=1e-8)


def test_pitchfork_is_the_formula(m0):
    """The branch point of straight running is at e = -(t_p + k_psi/C_Fa) = -0.787 m."""
    br = sb.equilibrium_branch(m0, "e", (-1.5, 0.6))
    bps = br.of_kind("BP")
    assert len(bps) == 1
    e_pf = sb.pitchfork_trail(m0)
    assert e_pf == pytest.approx(-0.787, abs=5e-4)
    assert bps[0].params["e"] == pytest.approx(e_pf, abs=1e-8)
    # the yawed branch exists for more negative trails only and is stable there
    yawed = cont.equilibria(m0, bps[0], "e", (-1.5, -0.5))
    df = yawed.points[np.abs(yawed.points["psi"]) > 1e-3]
    assert (df["e"] < e_pf).all() and df["stable"].all()


def _on_zero_contour(model, curve, names, spans, n=9):
    """At sampled points of a Hopf curve, straight running changes stability across it."""
    a, b = names
    df = curve.points
    idx = np.linspace(2, len(df) - 3, n).astype(int)
    checked = 0
    for i in idx:
        pa, pb = df[a].iloc[i], df[b].iloc[i]
        da = np.gradient(df[a].to_numpy())[i] / spans[0]
        db = np.gradient(df[b].to_numpy())[i] / spans[1]
        nrm = np.hypot(da, db)
        # step normal to the curve, 1 % of the span each way
        na, nb = -db / nrm * spans[0] * 0.01, da / nrm * spans[1] * 0.01
        G = sb.stability_grid(model, names, ([pa - na, pa + na], [pb - nb, pb + nb]))
        lo, hi = G[0, 0], G[1, 1]
        if np.isfinite(lo) and np.isfinite(hi):
            assert lo * hi < 0, f"no stability change across the curve at {a}={pa}, {b}={pb}"
            checked += 1
    return checked


@pytest.mark.parametrize("tyre,zeta", [("m", 0.0), ("m", 0.02), ("mc", 0.02)])
def test_hopf_curves_e_Fz_agree_with_eigenvalue_grid(tyre, zeta):
    """Fig. 5.4: continued Hopf curves separate stable and unstable cells of a coarse grid."""
    model = sb.shimmy_model(tyre, zeta_s=zeta, e=0.0)
    bounds = {"e": (-0.1, 0.7), "F_z": (1500.0, 6500.0)}
    curves = sb.hopf_curves(model, ("e", "F_z"), bounds)
    assert curves
    for c in curves:
        assert _on_zero_contour(model, c, ("e", "F_z"), (0.8, 5000.0)) >= 5
    # and the grid has no unstable region the curves miss: every sign change of the
    # grid along e lies close to a curve
    E = np.linspace(-0.09, 0.65, 38)
    F = np.linspace(2000.0, 6000.0, 9)
    G = sb.stability_grid(model, ("e", "F_z"), (E, F))
    for j, fz in enumerate(F):
        crossings = E[:-1][np.diff(np.sign(G[j])) != 0]
        for ec in crossings:
            d = min(np.min(np.hypot((c.points["e"] - ec) / 0.8, (c.points["F_z"] - fz) / 5e3))
                    for c in curves)  # fmt: skip
            assert d < 0.04, f"grid crossing at e = {ec:.3f}, F_z = {fz:.0f} not on a Hopf curve"


def test_zeta0_hopf_curves_of_m_are_analytic(m0):
    """Fig. 5.4a: the curves are e = -t_p(F_z) and e = sigma."""
    curves = sb.hopf_curves(m0, ("e", "F_z"), {"e": (-0.2, 0.7), "F_z": (1500.0, 6500.0)})
    assert len(curves) == 2
    for c in curves:
        for _, row in c.points.iloc[::5].iterrows():
            mdl = sb.shimmy_model("m", zeta_s=0.0, F_z=row["F_z"])
            e1, e2 = sb.hopf_trails(mdl)
            target = e1 if row["e"] < 0.2 else e2
            assert row["e"] == pytest.approx(target, abs=1e-7)


def test_hopf_curves_find_the_mct_island_at_50_kmh():
    """Fig. 5.15: mct with lateral flexibility at 50 km/h has an isolated unstable island;
    with a coarse grid the curve search finds a closed Hopf curve around it, and every
    stability change of a finer grid lies on a continued curve."""
    from shimmylib.units import from_kmh

    model = sb.shimmy_model("mct", lateral=True, zeta_s=0.0, e=0.0, V=from_kmh(50.0))
    names = ("e", "k_psi")
    bounds = {"e": (-0.15, 0.55), "k_psi": (5e3, 60e3)}
    coarse = (np.linspace(-0.15, 0.55, 36), np.linspace(5e3, 60e3, 23))
    curves = sb.hopf_curves(model, names, bounds, grid=coarse)
    assert len(curves) >= 2
    for c in curves:
        assert _on_zero_contour(model, c, names, (0.7, 55e3)) >= 5
    E = np.linspace(-0.1, 0.5, 31)
    K = np.linspace(10e3, 50e3, 9)
    G = sb.stability_grid(model, names, (E, K))
    for j, k in enumerate(K):
        for ec in E[:-1][np.diff(np.sign(G[j])) != 0]:
            d = min(np.min(np.hypot((c.points["e"] - ec) / 0.7, (c.points["k_psi"] - k) / 55e3))
                    for c in curves)  # fmt: skip
            assert d < 0.04, f"grid crossing at e = {ec:.3f}, k_psi = {k:.0f} not on a Hopf curve"
