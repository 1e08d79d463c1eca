"""shimmylib.sensitivity: exact derivatives of Hopf, LP and LPC points and of limit cycles.

Every derivative is checked against an independent route: analytic formulas of
normal forms, central differences of the point re-located by the continuation
on a perturbed system, the slope of a continued Hopf curve, and the analytic
Hopf trails -t_p and sigma of model m without damping.
"""

from __future__ import annotations

import numpy as np
import pytest

import shimmylib as sl
from shimmylib import continuation as cont
from shimmylib.analysis.sensitivity import SensitivityError, sensitivity
from shimmylib.parameters import UnknownParameterError

# ----------------------------------------------------------------------------- systems


def _hopf_nf(x, p):
    """Hopf normal form with an equilibrium that moves: the Hopf point is at mu = k s^2 + nu^2."""
    r2 = x[0] ** 2 + x[1] ** 2
    mu = p["mu"] - p["nu"] ** 2 - p["k"] * x[2] ** 2
    w = p["w"] + p["b"] * r2
    return np.array(
        [
            mu * x[0] - w * x[1] + p["c"] * x[0] * r2,
            w * x[0] + mu * x[1] + p["c"] * x[1] * r2,
            p["s"] - x[2],
        ]
    )


HOPF_P = {"mu": -0.5, "nu": 0.5, "k": 2.0, "s": 0.3, "w": 2.0, "b": 0.3, "c": -1.0}


def _fold_sys(x, p):
    """x' = mu - x^2 + c y, y' = b x - k y: a fold at mu = -(c b / (2 k))^2."""
    return np.array([p["mu"] - x[0] ** 2 + p["c"] * x[1], p["b"] * x[0] - p["k"] * x[1]])


FOLD_P = {"mu": 1.0, "c": 0.5, "b": 2.0, "k": 1.5}


def _bautin(x, p):
    """z' = (mu + i (w + b |z|^2)) z + c2 z |z|^2 - z |z|^4: an LPC at mu = -c2^2 / 4."""
    r2 = x[0] ** 2 + x[1] ** 2
    g = p["mu"] + p["c2"] * r2 - r2**2
    w = p["w"] + p["b"] * r2
    return np.array([g * x[0] - w * x[1], w * x[0] + g * x[1]])


BAUTIN_P = {"mu": -0.5, "c2": 1.0, "w": 1.0, "b": 0.2}


def _d(df, quantity):
    """parameter -> derivative of one quantity."""
    return df[df.quantity == quantity].set_index("parameter").derivative


def _rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


# ----------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def hopf_nf():
    sys = cont.ODE(_hopf_nf, HOPF_P, states=["x", "y", "z"])
    eq = cont.equilibria(sys, [0.0, 0.0, HOPF_P["s"]], "mu", (-0.5, 1.0))
    return sys, eq, eq.of_kind("H")[0]


@pytest.fixture(scope="module")
def model_m():
    P = sl.load_parameters().replace(F_z=4000.0, zeta_s=0.02)
    m = sl.trailing_wheel("m", params=P)
    eq = cont.equilibria(m, m.equilibrium, "e", (-0.1, 0.7))
    return m, eq


def _relocate_hopf(sys, params, name, e0, width=0.01):
    """The Hopf point in ``name`` near ``e0`` of ``sys`` at ``params``, by continuation."""
    s2 = sys.replace(**{**params, name: e0 - width})
    bounds = (e0 - width, e0 + width)
    br = cont.equilibria(s2, s2.equilibrium, name, bounds, tol=1e-13, ds=0.2, ds_max=0.5)
    (h,) = br.of_kind("H")
    return h


# ----------------------------------------------------------------------------- Hopf


