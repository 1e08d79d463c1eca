"""Limit cycles by collocation: exact normal-form answers, series, orders, simulation."""

import numpy as np
import pytest
from cont_systems import bautin, hopf_normal_form, lorenz, van_der_pol, vdp_period
from scipy.integrate import solve_ivp

from shimmylib import continuation as cont


def hopf_start(sys, lo=-0.5, hi=0.5):
    eq = cont.equilibria(sys, [0.0] * sys.n, "mu", (lo, hi))
    return eq.of_kind("H")[0]


@pytest.mark.parametrize("a,b,w", [(-1.0, 0.3, 2.0), (0.5, -0.7, 1.3)])
def test_hopf_normal_form_cycles(a, b, w):
    sys = hopf_normal_form(a, b, w)
    lc = cont.cycles(sys, hopf_start(sys), "mu", (-0.5, 0.5))
    df = lc.points.iloc[1:]
    r2 = -df.mu / a
    assert (r2 > 0).all() and len(df) > 8
    # Amplitude from the polynomial, period, and the radial multiplier exp(-2 mu T).
    assert np.max(np.abs(df.max_x**2 - r2)) < 1e-10
    assert np.max(np.abs(df.min_y + np.sqrt(r2))) < 1e-10
    assert np.max(np.abs(df.period - 2 * np.pi / (w + b * r2))) < 1e-10
    for i in range(1, len(lc.points)):
        mult = lc.eigenvalues[i]
        k = np.argmin(np.abs(mult - 1))
        other = np.delete(mult, k)[0]
        row = lc.points.iloc[i]
        assert abs(mult[k] - 1) < 1e-6
        assert abs(other / np.exp(-2 * row.mu * row.period) - 1) < 1e-8
    assert (df.stable == (a < 0)).all()
    assert lc.stop_reason.startswith("reached the bound")
    assert not lc.special


@pytest.mark.parametrize("a", [-1.0, 0.5])
@pytest.mark.parametrize("c", [-1.0, 0.2])
def test_the_hopf_point_of_a_cycle_branch_has_the_stability_of_its_other_modes(a, c):
    """At zero amplitude the critical multiplier is 1 twice; the verdict is the third mode's."""
    plane = hopf_normal_form(a, 0.3, 2.0)

    def f(x, p):
        return np.concatenate([plane.f(x[:2], p), [c * x[2]]])

    def jac(x, p):
        J = np.zeros((3, 3))
        J[:2, :2] = plane.jac(x[:2], p)
        J[2, 2] = c
        return J

    sys = cont.ODE(f, {"mu": -0.5}, jac, lambda x, p, name: np.array([x[0], x[1], 0.0]),
                   states=["x", "y", "w"])  # fmt: skip
    lc = cont.cycles(sys, hopf_start(sys), "mu", (-0.5, 0.5), max_points=6)
    assert abs(lc.points.max_x.iloc[0]) < 1e-12  # the Hopf point itself
    assert bool(lc.points.stable.iloc[0]) == (c < 0)
    assert (lc.points.stable.iloc[1:] == (a < 0 and c < 0)).all()


def test_bautin_lpc_and_stability_by_simulation():
    sys = bautin(1.0)
    eq = cont.equilibria(sys, [0.0, 0.0], "b1", (-0.5, 0.5))
    (h,) = eq.of_kind("H")
    lc = cont.cycles(sys, h, "b1", (-0.5, 0.5), user_points={"b1": [-0.2]})
    (lpc,) = lc.of_kind("LPC")
    assert abs(lpc.params["b1"] + 0.25) < 1e-9
    x, y = lpc.data["orbit"].U.T
    assert np.max(np.abs(x**2 + y**2 - 0.5)) < 1e-8
    uz = lc.of_kind("UZ")
    assert len(uz) == 2
    inner, outer = sorted(uz, key=lambda s: s.data["orbit"].U[:, 0].max())
    r_in = np.sqrt((1 - np.sqrt(1 - 0.8)) / 2)
    r_out = np.sqrt((1 + np.sqrt(1 - 0.8)) / 2)
    assert abs(inner.data["orbit"].U[:, 0].max() - r_in) < 1e-10
    assert abs(outer.data["orbit"].U[:, 0].max() - r_out) < 1e-10
    st = lc.points.stable.to_numpy()
    assert not st[inner.index] and st[outer.index]

    def radius_after(b1, r0, t_end=60.0):
        p = dict(sys.params, b1=b1)
        sol = solve_ivp(lambda t, x: sys.f(x, p), (0, t_end), [r0, 0.0], rtol=1e-10, atol=1e-12)
        return np.hypot(*sol.y[:, -1])

    # Both sides of the fold of cycles: inside it two cycles, beyond it none.
    assert radius_after(-0.2, r_in * 0.98) < 1e-3
    assert abs(radius_after(-0.2, r_in * 1.02) - r_out) < 1e-6
    assert abs(radius_after(-0.2, r_out * 1.05) - r_out) < 1e-6
    assert radius_after(-0.3, 0.7) < 1e-3


