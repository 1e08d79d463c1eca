"""The user's path end to end, on a gear and a tyre that are not the thesis's.

The tyre is tests/data/large_tyre.tir, an invented larger tyre at 10 kN
nominal load; the gear is a heavier nose gear (masses, inertias, yaw
stiffness and load of our own choosing). Each result is checked against a
second, independent route: the modes against the eigenvalues of the Jacobian,
the continued Hopf curve against the eigenvalue grid and against the
eigenvalues on the curve, the located turning point against the curve's
stored points, and the continued limit cycle against a time simulation that
settles on it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import shimmylib as sl

TYRE = Path(__file__).parent / "data" / "large_tyre.tir"


@pytest.fixture(scope="module")
def gear():
    p = sl.load_parameters()
    g = p.replace(
        m_w=40.0, I_wz=1.8, m_s=45.0, I_sz=3.0, k_psi=6.0e4, d_psi=2.0,
        F_z=9000.0, sigma_mf=0.55, e=0.15, V=20.0, zeta_s=0.02,
    )  # fmt: skip
    return g.with_tyre(sl.read_tir(TYRE))


@pytest.fixture(scope="module")
def model(gear):
    return sl.trailing_wheel("m", params=gear, lateral=False, zeta7="acos")


def test_with_tyre_takes_the_tyre_entries_only(gear):
    p = sl.load_parameters()
    tyre = sl.read_tir(TYRE)
    assert gear["F_z0"] == 10000.0 and gear["R_0"] == 0.45  # from the file
    assert gear["F_z"] == 9000.0 and gear["m_w"] == 40.0  # the gear's own
    assert gear["sigma_mf"] == 0.55 and gear["V"] == 20.0
    assert "large_tyre.tir, line" in gear.source("pKy1")
    for name in tyre:
        assert gear[name] == tyre[name]
    changed = {
        "m_w",
        "I_wz",
        "m_s",
        "I_sz",
        "k_psi",
        "d_psi",
        "F_z",
        "sigma_mf",
        "e",
        "V",
        "zeta_s",
    }
    assert all(gear[n] == p[n] for n in p if n not in tyre and n not in changed)
    with pytest.raises(sl.ParameterError, match="read_tir"):
        p.with_tyre({"pKy1": 1.0})
    with pytest.raises(sl.ParameterError, match="tyre property-file entries only"):
        p.with_tyre(p)


def test_modes_agree_with_the_eigenvalues_of_the_jacobian(model):
    df = sl.modes(model)
    assert list(df.columns) == [
        "eigenvalue", "frequency_Hz", "damping_ratio", "kind", "name", "stable"
    ]  # fmt: skip
    lam = np.linalg.eigvals(model.jac(model.equilibrium))
    upper = np.sort_complex(lam[lam.imag >= 0])
    np.testing.assert_allclose(np.sort_complex(df.eigenvalue.to_numpy()), upper, rtol=1e-12)
    osc = df[df.kind == "oscillatory"].iloc[0]
    assert osc["name"] == "suspension yaw"
    assert osc["frequency_Hz"] == pytest.approx(osc["eigenvalue"].imag / (2 * np.pi))
    assert osc["damping_ratio"] == pytest.approx(-osc["eigenvalue"].real / abs(osc["eigenvalue"]))
    assert osc["stable"] == (osc["eigenvalue"].real < 0)


@pytest.fixture(scope="module")
def smap(model):
    return sl.stability_map(model, ("e", -0.5, 0.8), ("V", 5.0, 60.0), grid=(31, 31))


def test_stability_map_hopf_curve_agrees_with_the_eigenvalue_grid(model, smap):
    assert len(smap.hopf) == 1
    assert smap.unexplained.empty, smap.unexplained
    # on the curve, the critical pair sits on the imaginary axis
    df = smap.hopf[0].points
    for i in range(0, len(df), max(1, len(df) // 8)):
        p = {**model.params, "e": df.e.iloc[i], "V": df.V.iloc[i]}
        lam = np.linalg.eigvals(model.jac(model.equilibrium, p))
        k = np.argmin(np.abs(lam - 1j * df.omega.iloc[i]))
        assert abs(lam[k].real) < 1e-7 * abs(lam[k])
    # the grid is unstable inside the curve and stable far outside it
    ga, gb, G = smap.grid
    assert np.nanmax(G) > 0 and np.nanmin(G) < 0


def test_the_lowest_critical_speed_is_located_not_read_off(model, smap):
    row = smap.special[smap.special.kind == "min_V"]
    assert len(row) == 1
    e_m, V_m, om = row.e.iloc[0], row.V.iloc[0], row.omega.iloc[0]
    stored = smap.hopf[0].points
    assert V_m <= stored.V.min() + 1e-9  # below every stored point of the curve
    assert V_m < stored.V.min() - 1e-6 or np.min(np.abs(stored.e - e_m)) < 1e-6
    # it is on the curve, and the curve's speed is stationary there: a Hopf point at V_m
    lam = np.linalg.eigvals(model.jac(model.equilibrium, {**model.params, "e": e_m, "V": V_m}))
    k = np.argmin(np.abs(lam - 1j * om))
    assert abs(lam[k].real) < 1e-8 * abs(lam[k])
    for de in (-0.02, 0.02):  # just below V_m the equilibrium is stable on both sides
        p = {**model.params, "e": e_m + de, "V": V_m - 1e-3}
        assert np.linalg.eigvals(model.jac(model.equilibrium, p)).real.max() < 0
    # the figure draws it
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    smap.plot(ax, yscale=3.6, ylabel="V (km/h)")
    assert len(ax.lines) >= 2
    plt.close(fig)


@pytest.fixture(scope="module")
def cycles(model):
    return sl.limit_cycles(model, "e", (-0.5, 0.8), ntst=20, max_points=200, ds_max=0.5)


def test_limit_cycles_one_closed_branch_between_the_two_hopf_points(model, cycles):
    assert len(cycles) == 1  # the closed branch appears once
    b = cycles[0]
    assert "Hopf" in b.stop_reason
    assert {"e", "period", "max_psi", "min_psi", "stable"} <= set(b.points.columns)
    assert b.points.max_psi.max() > 0.1


def test_a_simulation_settles_on_the_continued_cycle(model, cycles):
    b = cycles[0]
    i = int(np.argmax(b.points.max_psi.to_numpy()))
    row = b.points.iloc[i]
    assert row.stable
    t, X = b.orbit(i)
    m = sl.trailing_wheel("m", params=dict(model.params, e=float(row.e)), zeta7="acos")
    # model m is not stiff: DOP853 (1.2 s) gives Radau's orbit (24 s) to 3e-8
    res = sl.simulate(m, 6.0, x0=0.97 * X[0], t_eval=np.linspace(6.0 - row.period, 6.0, 2001),
                      rtol=1e-9, atol=1e-11, method="DOP853")  # fmt: skip
    assert res.completed
    assert res["psi"].max() == pytest.approx(row.max_psi, rel=1e-4)
    assert -res["psi"].min() == pytest.approx(-row.min_psi, rel=1e-4)