def test_hopf_normal_form_analytic(hopf_nf):
    sys, eq, h = hopf_nf
    p = h.params
    assert list(sensitivity(h, parameter="mu").quantity.unique()) == ["mu", "omega"]
    df = sensitivity(h, parameter="mu", l1=True)
    assert df.attrs["kind"] == "H" and df.attrs["quantity"] == "mu"
    assert df.attrs["value"] == pytest.approx(p["k"] * p["s"] ** 2 + p["nu"] ** 2, abs=1e-12)
    dmu, dw, dl1 = _d(df, "mu"), _d(df, "omega"), _d(df, "l1")
    # mu_H = k s^2 + nu^2; the s-derivative comes entirely from the moving equilibrium
    assert dmu["s"] == pytest.approx(2 * p["k"] * p["s"], rel=1e-9)
    assert dmu["k"] == pytest.approx(p["s"] ** 2, rel=1e-9)
    assert dmu["nu"] == pytest.approx(2 * p["nu"], rel=1e-9)
    for name in ("w", "b", "c"):
        assert abs(dmu[name]) < 1e-10
    assert dw["w"] == pytest.approx(1.0, rel=1e-9)
    assert max(abs(dw[k]) for k in ("nu", "k", "s", "b", "c")) < 1e-10
    # l1 = 2 c / w (Kuznetsov's normalisation, see shimmylib.continuation)
    assert df.attrs["values"]["l1"] == pytest.approx(2 * p["c"] / p["w"], rel=1e-6)
    assert dl1["c"] == pytest.approx(2 / p["w"], rel=1e-6)
    assert dl1["w"] == pytest.approx(-2 * p["c"] / p["w"] ** 2, rel=1e-6)
    # sorted by |elasticity| within each quantity, quantities in their documented order
    assert list(dict.fromkeys(df.quantity)) == ["mu", "omega", "l1"]
    for _, g in df.groupby("quantity", sort=False):
        el = np.abs(g.elasticity.to_numpy())
        assert np.all(np.diff(el) <= 1e-15)
    assert set(df.unit) == {""}


def test_hopf_normal_form_against_relocated(hopf_nf):
    sys, eq, h = hopf_nf
    d = _d(sensitivity(h, parameter="mu"), "mu")
    for name in ("nu", "k", "s"):
        p0 = h.params[name]
        st = 1e-4 * abs(p0)
        vals = []
        for sg in (1, -1):
            s2 = sys.replace(**{**h.params, name: p0 + sg * st, "mu": -0.5})
            x0 = [0.0, 0.0, s2.params["s"]]
            br = cont.equilibria(s2, x0, "mu", (-0.5, 1.0), tol=1e-13)
            vals.append(br.of_kind("H")[0].params["mu"])
        fd = (vals[0] - vals[1]) / (2 * st)
        assert _rel(d[name], fd) < 1e-6, name


# model m: parameters of every kind (load, stiffness, speed, relaxation, damping,
# inertia, Magic Formula coefficients), each against the re-located Hopf point
M_PARAMS = (["F_z", "k_psi", "V", "zeta_s"], ["sigma_mf", "I_wz", "pKy1", "qDz1", "F_z"])


def test_model_m_hopf_trails_against_relocated(model_m):
    m, eq = model_m
    hs = eq.of_kind("H")
    assert len(hs) == 2 and -0.1 < hs[0].params["e"] < hs[1].params["e"] < 0.7
    worst = 0.0
    for h, names in zip(hs, M_PARAMS, strict=True):
        df = sensitivity(eq, row=h.index)  # the branch knows its parameter, e
        assert df.attrs["parameter"] == "e" and df.attrs["value"] == h.params["e"]
        assert len(_d(df, "e")) == len(m.params) - 1
        assert set(df[df.parameter == "F_z"].unit) == {"N"}
        d = _d(df, "e")
        for name in names:
            p0 = h.params[name]
            st = 1e-4 * abs(p0)
            ep = _relocate_hopf(m, {**h.params, name: p0 + st}, "e", h.params["e"])
            em = _relocate_hopf(m, {**h.params, name: p0 - st}, "e", h.params["e"])
            fd = (ep.params["e"] - em.params["e"]) / (2 * st)
            worst = max(worst, _rel(d[name], fd))
    assert worst < 1e-6, worst


def test_model_m_hopf_l1_against_relocated(model_m):
    """l1 is itself a difference quotient (relative noise ~1e-6): elasticities to 2e-3."""
    m, eq = model_m
    h = eq.of_kind("H")[1]
    names = ["F_z", "zeta_s", "pEy1"]
    df = sensitivity(h, names, parameter="e", l1=True)
    d = _d(df, "l1")
    l1 = df.attrs["values"]["l1"]
    assert l1 == pytest.approx(h.data["l1"], rel=1e-6)
    for name in names:
        p0 = h.params[name]
        st = 1e-2 * abs(p0)
        lp = _relocate_hopf(m, {**h.params, name: p0 + st}, "e", h.params["e"], 0.03).data["l1"]
        lm = _relocate_hopf(m, {**h.params, name: p0 - st}, "e", h.params["e"], 0.03).data["l1"]
        fd = (lp - lm) / (2 * st)
        assert abs(p0 / l1 * (d[name] - fd)) < 2e-3, name