def test_van_der_pol_period_series_from_user_orbit():
    sys = van_der_pol(0.1)
    t = np.linspace(0, 2 * np.pi, 50)
    X = np.column_stack([2 * np.cos(t), -2 * np.sin(t)])
    lc = cont.cycles(sys, (t, X), "mu", (0.02, 0.3), user_points={"mu": [0.05, 0.2]})
    df = lc.points
    assert df.mu.min() == 0.02 and df.mu.max() == 0.3
    assert np.max(np.abs(df.period - vdp_period(df.mu))) < 1e-9
    assert [round(s.params["mu"], 12) for s in lc.of_kind("UZ")] == [0.05, 0.2]
    assert (df.trivial_multiplier_error < 1e-6).all()
    assert df.stable.all()


def test_van_der_pol_from_simulation():
    sys = van_der_pol(1.0)
    sol = solve_ivp(
        lambda t, x: sys.f(x, sys.params),
        (0, 60),
        [2.0, 0.0],
        rtol=1e-8,
        atol=1e-10,
        dense_output=True,
    )
    tt = np.linspace(40, 60, 20001)
    xs = sol.sol(tt)
    up = np.flatnonzero((xs[1, :-1] < 0) & (xs[1, 1:] >= 0))  # v crosses 0 upwards
    t0, t1 = tt[up[-2]], tt[up[-1]]
    ts = np.linspace(t0, t1, 200)
    lc = cont.cycles(sys, (ts, sol.sol(ts).T), "mu", (0.5, 1.5), max_points=20)
    k = int(np.argmin(np.abs(lc.points.mu - 1.0)))
    assert lc.points.mu.iloc[k] == 1.0
    assert abs(lc.points.period.iloc[k] - 6.663286859323130) < 1e-8


def test_mesh_refinement_orders():
    """Fixed uniform mesh: period error ~ h^(2m) (superconvergence), orbit error in the
    sup norm ~ h^(m+1); the amplitude is as accurate as the orbit."""
    sys = van_der_pol(1.0)
    sol = solve_ivp(
        lambda s, x: sys.f(x, sys.params),
        (0, 100),
        [2.0, 0.0],
        rtol=1e-10,
        atol=1e-12,
        dense_output=True,
    )
    tt = np.linspace(80, 100, 40001)
    xs = sol.sol(tt)
    up = np.flatnonzero((xs[1, :-1] < 0) & (xs[1, 1:] >= 0))
    t = np.linspace(tt[up[-2]], tt[up[-1]], 300)
    X = sol.sol(t).T
    grid = np.linspace(0.0, 1.0, 20001)

    def single(ntst, ncol):
        lc = cont.cycles(sys, (t, X), "mu", (0.5, 1.5), ntst=ntst, ncol=ncol, adapt=0, max_points=1)
        orb = lc.orbits[0]
        return (
            lc.points.period.iloc[0],
            lc.points.max_x.iloc[0],
            orb.col.evaluate(orb.U, orb.tau, grid),
        )

    T_ref, A_ref, U_ref = single(240, 6)
    for m in (2, 3):
        res = [single(N, m) for N in (20, 40, 80, 160)]
        # Period: N = 20..80 (at 160 it reaches the 1e-10 floor); orbit: N = 40..160.
        eT = np.array([abs(r[0] - T_ref) for r in res[:3]])
        eA = np.array([abs(r[1] - A_ref) for r in res[1:]])
        eU = np.array([np.max(np.abs(r[2] - U_ref)) for r in res[1:]])
        order_T = np.log2(eT[:-1] / eT[1:])
        order_U = np.log2(eU[:-1] / eU[1:])
        assert np.all(np.abs(order_T - 2 * m) < 0.5), (m, order_T)
        assert np.all(np.abs(order_U - (m + 1)) < 0.6), (m, order_U)
        assert np.all(eA <= eU * 1.001 + 1e-12), (m, eA, eU)


