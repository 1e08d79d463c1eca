"""Two-parameter curves: Hopf (with GH), fold (with CP), fold of cycles."""

import numpy as np
import pytest
from cont_systems import bautin, brusselator, lorenz

from shimmylib import continuation as cont


def test_hopf_curve_bautin_gh():
    sys = bautin(0.5)
    eq = cont.equilibria(sys, [0.0, 0.0], "b1", (-1, 1))
    (h,) = eq.of_kind("H")
    hc = cont.hopf_curve(sys, h, ("b1", "b2"), {"b1": (-1, 1), "b2": (-1, 1)})
    df = hc.points
    assert df.b2.min() == -1 and df.b2.max() == 1
    assert np.max(np.abs(df.b1)) < 1e-12 and np.max(np.abs(df.omega - 1)) < 1e-12
    # l1 = 2 Re(c1)/omega with c1 = b2 (Kuznetsov's normalisation <q, q> = 1).
    assert np.max(np.abs(df.l1 - 2 * df.b2)) < 1e-7
    (gh,) = hc.of_kind("GH")
    assert abs(gh.params["b2"]) < 1e-10 and abs(gh.params["b1"]) < 1e-10
    assert (df.residual < 1e-10).all()


def test_hopf_curve_brusselator():
    sys = brusselator(1.0, 1.5)
    eq = cont.equilibria(sys, [1.0, 1.5], "B", (1.0, 3.0))
    (h,) = eq.of_kind("H")
    hc = cont.hopf_curve(
        sys, h, ("A", "B"), {"A": (0.2, 3.0), "B": (0.5, 12.0)}, user_points={"A": [2.0]}
    )
    df = hc.points
    assert np.max(np.abs(df.B - 1 - df.A**2)) < 1e-10
    assert np.max(np.abs(df.omega - df.A)) < 1e-10
    assert df.A.min() == 0.2 and df.A.max() == 3.0
    (uz,) = hc.of_kind("UZ")
    assert uz.params["A"] == 2.0 and abs(uz.params["B"] - 5.0) < 1e-10


def test_hopf_curve_lorenz():
    sys = lorenz(20.0)
    c = np.sqrt(8 / 3 * 19)
    eq = cont.equilibria(sys, [c, c, 19.0], "rho", (20, 30))
    (h,) = eq.of_kind("H")
    hc = cont.hopf_curve(sys, h, ("rho", "sigma"), {"rho": (10, 60), "sigma": (6, 16)})
    df = hc.points
    b = 8 / 3
    rho_h = df.sigma * (df.sigma + b + 3) / (df.sigma - b - 1)
    assert np.max(np.abs(df.rho - rho_h)) < 1e-9
    assert np.max(np.abs(df.omega**2 - b * (df.sigma + df.rho))) < 1e-9
    assert (df.l1 > 0).all()  # subcritical along the whole curve


def test_fold_curve_cusp():
    sys = cont.ODE(
        lambda x, p: np.array([p["b1"] + p["b2"] * x[0] - x[0] ** 3]), {"b1": -1.0, "b2": 1.0}
    )
    eq = cont.equilibria(sys, [-1.3247], "b1", (-1, 1))
    lp = eq.of_kind("LP")
    assert len(lp) == 2
    assert abs(abs(lp[0].params["b1"]) - 2 / (3 * np.sqrt(3))) < 1e-10
    fc = cont.fold_curve(sys, lp[0], ("b1", "b2"), {"b1": (-1, 1), "b2": (-1, 1.5)})
    df = fc.points
    assert np.max(np.abs(27 * df.b1**2 - 4 * df.b2**3)) < 1e-10
    (cp,) = fc.of_kind("CP")
    assert abs(cp.params["b1"]) < 1e-10 and abs(cp.params["b2"]) < 1e-10
    # The curve turns at the cusp: both branches reach b2 = 1.5.
    assert df.b2.iloc[0] == 1.5 and df.b2.iloc[-1] == 1.5