def test_model_m_hopf_matches_hopf_curve_slope(model_m):
    m, eq = model_m
    h = eq.of_kind("H")[1]
    F0, dF = h.params["F_z"], 2.0
    curve = cont.hopf_curve(
        m,
        h,
        ("e", "F_z"),
        {"e": (-0.1, 0.7), "F_z": (F0 - 50.0, F0 + 50.0)},
        user_points={"F_z": [F0 - dF, F0 + dF]},
    )
    uz = {round(s.params["F_z"], 6): s.params["e"] for s in curve.of_kind("UZ")}
    slope = (uz[F0 + dF] - uz[F0 - dF]) / (2 * dF)
    d = _d(sensitivity(h, "F_z", parameter="e"), "e")["F_z"]
    assert _rel(d, slope) < 1e-6, (d, slope)


def test_model_m_undamped_hopf_trails_analytic():
    """zeta_s = 0: the Hopf points of model m sit at e = -t_p(F_z) and e = sigma."""
    P = sl.load_parameters().replace(F_z=4000.0, zeta_s=0.0, d_psi=0.0)
    m = sl.trailing_wheel("m", params=P)
    eq = cont.equilibria(m, m.equilibrium, "e", (-0.1, 0.7))
    h1, h2 = eq.of_kind("H")
    p = h1.params
    assert h1.params["e"] == pytest.approx(-float(sl.pneumatic_trail(p["F_z"], P)), abs=1e-10)
    assert h2.params["e"] == pytest.approx(p["sigma_mf"], abs=1e-10)
    # t_p = D_t0 = R_0 (qDz1 + qDz2 dfz) F_z / F_z0 (eq. I.5k), dfz = F_z / F_z0 - 1
    R0, q1, q2, Fz, Fz0 = p["R_0"], p["qDz1"], p["qDz2"], p["F_z"], p["F_z0"]
    dfz = Fz / Fz0 - 1
    a = q1 + q2 * dfz
    exact1 = {
        "qDz1": -R0 * Fz / Fz0,
        "qDz2": -R0 * dfz * Fz / Fz0,
        "R_0": -a * Fz / Fz0,
        "F_z": -R0 * (q2 * Fz / Fz0**2 + a / Fz0),
        "F_z0": R0 * (q2 * Fz**2 / Fz0**3 + a * Fz / Fz0**2),
    }
    # and the same from the library's pneumatic_trail, by central differences
    for name in ("F_z", "qDz1", "R_0"):
        st = 1e-3 * p[name]

        def tp(v, name=name):
            Q = P.replace(**{name: v})
            return float(sl.pneumatic_trail(Q["F_z"], Q))

        fd = -(tp(p[name] + st) - tp(p[name] - st)) / (2 * st)
        assert exact1[name] == pytest.approx(fd, rel=1e-8)
    exact2 = {"sigma_mf": 1.0}
    damping = {"zeta_s", "d_psi"}  # the formulas hold for zero damping only
    for h, exact in ((h1, exact1), (h2, exact2)):
        d = _d(sensitivity(h, parameter="e"), "e").drop(list(damping))
        for name, val in d.items():
            want = exact.get(name, 0.0)
            # in metres of trail per relative change of the parameter
            assert abs(p[name] * (val - want)) < 1e-10, (name, val, want)
            if want:
                assert _rel(val, want) < 1e-9, name


# ----------------------------------------------------------------------------- LP