def test_closed_branch_between_two_hopf_points():
    def f(x, p):
        g = 1 - p["mu"] ** 2 - (x[0] ** 2 + x[1] ** 2)
        return np.array([g * x[0] - x[1], g * x[1] + x[0]])

    sys = cont.ODE(f, {"mu": -2.0})
    eq = cont.equilibria(sys, [0.0, 0.0], "mu", (-2, 2))
    h1, h2 = eq.of_kind("H")
    assert abs(h1.params["mu"] + 1) < 1e-10 and abs(h2.params["mu"] - 1) < 1e-10
    lc = cont.cycles(sys, h1, "mu", (-2, 2))
    df = lc.points
    assert np.max(np.abs(df.max_x0**2 - (1 - df.mu**2))) < 1e-10
    assert "Hopf point near mu = " in lc.stop_reason
    assert abs(float(lc.stop_reason.split("mu = ")[-1]) - 1.0) < 1e-4
    assert df.mu.max() > 0.99 and not lc.special


def test_stiff_contact_patch_mass():
    """A slow Hopf oscillator driving a 0.01 kg mass on a 1e5 N/m spring (slaved)."""
    m, k, c, w = 0.01, 1e5, 20.0, 2.0

    def f(x, p):
        r2 = x[0] ** 2 + x[1] ** 2
        mu = p["mu"]
        return np.array(
            [
                mu * x[0] - w * x[1] - x[0] * r2,
                w * x[0] + mu * x[1] - x[1] * r2,
                x[3],
                (k * (x[0] - x[2]) - c * x[3]) / m,
            ]
        )

    sys = cont.ODE(f, {"mu": -0.1}, states=["x", "y", "q", "qd"])
    eq = cont.equilibria(sys, [0.0] * 4, "mu", (-0.1, 0.5))
    (h,) = eq.of_kind("H")
    assert abs(h.params["mu"]) < 1e-10 and abs(h.data["omega"] - w) < 1e-10
    lc = cont.cycles(sys, h, "mu", (-0.1, 0.5))
    df = lc.points.iloc[1:]
    r = np.sqrt(df.mu)
    H = k / abs(k - m * w**2 + 1j * c * w)
    assert np.max(np.abs(df.period - np.pi)) < 1e-10
    assert np.max(np.abs(df.max_q - r * H)) < 1e-9
    assert (lc.points.trivial_multiplier_error < 1e-6).all()
    assert df.stable.all()


def test_amplitude_grows_hundredfold_on_nearly_vertical_branch():
    """l1 tiny: r = 100 sqrt(mu); the branch is almost vertical in mu (zeta -> 0)."""
    a = -1e-4
    sys = hopf_normal_form(a, 0.0, 1.0)
    sys.params["mu"] = -1e-4
    eq = cont.equilibria(sys, [0.0, 0.0], "mu", (-1e-4, 1e-4))
    (h,) = eq.of_kind("H")
    lc = cont.cycles(sys, h, "mu", (-1e-4, 1e-4), amplitude=1e-3, max_points=400)
    df = lc.points.iloc[1:]
    assert lc.stop_reason.startswith("reached the bound mu = 0.0001")
    assert df.max_x.iloc[-1] / df.max_x.iloc[0] > 100
    assert np.max(np.abs(df.max_x**2 * -a - df.mu)) < 1e-12
    assert abs(df.max_x.iloc[-1] - 1.0) < 1e-9