def test_cycle_fold_curve_bautin():
    sys = bautin(1.0)
    eq = cont.equilibria(sys, [0.0, 0.0], "b1", (-1, 1))
    lc = cont.cycles(sys, eq.of_kind("H")[0], "b1", (-1, 1))
    (lpc,) = lc.of_kind("LPC")
    cf = cont.cycle_fold_curve(sys, lpc, ("b1", "b2"), {"b1": (-1, 0), "b2": (0.3, 1.5)})
    df = cf.points
    assert df.b2.min() == 0.3 and df.b2.max() == 1.5
    assert np.max(np.abs(df.b1 + df.b2**2 / 4)) < 1e-10
    assert np.max(np.abs(df.max_x**2 - df.b2 / 2)) < 1e-10
    assert np.max(np.abs(df.period - 2 * np.pi)) < 1e-10


def test_curve_input_errors():
    sys = bautin(0.5)
    eq = cont.equilibria(sys, [0.0, 0.0], "b1", (-1, 1))
    (h,) = eq.of_kind("H")
    with pytest.raises(cont.ContinuationError, match="'LP' point"):
        cont.fold_curve(sys, h, ("b1", "b2"), {"b1": (-1, 1), "b2": (-1, 1)})
    with pytest.raises(cont.ContinuationError, match="two different"):
        cont.hopf_curve(sys, h, ("b1", "b1"), {"b1": (-1, 1)})
    with pytest.raises(cont.ContinuationError, match="no bounds"):
        cont.hopf_curve(sys, h, ("b1", "b2"), {"b1": (-1, 1)})
    with pytest.raises(cont.ContinuationError, match="unknown parameter"):
        cont.hopf_curve(sys, h, ("b1", "zz"), {"b1": (-1, 1), "zz": (0, 1)})


def test_hopf_curve_ends_at_bogdanov_takens():
    """x' = y, y' = b1 + b2 y + x^2 - x y: Hopf curve b1 = -b2^2 (b2 < 0), omega^2 = -2 b2,
    BT at the origin."""

    def f(x, p):
        return np.array([x[1], p["b1"] + p["b2"] * x[1] + x[0] ** 2 - x[0] * x[1]])

    sys = cont.ODE(f, {"b1": -0.25, "b2": -1.0})
    eq = cont.equilibria(sys, [-0.5, 0.0], "b2", (-1, 0))
    (h,) = eq.of_kind("H")
    assert abs(h.params["b2"] + 0.5) < 1e-10 and abs(h.data["omega"] - 1) < 1e-10
    hc = cont.hopf_curve(sys, h, ("b1", "b2"), {"b1": (-1, 1), "b2": (-1, 1)})
    df = hc.points
    assert np.max(np.abs(df.b1 + df.b2**2)) < 1e-12
    assert np.max(np.abs(df.omega**2 + 2 * df.b2)) < 1e-12
    (bt,) = hc.of_kind("BT")
    assert abs(bt.params["b1"]) < 1e-8 and abs(bt.params["b2"]) < 1e-6
    assert "Bogdanov-Takens" in hc.stop_reason


def test_no_spurious_gh_when_l1_vanishes_identically():
    """A Hopf curve along which l1 = 0 up to differencing noise reports no GH point."""

    def f(x, p):
        r2 = x[0] ** 2 + x[1] ** 2
        w = 1.0 + p["nu"] ** 2
        return np.array(
            [
                p["mu"] * x[0] - w * x[1] + 1e-3 * x[1] * r2,
                w * x[0] + p["mu"] * x[1] - 1e-3 * x[0] * r2,
            ]
        )

    sys = cont.ODE(f, {"mu": -1.0, "nu": 0.0})
    eq = cont.equilibria(sys, [0.0, 0.0], "mu", (-1, 1))
    (h,) = eq.of_kind("H")
    assert abs(h.data["l1"]) <= h.data["l1_error"]
    hc = cont.hopf_curve(sys, h, ("mu", "nu"), {"mu": (-1, 1), "nu": (-2, 2)})
    assert not hc.of_kind("GH")
    assert np.max(np.abs(hc.points.omega - 1 - hc.points.nu**2)) < 1e-10