def test_fold_analytic_and_relocated():
    sys = cont.ODE(_fold_sys, FOLD_P, states=["x", "y"])
    br = cont.equilibria(sys, [1.0, 4 / 3], "mu", (-1.0, 1.0))
    (lp,) = br.of_kind("LP")
    c, b, k = FOLD_P["c"], FOLD_P["b"], FOLD_P["k"]
    assert lp.params["mu"] == pytest.approx(-((c * b / (2 * k)) ** 2), abs=1e-12)
    df = sensitivity(lp, parameter="mu")
    assert df.attrs["kind"] == "LP" and list(df.quantity.unique()) == ["mu"]
    d = _d(df, "mu")
    g = c * b / (2 * k)
    exact = {"c": -2 * g * b / (2 * k), "b": -2 * g * c / (2 * k), "k": 2 * g * c * b / (2 * k**2)}
    for name, want in exact.items():
        assert _rel(d[name], want) < 1e-12, name
        st = 1e-4 * FOLD_P[name]
        vals = []
        for sg in (1, -1):
            s2 = sys.replace(**{name: FOLD_P[name] + sg * st, "mu": lp.params["mu"] + 0.01})
            b2 = cont.equilibria(s2, lp.x, "mu", (-1.0, 1.0), tol=1e-13, ds=0.05, ds_max=0.2)
            vals.append(b2.of_kind("LP")[0].params["mu"])
        assert _rel(d[name], (vals[0] - vals[1]) / (2 * st)) < 1e-6, name


# ----------------------------------------------------------------------------- cycles


@pytest.fixture(scope="module")
def bautin():
    sys = cont.ODE(_bautin, BAUTIN_P, states=["x", "y"])
    h = cont.equilibria(sys, [0.0, 0.0], "mu", (-0.5, 0.5)).of_kind("H")[0]
    lc = cont.cycles(sys, h, "mu", (-0.5, 0.5), ntst=20, user_points={"mu": [0.3]})
    return sys, lc


def test_lpc_bautin_analytic_and_relocated(bautin):
    sys, lc = bautin
    (lpc,) = lc.of_kind("LPC")
    c2 = BAUTIN_P["c2"]
    df = sensitivity(lpc, parameter="mu")
    assert df.attrs["kind"] == "LPC"
    assert df.attrs["value"] == pytest.approx(-(c2**2) / 4, abs=1e-10)
    d = _d(df, "mu")
    assert _rel(d["c2"], -c2 / 2) < 1e-9
    assert abs(d["w"]) < 1e-10 and abs(d["b"]) < 1e-10
    # the same from a branch row, and against the fold re-located on perturbed systems
    assert _d(sensitivity(lc, row=lpc.index), "mu")["c2"] == pytest.approx(d["c2"], rel=1e-12)
    st = 1e-4
    near = lpc.index + 3  # a regular cycle next to the fold, to start from
    t, X = lc.orbits[near].sample(8)
    vals = []
    for sg in (1, -1):
        s2 = sys.replace(c2=c2 + sg * st, mu=lc.points.mu[near])
        br = cont.cycles(s2, (t, X), "mu", (-0.26, -0.2), ntst=20, ds=0.01, max_points=40)
        vals.append(br.of_kind("LPC")[0].params["mu"])
    assert _rel(d["c2"], (vals[0] - vals[1]) / (2 * st)) < 1e-6


def test_cycle_bautin_amplitude_period_analytic(bautin):
    sys, lc = bautin
    uz = lc.of_kind("UZ")[0]
    p = uz.params
    df = sensitivity(uz)
    assert df.attrs["kind"] == "cycle" and df.attrs["state"] == "x"
    assert df.attrs["parameter"] is None
    assert list(df.quantity.unique()) == ["amplitude", "period"]
    mu, c2, w, b = p["mu"], p["c2"], p["w"], p["b"]
    s = np.sqrt(c2**2 + 4 * mu)
    r2 = (c2 + s) / 2  # outer (stable) cycles: r^4 - c2 r^2 - mu = 0
    r = np.sqrt(r2)
    assert df.attrs["values"]["amplitude"] == pytest.approx(r, rel=1e-8)
    assert df.attrs["values"]["period"] == pytest.approx(2 * np.pi / (w + b * r2), rel=1e-8)
    dr2 = {"mu": 1 / s, "c2": (1 + c2 / s) / 2, "w": 0.0, "b": 0.0}
    dA, dT = _d(df, "amplitude"), _d(df, "period")
    for name, val in dr2.items():
        want_a = val / (2 * r)
        want_t = -2 * np.pi * (b * val + (name == "w") + (name == "b") * r2) / (w + b * r2) ** 2
        assert abs(dA[name] - want_a) < 1e-7 * max(abs(want_a), 1.0), name
        assert abs(dT[name] - want_t) < 1e-7 * max(abs(want_t), 1.0), name