def test_cycle_errors():
    sys = van_der_pol(0.5)
    with pytest.raises(cont.ContinuationError, match="shape"):
        cont.cycles(sys, (np.linspace(0, 6, 20), np.zeros((20, 3))), "mu", (0, 1))
    with pytest.raises(cont.ContinuationError, match="not close to a periodic orbit|collapsed"):
        t = np.linspace(0, 6, 20)
        cont.cycles(sys, (t, np.column_stack([t, t])), "mu", (0, 1))
    eq = cont.equilibria(sys, [0.0, 0.0], "mu", (0.0, 1.0), detect=False)
    with pytest.raises(cont.ContinuationError, match="no orbit|Hopf"):
        cont.cycles(sys, cont.SpecialPoint("LP", dict(sys.params), np.zeros(2)), "mu", (0, 1))
    assert len(eq.points) > 3


def rossler():
    def f(x, p):
        return np.array([-x[1] - x[2], x[0] + p["a"] * x[1], p["b"] + x[2] * (x[0] - p["c"])])

    return cont.ODE(f, {"a": 0.05, "b": 2.0, "c": 4.0}, states=["x", "y", "z"])


def test_period_doubling_checked_by_simulation():
    sys = rossler()
    x = (4.0 - np.sqrt(16.0 - 4 * 0.05 * 2.0)) / 2
    eq = cont.equilibria(sys, [x, -x / 0.05, x / 0.05], "a", (0.05, 0.4))
    lc = cont.cycles(sys, eq.of_kind("H")[0], "a", (0.05, 0.4))
    (pd,) = lc.of_kind("PD")
    mult = pd.data["multipliers"]
    assert np.min(np.abs(mult + 1)) < 1e-8 and np.min(np.abs(mult - 1)) < 1e-8
    st = lc.points.stable.to_numpy()
    assert st[1 : pd.index].all() and not st[pd.index + 1 :].any()

    def maxima(a):
        p = dict(sys.params, a=a)
        sol = solve_ivp(
            lambda t, x: sys.f(x, p),
            (0, 300),
            [1.0, 1.0, 0.0],
            method="DOP853",
            rtol=1e-10,
            atol=1e-12,
            dense_output=True,
        )
        x = sol.sol(np.linspace(200, 300, 100001))[0]
        k = np.flatnonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:])) + 1
        return x[k]

    a = pd.params["a"]
    below, above = maxima(a - 0.03), maxima(a + 0.01)
    assert np.ptp(below) < 1e-3  # one maximum per period: the simple cycle
    assert np.ptp(above) > 0.5  # two alternating maxima: the period-doubled cycle


def test_neimark_sacker_exact():
    """A unit cycle with a rotating (u, v) mode: multipliers exp(2 pi (s +- i nu))."""
    nu = 0.3

    def f(x, p):
        g = 1 - x[0] ** 2 - x[1] ** 2
        s = p["s"]
        return np.array(
            [g * x[0] - x[1], g * x[1] + x[0], s * x[2] - nu * x[3], nu * x[2] + s * x[3]]
        )

    sys = cont.ODE(f, {"s": -0.3})
    t = np.linspace(0, 2 * np.pi, 40)
    X = np.column_stack([np.cos(t), np.sin(t), 0 * t, 0 * t])
    lc = cont.cycles(sys, (t, X), "s", (-0.3, 0.3))
    (ns,) = lc.of_kind("NS")
    assert abs(ns.params["s"]) < 1e-10
    assert abs(abs(ns.data["theta"]) - 2 * np.pi * nu) < 1e-8
    assert not lc.of_kind("PD") and not lc.of_kind("LPC")
    assert lc.points.stable[lc.points.s < 0].all() and not lc.points.stable[lc.points.s > 0].any()


def test_cycles_with_parameters_of_very_different_scales():
    """Hopf at F_z = 4000 N, states in metres: no rescaling by the user."""
    L = 0.01

    def f(x, p):
        mu = (p["Fz"] - 4000.0) / 1000.0
        r2 = (x[0] ** 2 + x[1] ** 2) / L**2
        return np.array([mu * x[0] - 30.0 * x[1] - x[0] * r2, 30.0 * x[0] + mu * x[1] - x[1] * r2])

    sys = cont.ODE(f, {"Fz": 3000.0, "e": 0.1})
    eq = cont.equilibria(sys, [0.0, 0.0], "Fz", (3000, 6000))
    (h,) = eq.of_kind("H")
    assert abs(h.params["Fz"] - 4000.0) < 1e-8 and h.params["e"] == 0.1
    lc = cont.cycles(sys, h, "Fz", (3000, 6000), amplitude=1e-4)
    df = lc.points
    assert df.Fz.max() == 6000.0
    r_exact = L * np.sqrt((df.Fz - 4000.0) / 1000.0)
    assert np.max(np.abs(df.max_x0 - r_exact)) < 1e-12
    assert sys.params == {"Fz": 3000.0, "e": 0.1}


