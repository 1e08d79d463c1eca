"""Stretched-string tyre models (thesis Sec. 2.3): transfer functions and limits."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
import sympy as sp

from shimmylib.parameters import load_parameters
from shimmylib.tyres.string import (
    INPUTS,
    MODELS,
    OUTPUTS,
    StringTyre,
    a_over_lambda_to_s_over_V,
    steady_state_stiffnesses,
    string_transfer,
)

PARAMS = load_parameters()
ST = StringTyre.from_params(PARAMS)


def printed_forms(p, E, a=ST.a, s=ST.sigma, cc=ST.c_c, exp=np.exp):
    """Transfer functions as printed in eqs. 2.14 and 2.20 (READING-NOTES reading).

    ``E`` is the delay factor exp(-2ap) or an approximation of it. Returns the
    Segel forms and the Von Schlippe forms (with the given E).
    """
    CF = 2 * cc * (s + a) ** 2
    CM = -2 * cc * a * (s * (s + a) + a * a / 3)
    Ee = exp(-2 * a * p)
    G = 1 + (s * p - 1) / (s * p + 1) * Ee
    seg = {
        ("Fy", "alpha"): cc * (2 * (s + a) / p - G / p**2),
        ("Mz", "alpha"): -cc
        * (a * (1 + Ee) + p * (1 - Ee) * (s * (s + a) - 1 / p**2))
        / ((s * p + 1) * p**2),
        ("Fy", "phi"): cc * (2 * (s + a) / p**2 - G * (s + a + 1 / p) / p**2),
    }
    seg[("Mz", "phi")] = cc * 2 * a * (s * (s + a) + a * a / 3) / p + seg[("Mz", "alpha")] * (
        s + a + 1 / p
    )
    vs = {
        ("Fy", "alpha"): CF * (2 * s * p + 1 - E) / (2 * (s + a) * (s * p + 1) * p),
        ("Mz", "alpha"): CM * (1 - E) / (2 * a * (s * p + 1) * p),
        ("Fy", "phi"): CF
        * ((s - a) * p + 1 - (1 + (s + a) * p) * E)
        / (2 * (s + a) * (s * p + 1) * p**2),
        ("Mz", "phi"): CM
        * (-2 * a * s * p**2 + (s - a) * p + 1 - (1 + (s + a) * p) * E)
        / (2 * a * (s * p + 1) * p**2),
    }
    return seg, vs


def pade(a, p):
    return (1 - a * p + (a * p) ** 2 / 3) / (1 + a * p + (a * p) ** 2 / 3)


# moderate |p| (1/m) where the printed forms do not cancel badly
P_MOD = np.array([0.5 + 2j, 5j, 20j, 1 + 1j, 60j, -2 + 3j, 150j, 3.0])


@pytest.mark.parametrize("key", [(o, i) for o in OUTPUTS for i in ("alpha", "phi")])
def test_matches_printed_equations(key):
    """The cancellation-free rewrite equals the printed eqs. 2.14, 2.20, 2.21, 2.26."""
    a = ST.a
    seg, vs = printed_forms(P_MOD, np.exp(-2 * a * P_MOD))
    _, kl = printed_forms(P_MOD, pade(a, P_MOD))
    _, tg = printed_forms(P_MOD, 1 - 2 * a * P_MOD)  # eq. 2.25: straight tangent
    for model, ref in (("segel", seg), ("von_schlippe", vs), ("kluiters", kl)):
        np.testing.assert_allclose(string_transfer(model, *key, P_MOD), ref[key], rtol=1e-11)
    # eq. 2.26 directly, and its equivalence with the Taylor-expanded delay (eq. 2.25)
    lag = 1 / (ST.sigma * P_MOD + 1)
    direct = {
        ("Fy", "alpha"): ST.C_Fa * lag,
        ("Mz", "alpha"): ST.C_Ma * lag,
        ("Fy", "phi"): a * ST.C_Fa * lag,
        ("Mz", "phi"): a * ST.C_Ma * lag,
    }
    np.testing.assert_allclose(string_transfer("straight_tangent", *key, P_MOD), direct[key])
    np.testing.assert_allclose(tg[key], direct[key], rtol=1e-11)


def test_small_p_against_high_precision():
    """Near p = 0 the printed forms cancel; compare with 50-digit mpmath evaluation."""
    mp.mp.dps = 50
    ps = [1e-9j, 1e-6 + 1e-6j, 1e-4j, 1e-3, 0.03j]
    a, s, cc = (mp.mpf(x) for x in ("0.05", "0.448", "120000"))
    for pv in ps:
        pm = mp.mpc(pv)
        seg, vs = printed_forms(pm, mp.exp(-2 * a * pm), a=a, s=s, cc=cc, exp=mp.exp)
        _, kl = printed_forms(pm, pade(a, pm), a=a, s=s, cc=cc, exp=mp.exp)
        for model, ref in (("segel", seg), ("von_schlippe", vs), ("kluiters", kl)):
            for key, val in ref.items():
                got = complex(string_transfer(model, *key, pv))
                want = complex(val)
                assert abs(got - want) <= 1e-11 * abs(want) + 1e-9, (model, key, pv, got, want)


def _series_limit(expr, p):
    return sp.nsimplify(sp.limit(expr, p, 0))


@pytest.fixture(scope="module")
def symbolic_limits():
    """p -> 0 limits of the printed Segel and Von Schlippe forms, exact in sympy."""
    p = sp.symbols("p")
    a, s, cc = sp.Rational(1, 20), sp.Rational(56, 125), sp.Integer(120000)
    E = sp.exp(-2 * a * p)
    seg, vs = printed_forms(p, E, a=a, s=s, cc=cc, exp=sp.exp)
    out = {}
    for model, ref in (("segel", seg), ("von_schlippe", vs)):
        for key, expr in ref.items():
            out[(model, key)] = float(sp.limit(sp.together(expr), p, 0))
    return out


def test_steady_state_equals_stiffnesses(symbolic_limits):
    """Series limit p -> 0 of every TF equals the stiffnesses derived from the string."""
    # eq. 2.15 numbers quoted in READING-NOTES (from Table II.2)
    assert ST.C_Fa == pytest.approx(59521, abs=1)
    assert ST.C_Ma == pytest.approx(-2687, abs=1)
    assert ST.t_p == pytest.approx(0.0451, abs=1e-4)
    assert PARAMS.derived["C_Fa_string"] == pytest.approx(ST.C_Fa)
    assert PARAMS.derived["C_Ma_string"] == pytest.approx(ST.C_Ma)
    for model in MODELS:
        k = steady_state_stiffnesses(model)
        want = {
            ("Fy", "alpha"): k.C_Fa,
            ("Mz", "alpha"): k.C_Ma,
            ("Fy", "phi"): k.C_Fphi,
            ("Mz", "phi"): k.C_Mphi,
        }
        for key, val in want.items():
            h0 = string_transfer(model, *key, 0.0)
            assert np.isfinite(h0), (model, key)
            assert h0.imag == 0
            assert h0.real == pytest.approx(val, rel=1e-13, abs=1e-9), (model, key)
            if (model, key) in symbolic_limits:  # independent: sympy limit of printed form
                assert symbolic_limits[(model, key)] == pytest.approx(val, rel=1e-12, abs=1e-9)
    # the thesis statement: only the straight tangent Mz has a turn-slip steady state
    assert steady_state_stiffnesses("straight_tangent").C_Mphi == pytest.approx(ST.a * ST.C_Ma)
    # Segel's turn slip stiffness (READING-NOTES series check)
    a, s, cc = ST.a, ST.sigma, ST.c_c
    assert steady_state_stiffnesses("segel").C_Fphi == pytest.approx(
        2 / 3 * cc * a * (3 * s * s + 3 * a * s + a * a)
    )


@pytest.mark.parametrize("model", MODELS)
def test_position_inputs_eq_2_16(model):
    p = P_MOD
    for o in OUTPUTS:
        ha, hp = (string_transfer(model, o, i, p) for i in ("alpha", "phi"))
        np.testing.assert_allclose(string_transfer(model, o, "y", p), -p * ha)
        np.testing.assert_allclose(string_transfer(model, o, "psi", p), ha - p * hp)
        # psi and y responses vanish / stay finite at p = 0
        assert string_transfer(model, o, "y", 0.0) == 0
        assert np.isfinite(string_transfer(model, o, "psi", 0.0))


def test_broadcast_shape_and_dtype():
    p = a_over_lambda_to_s_over_V(np.geomspace(1e-2, 1, 12).reshape(3, 4))
    h = string_transfer("segel", "Mz", "phi", p)
    assert h.shape == (3, 4) and h.dtype == complex
    assert np.all(np.isfinite(h))
    assert p[0, 0] == pytest.approx(2j * np.pi * 1e-2 / ST.a)


def _max_errors(model, ref_model, a_over_lambda):
    p = a_over_lambda_to_s_over_V(a_over_lambda)
    out = {}
    for o in OUTPUTS:
        for i in INPUTS:
            h, r = string_transfer(model, o, i, p), string_transfer(ref_model, o, i, p)
            mag = np.max(np.abs(np.abs(h) / np.abs(r) - 1))
            ph = np.max(np.abs(np.degrees(np.angle(h / r))))
            out[(o, i)] = (mag, ph)
    return out


AL = np.geomspace(1e-3, 0.04, 400)


def test_von_schlippe_against_segel_below_0_04():
    """Thesis Sec. 2.3.3: for a/lambda < 0.04 Von Schlippe matches the exact string.

    Quantified (computed with Table II.2): the magnitude differs by at most
    0.37 % (turn slip force; 0.019 % for the side slip force) and the phase by
    at most 0.54 deg, over all outputs and inputs. The straight tangent, by
    contrast, is 14.4 deg off in the Mz/alpha phase in the same range.
    """
    err = _max_errors("von_schlippe", "segel", AL)
    assert max(m for m, _ in err.values()) < 0.004
    assert max(ph for _, ph in err.values()) < 0.6
    assert err[("Fy", "alpha")][0] < 2e-4 and err[("Mz", "alpha")][0] < 3e-5
    tang = _max_errors("straight_tangent", "segel", AL)
    assert tang[("Mz", "alpha")][1] > 10 and tang[("Mz", "phi")][0] > 1
    # beyond a/lambda = 0.04 Von Schlippe departs more (small discrepancies at high frequency)
    hi = _max_errors("von_schlippe", "segel", np.geomspace(0.04, 1.0, 200))
    assert max(m for m, _ in hi.values()) > 0.05


def test_kluiters_against_von_schlippe():
    """Second-order Pade (eq. 2.21): Kluiters within 0.026 % / 0.03 deg of Von
    Schlippe for a/lambda < 0.04, and much closer than the straight tangent."""
    err = _max_errors("kluiters", "von_schlippe", AL)
    assert max(m for m, _ in err.values()) < 3e-4
    assert max(ph for _, ph in err.values()) < 0.05
    tang = _max_errors("straight_tangent", "von_schlippe", AL)
    for key in err:
        assert err[key][0] < tang[key][0] / 10
    # Pade error in E is O((a p)^5): the error of the side-slip force shrinks ~ (a/lambda)^4
    e1 = _max_errors("kluiters", "von_schlippe", np.array([0.01]))[("Fy", "alpha")][0]
    e2 = _max_errors("kluiters", "von_schlippe", np.array([0.02]))[("Fy", "alpha")][0]
    assert 10 < e2 / e1 < 40


def test_reciprocity_of_exact_string():
    """For the exact string H_Fy,phi = -H_Mz,alpha (checked on the printed forms)."""
    seg, _ = printed_forms(P_MOD, np.exp(-2 * ST.a * P_MOD))
    np.testing.assert_allclose(seg[("Fy", "phi")], -seg[("Mz", "alpha")], rtol=1e-11)


def test_params_override():
    stiff = PARAMS.replace(c_c=2.4e5)
    h1 = string_transfer("segel", "Fy", "alpha", 3j, stiff)
    h0 = string_transfer("segel", "Fy", "alpha", 3j)
    assert h1 == pytest.approx(2 * h0)
    h2 = string_transfer("segel", "Fy", "alpha", 3j, {"a": 0.05, "sigma": 0.448, "c_c": 2.4e5})
    assert h2 == pytest.approx(h1)