def test_model_m_cycle_against_relocated(model_m):
    """At e = 0.2 m, against orbits re-solved on the perturbed model on the same mesh."""
    m, eq = model_m
    h = eq.of_kind("H")[0]
    lc = cont.cycles(m, h, "e", (0.0, 0.2), ntst=20, ncol=4, adapt=0, ds_max=0.5)
    assert lc.points.e.iloc[-1] == 0.2
    names = ["F_z", "k_psi", "V", "sigma_mf", "zeta_s", "e"]
    df = sensitivity(lc, names, row=-1, state="psi")
    assert df.attrs["values"]["amplitude"] == pytest.approx(
        max(lc.points.max_psi.iloc[-1], -lc.points.min_psi.iloc[-1]), rel=1e-12
    )
    dA, dT = _d(df, "amplitude"), _d(df, "period")
    t, X = lc.orbits[-1].sample(8)
    worst = 0.0
    for name in names:
        p0 = lc.points[name].iloc[-1]
        st = 1e-4 * abs(p0)
        out = []
        for sg in (1, -1):
            m2 = m.replace(**{**{k: lc.points[k].iloc[-1] for k in m.params}, name: p0 + sg * st})
            e0 = m2.params["e"]
            br = cont.cycles(m2, (t, X), "e", (e0, e0 + 0.01), direction="+", max_points=1,
                             ntst=20, ncol=4, adapt=0)  # fmt: skip
            row = br.points.iloc[0]
            out.append((max(row.max_psi, -row.min_psi), row.period))
        worst = max(
            worst,
            _rel(dA[name], (out[0][0] - out[1][0]) / (2 * st)),
            _rel(dT[name], (out[0][1] - out[1][1]) / (2 * st)),
        )
    assert worst < 1e-6, worst


# ----------------------------------------------------------------------------- errors


def test_errors(hopf_nf, bautin):
    sys, eq, h = hopf_nf
    with pytest.raises(UnknownParameterError, match="closest valid names: nu"):
        sensitivity(h, ["nuu"], parameter="mu")
    with pytest.raises(UnknownParameterError, match="'mux'"):
        sensitivity(h, parameter="mux")
    with pytest.raises(SensitivityError, match="give parameter="):
        sensitivity(h)
    with pytest.raises(SensitivityError, match="located parameter"):
        sensitivity(h, ["mu", "nu"], parameter="mu")
    bare = cont.SpecialPoint("H", dict(h.params), h.x.copy(), dict(h.data))
    with pytest.raises(SensitivityError, match="carries no system"):
        sensitivity(bare, parameter="mu")
    gh = cont.SpecialPoint("GH", dict(h.params), h.x.copy(), {}, system=sys)
    with pytest.raises(SensitivityError, match=r"'GH'.*supported: H .*LP .*LPC .*cycle"):
        sensitivity(gh, parameter="mu")
    with pytest.raises(SensitivityError, match="not an H or LP point"):
        sensitivity(eq, row=0)
    with pytest.raises(SensitivityError, match="give row="):
        sensitivity(eq)
    with pytest.raises(SensitivityError, match="not a number|SpecialPoint"):
        sensitivity("H")
    _, lc = bautin
    with pytest.raises(SensitivityError, match="unknown state 'q'"):
        sensitivity(lc, row=-1, state="q")


def test_lazy_export():
    assert sl.sensitivity is sensitivity


def test_hopf_curve_slope_equals_the_derivative_and_refuses_other_points():
    from shimmylib.analysis.sensitivity import SensitivityError, hopf_curve_slope

    m = sl.trailing_wheel("m")
    eq = cont.equilibria(m, m.equilibrium, "e", (-0.1, 0.7))
    h = eq.of_kind("H")[0]
    slope = hopf_curve_slope(h, "e", "k_psi")
    deriv = float(sl.sensitivity(h, "k_psi", parameter="e").derivative.iloc[0])
    assert slope == pytest.approx(deriv, rel=1e-6)
    with pytest.raises(SensitivityError, match="needs a Hopf point"):
        hopf_curve_slope(eq.special[0] if eq.special[0].kind != "H" else None, "e", "V")
    with pytest.raises(SensitivityError, match="rel_step"):
        hopf_curve_slope(h, "e", "V", rel_step=0.5)