def test_branch_point_of_cycles_pitchfork():
    """w' = s w - w^3 on a unit cycle: the symmetric cycle (w = 0) has a pitchfork of
    cycles at s = 0 (a second multiplier crosses +1 without a fold)."""

    def f(x, p):
        g = 1 - x[0] ** 2 - x[1] ** 2
        return np.array([g * x[0] - x[1], g * x[1] + x[0], p["s"] * x[2] - x[2] ** 3])

    sys = cont.ODE(f, {"s": -0.4})
    t = np.linspace(0, 2 * np.pi, 40)
    X = np.column_stack([np.cos(t), np.sin(t), 0 * t])
    lc = cont.cycles(sys, (t, X), "s", (-0.4, 0.4))
    (bp,) = lc.of_kind("BP")
    assert abs(bp.params["s"]) < 1e-10
    assert not lc.of_kind("LPC") and not lc.of_kind("PD") and not lc.of_kind("NS")
    assert lc.points.stable[lc.points.s < 0].all() and not lc.points.stable[lc.points.s > 0].any()


def test_isola_of_cycles_closes_on_itself():
    """g = 1 - mu^2 - (r^2 - 2)^2: cycles r^2 = 2 +- sqrt(1 - mu^2), folds at mu = +-1."""

    def f(x, p):
        r2 = x[0] ** 2 + x[1] ** 2
        g = 1 - p["mu"] ** 2 - (r2 - 2) ** 2
        return np.array([g * x[0] - x[1], g * x[1] + x[0]])

    sys = cont.ODE(f, {"mu": 0.0})
    t = np.linspace(0, 2 * np.pi, 40)
    r = np.sqrt(3.0)
    # ntst=80: at the default 40 the collocation error of r^2 on this orbit is ~1e-10.
    X = np.column_stack([r * np.cos(t), r * np.sin(t)])
    lc = cont.cycles(sys, (t, X), "mu", (-2, 2), ntst=80)
    assert lc.stop_reason.startswith("backward: closed on itself") or lc.stop_reason.startswith(
        "closed on itself"
    )
    lpcs = lc.of_kind("LPC")
    assert sorted(round(s.params["mu"], 9) for s in lpcs) == [-1.0, 1.0]
    for s in lpcs:
        assert abs(abs(s.params["mu"]) - 1) < 1e-10
    df = lc.points
    r2 = df.max_x0**2
    assert np.max(np.abs((r2 - 2) ** 2 + df.mu**2 - 1)) < 1e-10
    assert df.stable[r2 > 2.01].all() and not df.stable[r2 < 1.99].any()


def test_branch_ends_with_reason_when_newton_fails():
    # The model is undefined beyond mu = 0.5 (NaN): the branch stops and keeps its points.
    def f(x, p):
        with np.errstate(invalid="ignore"):
            return np.array([p["mu"] - x[0] + 0 * np.sqrt(0.5 - p["mu"])])

    sys = cont.ODE(f, {"mu": 0.0})
    eq = cont.equilibria(sys, [0.0], "mu", (0.0, 1.0), ds_min=1e-6)
    assert "step size fell below ds_min" in eq.stop_reason
    assert "Newton did not converge" in eq.stop_reason
    assert 0.49 < eq.points.mu.max() <= 0.5 and len(eq.points) > 10
    assert (eq.points.residual < 1e-12).all()


