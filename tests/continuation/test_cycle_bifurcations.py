"""Branch switching at PD and BP of cycles; PD and torus curves; their codim-2 points.

The test problems of :mod:`shimmylib.continuation.examples` have every answer in
closed form (a unit cycle with a mode in a half-turning frame).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from shimmylib import continuation as cont
from shimmylib.continuation.examples import period_doubling_example, torus_example, unit_cycle

TWO_PI = 2 * np.pi


def with_decoupled_pair(base: cont.ODE, name: str, at: float, omega: float) -> cont.ODE:
    """``base`` with a decoupled z' = (p[name] - at + i omega) z - |z|^2 z appended: at
    rest (z = 0) a multiplier pair exp(2 pi (p[name] - at +- i omega)) on a cycle of
    period 2 pi, through the unit circle at p[name] = at."""
    n = len(base.states)

    def f(x, p):
        a = p[name] - at
        z1, z2 = x[n], x[n + 1]
        r2 = z1**2 + z2**2
        return np.concatenate([base.f(x[:n], p), [a * z1 - omega * z2 - r2 * z1,
                                                  omega * z1 + a * z2 - r2 * z2]])  # fmt: skip

    return cont.ODE(f, dict(base.params), states=[*base.states, "z1", "z2"])


@pytest.fixture(scope="module")
def pd_point():
    sys = period_doubling_example().replace(nu=0.3)
    lc = cont.cycles(sys, unit_cycle(5), "mu", (-0.3, 0.3), ntst=10)
    (pd,) = lc.of_kind("PD")
    return sys, lc, pd


def test_pd_point_exact_and_under_refinement(pd_point):
    sys, lc, pd = pd_point
    assert abs(pd.params["mu"] - 0.09) < 1e-8
    assert abs(pd.data["multiplier"] + 1) < 1e-8
    assert np.min(np.abs(pd.data["multipliers"] + 1)) < 1e-8
    for ntst in (5, 20):
        lc2 = cont.cycles(sys, unit_cycle(5), "mu", (-0.3, 0.3), ntst=ntst)
        (pd2,) = lc2.of_kind("PD")
        assert abs(pd2.params["mu"] - 0.09) < 1e-8


def test_switch_at_pd_gives_the_doubled_cycle(pd_point):
    sys, _, pd = pd_point
    br = cont.cycles(sys, pd, "mu", (0.0, 0.3))
    df = br.points
    assert br.stop_reason == "reached the bound mu = 0.3"
    # the period-doubled cycle: period 2 T = 4 pi at the point and all along
    assert abs(df.period.iloc[0] - 2 * TWO_PI) < 1e-6
    assert np.max(np.abs(df.period - 2 * TWO_PI)) < 1e-6
    assert np.all(df.mu >= 0.09 - 1e-9)  # supercritical: it exists past the PD
    assert np.max(np.abs(df.max_u**2 - (df.mu - 0.09))) < 1e-8  # |xi|^2 = mu - nu^2
    assert df.stable.iloc[1:].all()
    assert not br.of_kind("BP") and not br.of_kind("LPC")  # its start is not reported


def test_doubled_period_against_simulation(pd_point):
    sys, _, pd = pd_point
    br = cont.cycles(sys, pd, "mu", (0.0, 0.3), user_points={"mu": [0.25]})
    (uz,) = br.of_kind("UZ")
    p = dict(sys.params, mu=0.25)
    sol = solve_ivp(lambda t, z: sys.f(z, p), (0, 120), [1.0, 0.0, 0.1, 0.02, 0.0],
                    method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)  # fmt: skip
    # sections y = 0 upwards: the (x, y) cycle repeats every 2 pi, the orbit every 4 pi
    ts = np.linspace(60, 120, 600001)
    Y = sol.sol(ts)
    k = np.flatnonzero((Y[1, :-1] < 0) & (Y[1, 1:] >= 0))
    tc = ts[k] - Y[1, k] * (ts[k + 1] - ts[k]) / (Y[1, k + 1] - Y[1, k])
    uc = np.array([sol.sol(t)[2] for t in tc])
    assert np.all(uc[1:] * uc[:-1] < 0)  # u alternates: period two in the section
    period = np.mean(tc[2:] - tc[:-2])
    assert abs(period - uz.data["period"]) < 1e-6
    assert abs(np.max(np.abs(uc)) - br.points.max_u[uz.index]) < 1e-4


def test_pd_curve_and_fold_flip(pd_point):
    sys, _, pd = pd_point
    pc = cont.period_doubling_curve(sys, pd, ("mu", "nu"), {"mu": (-0.1, 0.5), "nu": (0.0, 0.7)})
    df = pc.points
    assert pc.curve == "PD curve"
    assert np.max(np.abs(df.mu - df.nu**2)) < 1e-6
    assert np.max(np.abs(df.multiplier + 1)) < 1e-8
    assert df.nu.min() == 0.0 and df.nu.max() == 0.7
    (lppd,) = pc.of_kind("LPPD")
    assert abs(lppd.params["nu"] - 0.5) < 1e-8 and abs(lppd.params["mu"] - 0.25) < 1e-8
    mult = lppd.data["multipliers"]
    assert np.sum(np.abs(mult - 1) < 1e-6) == 2 and np.min(np.abs(mult + 1)) < 1e-8


@pytest.fixture(scope="module")
def ns_point():
    sys = torus_example()
    lc = cont.cycles(sys, unit_cycle(4), "mu", (-0.3, 0.3), ntst=10)
    (ns,) = lc.of_kind("NS")
    return sys, lc, ns


def test_ns_point_exact(ns_point):
    sys, lc, ns = ns_point
    assert abs(ns.params["mu"] - 0.04) < 1e-8
    assert abs(ns.data["theta"] - (np.pi - TWO_PI * 0.2)) < 1e-8
    assert not lc.of_kind("PD")


def test_torus_curve_with_strong_resonances(ns_point):
    sys, _, ns = ns_point
    tc = cont.torus_curve(sys, ns, ("mu", "beta"), {"mu": (-0.5, 0.5), "beta": (-0.1, 0.1)})
    df = tc.points
    assert tc.curve == "NS curve"
    assert np.max(np.abs(df.mu - df.beta)) < 1e-6
    # beta = ((pi - theta) / 2 pi)^2 (theta(beta) itself is ill-conditioned at beta = 0)
    assert np.max(np.abs(df.beta - ((np.pi - df.theta) / TWO_PI) ** 2)) < 1e-8
    # R3 at theta = 2 pi / 3 (sqrt(beta) = 1/6), R4 at pi / 2 (sqrt(beta) = 1/4)
    (r3,) = tc.of_kind("R3")
    (r4,) = tc.of_kind("R4")
    assert abs(r3.params["beta"] - 1 / 36) < 1e-8 and abs(r4.params["beta"] - 1 / 16) < 1e-8
    # the curve ends at the 1:2 resonance at the origin, where the pair meets at -1
    (r2,) = tc.of_kind("R2")
    assert abs(r2.params["mu"]) < 1e-6 and abs(r2.params["beta"]) < 1e-6
    assert "1:2 resonance (R2)" in tc.stop_reason
    assert df.beta.min() > -1e-6


def test_the_torus_curve_ends_at_the_1_1_resonance(ns_point):
    """theta = pi - 2 pi sqrt(beta) reaches 0 at beta = 1/4: the pair meets at +1 (R1)."""
    sys, _, ns = ns_point
    tc = cont.torus_curve(sys, ns, ("mu", "beta"), {"mu": (-0.5, 0.5), "beta": (0.01, 0.3)})
    (r1,) = tc.of_kind("R1")
    assert abs(r1.params["beta"] - 0.25) < 1e-8 and abs(r1.params["mu"] - 0.25) < 1e-8
    assert abs(r1.data["theta"]) < 1e-8
    # the pair at +1: a double multiplier, each of the two found only to about the
    # square root of the discretisation error, their sum and product far better
    mult = np.sort_complex(np.asarray(r1.data["multipliers"]))
    pair = mult[np.argsort(np.abs(mult - 1))[1:3]]  # the trivial one is closest
    assert abs(pair.sum() - 2) < 1e-3 and abs(np.prod(pair) - 1) < 1e-6
    assert np.max(np.abs(pair - 1)) < 0.05
    assert "1:1 resonance (R1)" in tc.stop_reason
    assert tc.points.beta.max() <= 0.25 + 1e-8
    assert [s.kind for s in tc.special] == ["R3", "R4", "R1"]


def test_double_ns_on_the_torus_curve():
    """A decoupled z' = (beta - 0.07 + 0.3 i) z - |z|^2 z puts a second pair
    exp(2 pi (beta - 0.07 +- 0.3 i)) through the unit circle on the torus curve
    mu = beta at beta = 0.07 (double Neimark-Sacker)."""
    sys = with_decoupled_pair(torus_example(), "beta", 0.07, 0.3)
    ns = cont.cycles(sys, unit_cycle(6), "mu", (-0.3, 0.3), ntst=10).of_kind("NS")[0]
    tc = cont.torus_curve(sys, ns, ("mu", "beta"), {"mu": (-0.5, 0.5), "beta": (0.01, 0.1)})
    (nsns,) = tc.of_kind("NSNS")
    assert abs(nsns.params["beta"] - 0.07) < 1e-8 and abs(nsns.params["mu"] - 0.07) < 1e-8
    mult = np.asarray(nsns.data["multipliers"])
    followed = np.exp(1j * (np.pi - TWO_PI * np.sqrt(0.07)))  # the pair of the curve
    assert np.min(np.abs(mult - followed)) < 1e-6
    assert np.min(np.abs(mult - np.exp(0.6j * np.pi))) < 1e-6  # the second pair
    assert abs(nsns.data["theta"] - np.angle(followed)) < 1e-8
    assert [s.kind for s in tc.special] == ["R3", "R4", "NSNS"]
    assert tc.stop_reason.endswith("forward: reached the bound beta = 0.1")


def test_near_resonance_crossing_reported_once():
    """beta = 1e-6: the pair crosses the unit circle 6e-3 rad from -1 (near 1:2)."""
    sys = torus_example().replace(beta=1e-6)
    lc = cont.cycles(sys, unit_cycle(4), "mu", (-0.3, 0.3), ntst=10)
    kinds = [s.kind for s in lc.special]
    assert kinds == ["NS"], kinds
    assert abs(lc.special[0].params["mu"] - 1e-6) < 1e-8


def branch_point_system() -> cont.ODE:
    def f(x, p):
        r2 = x[0] ** 2 + x[1] ** 2
        return np.array([x[0] - x[1] - x[0] * r2, x[0] + x[1] - x[1] * r2,
                         p["s"] * x[2] - x[2] ** 3])  # fmt: skip

    return cont.ODE(f, {"s": -0.4})


def test_switch_at_branch_point_of_cycles():
    sys = branch_point_system()
    lc = cont.cycles(sys, unit_cycle(3), "s", (-0.4, 0.4))
    (bp,) = lc.of_kind("BP")
    other = cont.cycles(sys, bp, "s", (-0.4, 0.4))
    df = other.points
    assert np.max(np.abs(lc.points.max_x2)) < 1e-10  # the first branch: w = 0
    # the other branch: w = +-sqrt(s), both halves, from the bound to the bound
    assert df.s.iloc[0] == 0.4 and df.s.iloc[-1] == 0.4
    assert np.max(np.abs(df.max_x2**2 - df.s)) < 1e-6
    assert df.max_x2.min() < -0.6 and df.max_x2.max() > 0.6
    assert not other.of_kind("LPC") and not other.of_kind("BP")
    same = cont.cycles(sys, bp, "s", (-0.4, 0.4), switch=False)
    assert np.max(np.abs(same.points.max_x2)) < 1e-10


def test_switching_refuses_what_it_cannot_do(pd_point):
    sys, lc, pd = pd_point
    with pytest.raises(cont.ContinuationError, match="switch must be True or False"):
        cont.cycles(sys, pd, "mu", (0.0, 0.3), switch="yes")
    not_pd = cont.SpecialPoint("PD", dict(pd.params), pd.x, dict(pd.data, multipliers=[1, 0.5]))
    with pytest.raises(cont.ContinuationError, match="not a period doubling"):
        cont.cycles(sys, not_pd, "mu", (0.0, 0.3))
    bp = cont.SpecialPoint("BP", dict(pd.params), pd.x, {"orbit": pd.data["orbit"]})
    with pytest.raises(cont.ContinuationError, match="no orbit or tangent"):
        cont.cycles(sys, bp, "mu", (0.0, 0.3))
    with pytest.raises(cont.ContinuationError, match="must be a 'NS' point"):
        cont.torus_curve(sys, pd, ("mu", "nu"), {"mu": (0, 1), "nu": (0, 1)})


def test_cycle_special_points_carry_their_critical_multiplier(pd_point, ns_point):
    _, lc, pd = pd_point
    _, _, ns = ns_point
    assert abs(pd.data["multiplier"] + 1) < 1e-8
    assert abs(abs(ns.data["multiplier"]) - 1) < 1e-8 and ns.data["multiplier"].imag > 0
    # a fold of cycles: r^2 = 1 + b r^4 ... here the Bautin normal form
    bautin = cont.ODE(
        lambda x, p: np.array(
            [
                p["b1"] * x[0]
                - x[1]
                + (x[0] ** 2 + x[1] ** 2) * x[0]
                - (x[0] ** 2 + x[1] ** 2) ** 2 * x[0],
                x[0]
                + p["b1"] * x[1]
                + (x[0] ** 2 + x[1] ** 2) * x[1]
                - (x[0] ** 2 + x[1] ** 2) ** 2 * x[1],
            ]
        ),
        {"b1": 0.2},
    )
    eq = cont.equilibria(bautin, [0.0, 0.0], "b1", (-0.5, 0.5))
    lc = cont.cycles(bautin, eq.of_kind("H")[0], "b1", (-0.5, 0.5))
    (lpc,) = lc.of_kind("LPC")
    assert abs(lpc.params["b1"] + 0.25) < 1e-8
    assert abs(lpc.data["multiplier"] - 1) < 1e-6


def test_fold_ns_on_the_torus_curve():
    """A decoupled w' = (beta - 0.05) w - w^3 puts a real multiplier exp(2 pi (beta - 0.05))
    through +1 on the torus curve mu = beta at beta = 0.05 (fold-Neimark-Sacker)."""
    base = torus_example()

    def f(z, p):
        return np.append(base.f(z[:4], p), (p["beta"] - 0.05) * z[4] - z[4] ** 3)

    sys = cont.ODE(f, dict(base.params), states=[*base.states, "w"])
    ns = cont.cycles(sys, unit_cycle(5), "mu", (-0.3, 0.3), ntst=10).of_kind("NS")[0]
    tc = cont.torus_curve(sys, ns, ("mu", "beta"), {"mu": (-0.5, 0.5), "beta": (0.01, 0.1)})
    (lpns,) = tc.of_kind("LPNS")
    assert abs(lpns.params["beta"] - 0.05) < 1e-8 and abs(lpns.params["mu"] - 0.05) < 1e-8
    mult = lpns.data["multipliers"]
    assert np.sum(np.abs(mult - 1) < 1e-6) == 2  # the trivial one and the fold's


def test_flip_ns_on_the_pd_curve():
    """A decoupled z' = (nu - 0.3 + 0.7 i) z - |z|^2 z puts a complex pair
    exp(2 pi (nu - 0.3 +- 0.7 i)) through the unit circle on the PD curve at nu = 0.3."""
    sys = with_decoupled_pair(period_doubling_example(), "nu", 0.3, 0.7)
    pd = cont.cycles(sys, unit_cycle(7), "mu", (-0.3, 0.3), ntst=10).of_kind("PD")[0]
    pc = cont.period_doubling_curve(sys, pd, ("mu", "nu"), {"mu": (-0.1, 0.5), "nu": (0.0, 0.45)})
    (pdns,) = pc.of_kind("PDNS")
    assert abs(pdns.params["nu"] - 0.3) < 1e-8 and abs(pdns.params["mu"] - 0.09) < 1e-8
    mult = pdns.data["multipliers"]
    assert np.min(np.abs(mult - np.exp(2j * np.pi * 0.7))) < 1e-6
