"""Tyre-only models m, mc, mct: protocol, equilibrium, exact linearisation, step responses."""

from __future__ import annotations

import numpy as np
import pytest

import shimmylib
from shimmylib.models import ModelError, tyre_only
from shimmylib.thesis.tyre_baseline import step_response, step_responses, tune_stiffness
from shimmylib.tyres.protocol import TyreOnlyModel

TYRES = ("m", "mc", "mct")


@pytest.fixture(scope="module", params=TYRES)
def tyre(request):
    return tyre_only(request.param)


def test_implements_the_protocol(tyre):
    assert isinstance(tyre, TyreOnlyModel)
    x = np.zeros(len(tyre.states))
    assert np.all(tyre.rhs(x, np.zeros(6), tyre.params) == 0)
    Fy, Mz = tyre.forces(x, np.zeros(6), tyre.params)
    assert Fy == 0 and Mz == 0


def test_broadcasts_over_a_trailing_axis(tyre):
    rng = np.random.default_rng(4)
    X = rng.normal(size=(len(tyre.states), 5)) * 0.01
    U = rng.normal(size=(6, 5)) * 0.01
    R = tyre.rhs(X, U)
    Fy, _ = tyre.forces(X, U)
    for i in range(5):
        assert np.allclose(R[:, i], tyre.rhs(X[:, i], U[:, i]))
        assert np.isclose(Fy[i], tyre.forces(X[:, i], U[:, i])[0])


def test_jacobians_match_central_differences(tyre):
    rng = np.random.default_rng(9)
    n = len(tyre.states)
    x, u = rng.normal(size=n) * 0.01, rng.normal(size=6) * 0.01
    A, B, C, D = tyre.jacobians(x, u)
    h = 1e-6

    def fd(g, z, k):
        e = np.zeros_like(z)
        e[k] = h
        return (np.asarray(g(z + e)) - np.asarray(g(z - e))) / (2 * h)

    An = np.column_stack([fd(lambda z: tyre.rhs(z, u), x, k) for k in range(n)])
    Bn = np.column_stack([fd(lambda z: tyre.rhs(x, z), u, k) for k in range(6)])
    Cn = np.column_stack([fd(lambda z: np.array(tyre.forces(z, u)), x, k) for k in range(n)])
    Dn = np.column_stack([fd(lambda z: np.array(tyre.forces(x, z)), u, k) for k in range(6)])
    for exact, num in ((A, An), (B, Bn), (C, Cn), (D, Dn)):
        assert np.allclose(exact, num, rtol=1e-6, atol=1e-6 * max(1.0, np.abs(exact).max()))


def test_model_m_state_space_is_the_straight_tangent_with_zero_contact_length():
    t = tyre_only("m")
    A, B, C, D = t.state_space()
    p = t.params
    K = shimmylib.cornering_stiffness(p["F_z"])
    t_p = shimmylib.pneumatic_trail(p["F_z"])
    s, V = p["sigma_mf"], p["V"]
    assert np.allclose(A, [[-V / s]])
    assert np.allclose(B, [[0, -1 / s, 0, V / s, 0, 0]])
    assert np.allclose(C, [[K], [-t_p * K]])
    assert np.allclose(D, 0)


def test_unknown_tyre_lists_the_valid_ones():
    with pytest.raises(ModelError, match="m, mc, mct, mctr"):
        tyre_only("string")


def test_step_response_settles_on_the_magic_formula():
    r = step_response("m", 1.0, distance=6.0)
    assert r.Fy[-1] == pytest.approx(r.Fy_steady, rel=1e-4)
    Fy, _ = shimmylib.magic_formula(np.radians(1.0), 4000.0)
    assert r.Fy_steady == pytest.approx(Fy)


def test_model_m_relaxation_length_at_small_slip_is_sigma():
    """In the linear range the 63.2 % distance of a first-order lag is sigma."""
    r = step_response("m", 0.05, distance=2.0)
    assert r.relaxation_length() == pytest.approx(shimmylib.load_parameters()["sigma_mf"], rel=1e-3)


def test_mc_relaxation_length_decreases_with_slip_and_grows_with_load():
    rs = step_responses("mc", [1.0, 10.0, 1.0], [4000.0, 4000.0, 6000.0], distance=1.5)
    s1, s10, s1_6 = (r.relaxation_length() for r in rs)
    assert s10 < s1 < s1_6


def test_batched_step_responses_equal_single_ones():
    (a, b) = step_responses("mc", [1.0, 5.0], 3000.0, distance=0.5)
    b1 = step_response("mc", 5.0, 3000.0, distance=0.5)
    assert np.allclose(b.Fy, b1.Fy, rtol=1e-4, atol=0.5)
    assert a.alpha != b.alpha


def test_tuned_carcass_stiffness_is_close_to_the_thesis_value():
    """Sec. 4.2.1: mc tuned to model m (sigma = 0.483 m), 1 deg, 4 kN; Table II.4: 1.225e5 N/m."""
    k_63 = tune_stiffness("mc", "63%")
    thesis = 1.225e5  # printed value, Table II.4
    assert k_63 == pytest.approx(thesis, rel=0.01)
    # the matched response: same relaxation length as model m within 0.1 %
    r_m = step_response("m", 1.0, distance=2.0).relaxation_length()
    r_c = step_response("mc", 1.0, distance=2.0, k_c=k_63).relaxation_length()
    assert r_c == pytest.approx(r_m, rel=1e-3)