def test_restart_cycles_from_a_cycle_point_in_another_parameter():
    sys = bautin(1.0)
    eq = cont.equilibria(sys, [0.0, 0.0], "b1", (-0.5, 0.5))
    lc = cont.cycles(sys, eq.of_kind("H")[0], "b1", (-0.5, 0.5), user_points={"b1": [-0.2]})
    outer = max(lc.of_kind("UZ"), key=lambda s: s.data["orbit"].U[:, 0].max())
    lc2 = cont.cycles(sys, outer, "b2", (0.95, 2.0))
    df = lc2.points
    r2 = df.max_x**2
    assert np.max(np.abs(df.b1 + df.b2 * r2 - r2**2)) < 1e-10
    assert (df.b1 == -0.2).all() and df.b2.min() <= 0.95 and df.b2.max() == 2.0


def test_lorenz_cycles_end_at_the_homoclinic_orbit():
    """The unstable cycles born at rho = 470/19 grow into the homoclinic orbit of the
    origin at rho = 13.92655741 (Sparrow 1982); no spurious PD from huge multipliers."""
    sys = lorenz(20.0)
    c = np.sqrt(8 / 3 * 19)
    eq = cont.equilibria(sys, [c, c, 19.0], "rho", (20, 30))
    lc = cont.cycles(sys, eq.of_kind("H")[0], "rho", (10, 30), max_points=300)
    assert "homoclinic" in lc.stop_reason
    assert abs(lc.points.rho.iloc[-1] - 13.92655741) < 1e-6
    assert not lc.special
    assert not lc.points.stable.iloc[1:].any()
    df = lc.points[lc.points.period < 3]  # well resolved part of the branch
    assert (df.trivial_multiplier_error < 1e-6).all()


def test_exactly_vertical_family_at_zero_damping():
    """x'' + c x' + x + x^3 = 0: at c = 0 every amplitude is a periodic orbit (the
    zero-damping case where MatCont stops).  The branch climbs the family at c = 0;
    the period is the exact Duffing period 4 K(k) / sqrt(1 + A^2), k^2 = A^2/(2(1+A^2))."""
    from scipy.special import ellipk

    def f(x, p):
        return np.array([x[1], -p["c"] * x[1] - x[0] - x[0] ** 3])

    sys = cont.ODE(f, {"c": -0.5}, states=["x", "v"])
    eq = cont.equilibria(sys, [0.0, 0.0], "c", (-0.5, 0.5))
    (h,) = eq.of_kind("H")
    assert abs(h.params["c"]) < 1e-12 and abs(h.data["l1"]) <= h.data["l1_error"]
    lc = cont.cycles(sys, h, "c", (-0.5, 0.5), max_points=60)
    df = lc.points.iloc[1:]
    assert np.max(np.abs(df.c)) < 1e-12 and df.max_x.max() > 2.5
    A = df.max_x.to_numpy()
    T = 4 * ellipk(A**2 / (2 * (1 + A**2))) / np.sqrt(1 + A**2)
    assert np.max(np.abs(df.period - T)) < 1e-9
    assert not lc.special and lc.stop_reason == "reached max_points = 60"


def test_no_complex_numbers_reach_user_jacobians_on_cycles_and_curves():
    seen = []

    def f(x, p):
        return np.array([x[1], p["mu"] * (1 - x[0] ** 2) * x[1] - x[0] * p["k"]])

    def jac(x, p):
        seen.append(np.iscomplexobj(x) or any(isinstance(v, complex) for v in p.values()))
        return np.array(
            [[0.0, 1.0], [-2 * p["mu"] * x[0] * x[1] - p["k"], p["mu"] * (1 - x[0] ** 2)]]
        )

    def jac_p(x, p, name):
        seen.append(np.iscomplexobj(x) or any(isinstance(v, complex) for v in p.values()))
        return np.array([0.0, (1 - x[0] ** 2) * x[1]]) if name == "mu" else np.array([0.0, -x[0]])

    sys = cont.ODE(f, {"mu": -0.5, "k": 1.0}, jac, jac_p)
    eq = cont.equilibria(sys, [0.0, 0.0], "mu", (-0.5, 0.5))
    (h,) = eq.of_kind("H")
    cont.cycles(sys, h, "mu", (-0.5, 0.5), max_points=20)
    cont.hopf_curve(sys, h, ("mu", "k"), {"mu": (-0.5, 0.5), "k": (0.5, 2.0)}, max_points=20)
    assert seen and not any(seen)
