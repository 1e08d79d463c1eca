"""Shimmy energy (chapter 3): analytic route, periodic route, boundaries, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

import shimmylib
from shimmylib.energy import (
    NoPeriodicResponseError,
    energy_by_simulation,
    energy_components,
    periodic_response,
    shimmy_energy,
    transfer_matrix,
    zero_energy_boundary,
    zero_energy_circle,
    zero_energy_eta,
)
from shimmylib.tyres.examples import SaturatingStraightTangent
from shimmylib.tyres.linear_tyre_only import (
    LinearStringTyreOnly,
    VonSchlippeTyreOnly,
    string_tyre_only,
)
from shimmylib.tyres.protocol import TyreOnlyModel
from shimmylib.tyres.string import MODELS, string_transfer

P = shimmylib.load_parameters()
a = P["a"]
DEG = np.pi / 180.0
LINEAR = ("segel", "von_schlippe", "kluiters", "straight_tangent")


def pure_yaw_energy(model: str, lam: float) -> float:
    return float(shimmy_energy(model, lam, 1.0 * DEG, 0.0, 0.0)["W"])


def critical_wavelength_by_root_finding(model: str = "von_schlippe") -> float:
    """lambda_0 from the sign change of the pure-yaw energy, bracketed on a grid."""
    lams = a * np.geomspace(3.0, 200.0, 400)
    W = shimmy_energy(model, lams, 1.0 * DEG, 0.0, 0.0)["W"]
    change = np.flatnonzero(np.sign(W[:-1]) != np.sign(W[1:]))
    assert change.size == 1, "the pure-yaw energy must change sign exactly once for lambda > 3a"
    k = change[0]
    return brentq(lambda lam: pure_yaw_energy(model, lam), lams[k], lams[k + 1], xtol=1e-15)


# ----------------------------------------------------------------------------
# The transfer matrix and the components of eq. 3.8
# ----------------------------------------------------------------------------
def test_transfer_matrix_matches_reading_notes_with_minus_signs():
    """H11..H22 of eq. 3.7 for Von Schlippe, with the minus signs eq. 2.16 requires."""
    sig, C_Fa, C_Ma = P["sigma_string"], P.derived["C_Fa_string"], P.derived["C_Ma_string"]
    lam = np.array([10 * a, 20 * a, 40 * a])
    p = 2j * np.pi / lam
    E = np.exp(-2 * a * p)
    L = sig * p + 1
    expected = {
        "H11": -C_Fa * (2 * sig * p + 1 - E) / (2 * (sig + a) * L),
        "H12": C_Fa * (1 + E) / (2 * L),
        "H21": -C_Ma * (1 - E) / (2 * a * L),
        "H22": C_Ma * (2 * a * sig * p - (sig - a) + (sig + a) * E) / (2 * a * L),
    }
    H = transfer_matrix("von_schlippe", lam)
    for k, v in expected.items():
        np.testing.assert_allclose(H[k], v, rtol=1e-12)


def test_components_add_up_and_match_phasor_power():
    lam, A, eta, xi = 30 * a, 0.7 * DEG, 0.2, 2.0
    r = shimmy_energy("von_schlippe", lam, A, eta, xi)
    assert r["W_y"] == pytest.approx(r["W11"] + r["W12"], rel=1e-14)
    assert r["W_z"] == pytest.approx(r["W21"] + r["W22"], rel=1e-14)
    assert r["W"] == pytest.approx(r["W_y"] + r["W_z"], rel=1e-14)
    # independent: phasor power pi Im(F conj(Y)) with the transfer functions
    pp = 2j * np.pi / lam
    Y, Psi = A * eta * np.exp(1j * xi), A
    F = (
        string_transfer("von_schlippe", "Fy", "y", pp) * Y
        + string_transfer("von_schlippe", "Fy", "psi", pp) * Psi
    )
    M = (
        string_transfer("von_schlippe", "Mz", "y", pp) * Y
        + string_transfer("von_schlippe", "Mz", "psi", pp) * Psi
    )
    assert r["W_y"] == pytest.approx(np.pi * np.imag(F * np.conj(Y)), rel=1e-12)
    assert r["W_z"] == pytest.approx(np.pi * np.imag(M * np.conj(Psi)), rel=1e-12)


@pytest.mark.parametrize("model", LINEAR)
def test_energy_is_quadratic_in_amplitude(model):
    lam = a * np.array([8.0, 19.0, 40.0, 90.0])
    eta, xi = 0.15, np.radians(150)
    W1 = shimmy_energy(model, lam, 1.0 * DEG, eta, xi)
    for c in (0.1, 3.0):
        Wc = shimmy_energy(model, lam, c * DEG, eta, xi)
        for key in ("W", "W_y", "W_z"):
            np.testing.assert_allclose(Wc[key], c**2 * W1[key], rtol=1e-12)
    # and quadratic in eta at fixed A: W = W11 eta^2 + (W12 + W21) eta + W22
    etas = np.array([0.0, 0.1, 0.2, 0.3])
    W = shimmy_energy(model, 25 * a, 1.0 * DEG, etas, xi)["W"]
    assert np.polyfit(etas, W, 3)[0] == pytest.approx(0.0, abs=1e-9 * np.abs(W).max())


def test_energy_is_quadratic_in_amplitude_periodic_route():
    m = LinearStringTyreOnly("kluiters")
    W1 = shimmy_energy(m, 20 * a, 1.0 * DEG, 0.1, 1.0)["W"]
    W3 = shimmy_energy(m, 20 * a, 3.0 * DEG, 0.1, 1.0)["W"]
    assert W3 == pytest.approx(9.0 * W1, rel=1e-9)


# ----------------------------------------------------------------------------
# The sign facts of Sec. 3.2.2
# ----------------------------------------------------------------------------
def test_pure_lateral_input_dissipates():
    """W11 < 0 for every wavelength above 5a (a/lambda < 0.2), for all four models.

    (The Von Schlippe W11 turns slightly positive in a narrow band near
    lambda = 4a, far above shimmy frequencies; the exact string never does.)
    """
    lam = a / np.geomspace(1e-3, 0.2, 500)
    for model in LINEAR:
        W11 = energy_components(model, lam, 1.0 * DEG, 1.0, 0.0)["W11"]
        assert np.all(W11 < 0), model
    lam_all = a / np.geomspace(1e-3, 1.0, 2000)
    assert np.all(energy_components("segel", lam_all, 1.0 * DEG, 1.0, 0.0)["W11"] < 0)


def test_pure_lateral_dissipates_in_time_domain():
    """W11 by the periodic route: the part of W even in eta (xi and xi + pi)."""
    m = VonSchlippeTyreOnly()
    for lam in a * np.array([10.0, 20.0, 40.0]):
        A, eta = 1.0 * DEG, 0.3
        Wp = shimmy_energy(m, lam, A, eta, 0.4)["W"]
        Wm = shimmy_energy(m, lam, A, eta, 0.4 + np.pi)["W"]
        W0 = shimmy_energy(m, lam, A, 0.0, 0.0)["W"]
        assert 0.5 * (Wp + Wm) - W0 < 0


def test_pure_yaw_feeds_energy_above_critical_wavelength():
    lam0 = critical_wavelength_by_root_finding("von_schlippe")
    assert 15 * a < lam0 < 25 * a  # "approximately 20a"
    above = a * np.geomspace(lam0 / a * 1.001, 500.0, 200)
    below = a * np.geomspace(3.0, lam0 / a * 0.999, 200)
    assert np.all(shimmy_energy("von_schlippe", above, 1.0 * DEG, 0.0, 0.0)["W"] > 0)
    assert np.all(shimmy_energy("von_schlippe", below, 1.0 * DEG, 0.0, 0.0)["W"] < 0)
    assert shimmylib.energy.critical_wavelength("von_schlippe") == pytest.approx(lam0, rel=1e-10)


def test_zero_energy_circle_passes_through_origin_at_critical_wavelength():
    lam0 = critical_wavelength_by_root_finding("von_schlippe")
    c = zero_energy_circle("von_schlippe", lam0)
    dist = np.hypot(c["x"], c["y"])
    assert abs(dist - c["radius"]) < 1e-8 * c["radius"]
    # origin inside the circle for long waves, outside for short ones (Fig. 3.3)
    for lam, inside in ((40 * a, True), (10 * a, False)):
        c = zero_energy_circle("von_schlippe", lam)
        assert (np.hypot(c["x"], c["y"]) < c["radius"]) == inside
        assert bool(c["inside_positive"])


def test_zero_energy_eta_roots_have_zero_energy():
    xi = np.linspace(0, 2 * np.pi, 37)
    for lam in (10 * a, 20 * a, 40 * a):
        lo, hi = zero_energy_eta("von_schlippe", lam, xi)
        for root in (lo, hi):
            ok = np.isfinite(root)
            W = shimmy_energy("von_schlippe", lam, 1.0 * DEG, root[ok], xi[ok])
            scale = np.abs(shimmy_energy("von_schlippe", lam, 1.0 * DEG, 0.3, xi)["W11"]).max()
            np.testing.assert_allclose(W["W"], 0.0, atol=1e-10 * scale)
        # the roots lie on the circle
        c = zero_energy_circle("von_schlippe", lam)
        ok = np.isfinite(hi)
        X, Y = hi[ok] * np.cos(xi[ok]), hi[ok] * np.sin(xi[ok])
        np.testing.assert_allclose(np.hypot(X - c["x"], Y - c["y"]), c["radius"], rtol=1e-9)


def test_fig_3_6_3_7_point_signs():
    """The marked point (eta = 1.5a, xi = 150 deg): W > 0 at 40a, W < 0 at 10a."""
    W40 = shimmy_energy("von_schlippe", 40 * a, 1.0 * DEG, 1.5 * a, np.radians(150))
    W10 = shimmy_energy("von_schlippe", 10 * a, 1.0 * DEG, 1.5 * a, np.radians(150))
    assert W40["W"] > 0 and W40["W_y"] > 0 and W40["W_z"] > 0
    assert W10["W"] < 0 and W10["W_y"] > 0 and W10["W_z"] < 0


def test_contact_line_reading_equals_wheel_centre_reading_in_steady_state():
    """Fy is proportional to the contact-line offset, so int Fy d(offset) = 0 per period."""
    r = shimmy_energy("von_schlippe", a * np.array([10.0, 40.0]), DEG, 1.5 * a, 2.6)
    np.testing.assert_allclose(r["W_y_contact"], r["W_y"], rtol=1e-12)
    np.testing.assert_allclose(r["W_z_contact"], r["W_z"], rtol=1e-12)


# ----------------------------------------------------------------------------
# Analytic route = time-domain route
# ----------------------------------------------------------------------------
CASES = [
    (10 * a, 1.0 * DEG, 1.5 * a, np.radians(150)),
    (40 * a, 1.0 * DEG, 1.5 * a, np.radians(150)),
    (19 * a, 2.0 * DEG, 0.4, np.radians(-60)),
    (100 * a, 0.5 * DEG, 0.0, 0.0),
    (5 * a, 1.0 * DEG, 1.0, np.radians(200)),
]


@pytest.mark.parametrize("model", ["von_schlippe", "kluiters", "straight_tangent"])
def test_analytic_equals_periodic_route(model):
    lam, A, eta, xi = (np.array(v) for v in zip(*CASES, strict=True))
    ana = shimmy_energy(model, lam, A, eta, xi, method="analytic")
    per = shimmy_energy(model, lam, A, eta, xi, method="periodic")
    obj = shimmy_energy(string_tyre_only(model), lam, A, eta, xi)
    for key in ("W", "W_y", "W_z"):
        np.testing.assert_allclose(per[key], ana[key], rtol=1e-6)
        np.testing.assert_allclose(obj[key], ana[key], rtol=1e-6)
        # in fact to rounding
        np.testing.assert_allclose(per[key], ana[key], rtol=1e-9, atol=1e-12)


def test_periodic_route_checked_once_against_plain_simulation_von_schlippe():
    """Exact delay in both: Fourier shift on the orbit vs dense-output simulation."""
    lam, A, eta, xi = 40 * a, 1.0 * DEG, 1.5 * a, np.radians(150)
    sim = energy_by_simulation("von_schlippe", lam, A, eta, xi)
    per = periodic_response("von_schlippe", lam, A, eta, xi)
    ana = shimmy_energy("von_schlippe", lam, A, eta, xi)
    assert sim["W"] == pytest.approx(ana["W"], rel=1e-6)
    assert per.W == pytest.approx(sim["W"], rel=1e-6)
    assert per.W_y == pytest.approx(sim["W_y"], rel=1e-6)
    assert per.W_z == pytest.approx(sim["W_z"], rel=1e-6)


def test_periodic_route_checked_against_plain_simulation_nonlinear():
    m = SaturatingStraightTangent()
    lam, A, eta, xi = 30 * a, 6.0 * DEG, 0.2, 2.0
    sim = energy_by_simulation(m, lam, A, eta, xi)
    per = shimmy_energy(m, lam, A, eta, xi)
    for key in ("W", "W_y", "W_z"):
        assert float(per[key]) == pytest.approx(sim[key], rel=1e-6)


def test_periodic_response_contents():
    r = periodic_response("von_schlippe", 40 * a, DEG, 1.5 * a, np.radians(150), n_points=101)
    assert r.t.size >= 101 and r.period == pytest.approx(40 * a / P["V"])
    np.testing.assert_allclose(r.y_w, DEG * 1.5 * a * np.sin(r.omega * r.t + np.radians(150)))
    # power integrates to W; the contact line gives the forces (eq. 2.18)
    dt = r.period / r.t.size
    assert dt * r.P_y.sum() == pytest.approx(r.W_y, rel=1e-12)
    st = shimmylib.tyres.string.StringTyre.from_params(P)
    np.testing.assert_allclose(r.Fy, st.c_v * (0.5 * (r.y1 + r.y2) - r.y_w), rtol=1e-12)
    # y2 is y1 one travel time 2a/V earlier
    shift = 2 * a / P["V"] * r.omega
    th = r.omega * r.t
    Y1 = np.fft.rfft(r.y1)
    y1_shift = np.real(Y1[1] * np.exp(1j * (th - shift))) * 2 / r.t.size
    np.testing.assert_allclose(r.y2, y1_shift, atol=1e-12 * np.abs(r.y1).max())
    assert r.x_over_lambda[0] == 0 and r.x_over_lambda[-1] < 1


# ----------------------------------------------------------------------------
# Nonlinear model (built here from the protocol), boundaries along rays
# ----------------------------------------------------------------------------
def test_saturating_model_tends_to_straight_tangent_at_small_amplitude():
    m = SaturatingStraightTangent()
    lam, eta, xi = 30 * a, 0.1, 2.5
    # the tanh deviates from its tangent by (C alpha/F_max)^2/3: ~1e-8 at 0.001 deg
    for A, rel in ((0.001 * DEG, 1e-6), (1.0 * DEG, 0.05)):
        W = shimmy_energy(m, lam, A, eta, xi)["W"]
        W_lin = shimmy_energy("straight_tangent", lam, A, eta, xi)["W"]
        assert W == pytest.approx(W_lin, rel=rel)
    # saturation: W/A^2 falls with A
    W1 = shimmy_energy(m, lam, 1.0 * DEG, eta, xi)["W"]
    W8 = shimmy_energy(m, lam, 8.0 * DEG, eta, xi)["W"]
    assert W8 / 64 < 0.8 * W1


def test_ray_boundary_equals_analytic_circle():
    xi = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    # both periodic solvers; Radau asked to resolve W to 1e-9 (default 1e-4)
    cases = [(lam, kw) for lam in (10 * a, 20 * a, 40 * a)
             for kw in ({"solver": "fourier"}, {"solver": "radau", "w_rtol": 1e-9})]  # fmt: skip
    for lam, kw in cases:
        rays = zero_energy_boundary(string_tyre_only("kluiters"), lam, DEG, xi, eta_max=1.0, **kw)
        exact = zero_energy_boundary("kluiters", lam, DEG, xi, eta_max=1.0)
        assert rays.solver == kw["solver"]
        assert rays.evaluations > 0 and exact.evaluations == 0
        np.testing.assert_array_equal(np.isfinite(rays.eta[:, 0]), np.isfinite(exact.eta[:, 0]))
        k = rays.eta.shape[1]
        got, want = rays.eta, exact.eta[:, :k]
        both = np.isfinite(got) & np.isfinite(want)
        np.testing.assert_allclose(got[both], want[both], atol=1e-6)
        assert np.sum(np.isfinite(got)) == np.sum(np.isfinite(exact.eta))


def test_nonlinear_boundary_at_one_and_eight_degrees():
    m = SaturatingStraightTangent()
    xi = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    # W on the boundary to 1e-5 of its scale needs Radau steps resolving W to 1e-6
    kw = dict(eta_max=0.7, n_eta=7, w_rtol=1e-6)
    b1 = zero_energy_boundary(m, 40 * a, 1.0 * DEG, xi, **kw)
    b8 = zero_energy_boundary(m, 40 * a, 8.0 * DEG, xi, **kw)
    bf = zero_energy_boundary(m, 40 * a, 8.0 * DEG, xi, solver="fourier", eta_max=0.7, n_eta=7)
    assert (b8.solver, bf.solver) == ("radau", "fourier")
    # the two periodic solvers give one boundary
    np.testing.assert_allclose(b8.eta, bf.eta, atol=1e-5)
    for b in (b1, b8, bf):
        assert b.W_origin > 0  # pure yaw at 40a feeds energy
        assert np.all(np.isfinite(b.eta[:, 0]))  # origin inside: every ray crosses once
        e = b.eta[:, 0]
        W = shimmy_energy(m, 40 * a, b.A, e, xi)["W"]
        scale = np.abs(shimmy_energy(m, 40 * a, b.A, 0.5 * e, xi)["W"]).max()
        np.testing.assert_allclose(W, 0.0, atol=1e-5 * scale)
        assert len(b.curves()) == 1
    # a linear model's boundary does not depend on A; the saturating one's does
    assert np.nanmax(np.abs(b8.eta - b1.eta)) > 1e-3


# ----------------------------------------------------------------------------
# Protocol, failures and bad input
# ----------------------------------------------------------------------------
def test_adapters_implement_the_protocol_and_broadcast():
    for model in ("kluiters", "straight_tangent"):
        m = LinearStringTyreOnly(model)
        assert isinstance(m, TyreOnlyModel)
        n = len(m.states)
        x = np.random.default_rng(0).normal(size=(n, 7))
        u = np.random.default_rng(1).normal(size=(6, 7))
        f = m.rhs(x, u, m.params)
        Fy, Mz = m.forces(x, u, m.params)
        assert f.shape == (n, 7) and Fy.shape == (7,) and Mz.shape == (7,)
        np.testing.assert_allclose(m.rhs(x[:, 3], u[:, 3], m.params), f[:, 3])
    assert isinstance(SaturatingStraightTangent(), TyreOnlyModel)
    with pytest.raises(TypeError, match="forces_delayed"):
        VonSchlippeTyreOnly().forces(np.zeros(1), np.zeros(6), P)


class Drifting:
    """A 'tyre' whose state integrates psi^2: it drifts, no periodic response."""

    name = "drifting"
    states = ("z",)
    params = {"V": 20.0}

    def rhs(self, x, u, p):
        return (np.asarray(u)[3] ** 2 + 0.0 * np.asarray(x)[0])[None, ...]

    def forces(self, x, u, p):
        return np.asarray(x)[0], 0.0 * np.asarray(x)[0]


def test_no_periodic_response_is_reported():
    with pytest.raises(NoPeriodicResponseError, match="no periodic response"):
        shimmy_energy(Drifting(), 1.0, DEG, 0.1, 0.0)
    with pytest.raises(NoPeriodicResponseError):
        periodic_response(Drifting(), 1.0, DEG, 0.1, 0.0)
    r = shimmy_energy(Drifting(), [1.0, 2.0], DEG, 0.1, 0.0, on_failure="nan")
    assert np.all(np.isnan(r["W"]))


def test_bad_input():
    with pytest.raises(ValueError) as err:
        shimmy_energy("brush", 1.0, DEG, 0.1, 0.0)
    for name in MODELS + ("m", "mc", "mct", "mctr"):
        assert repr(name) in str(err.value)
    with pytest.raises(ValueError, match="wavelength"):
        shimmy_energy("von_schlippe", 0.0, DEG, 0.1, 0.0)
    with pytest.raises(ValueError, match="wavelength"):
        shimmy_energy("von_schlippe", [1.0, -2.0], DEG, 0.1, 0.0)
    with pytest.raises(ValueError, match="amplitude A"):
        shimmy_energy("von_schlippe", 1.0, -DEG, 0.1, 0.0)
    with pytest.raises(ValueError, match="amplitude ratio"):
        shimmy_energy("von_schlippe", 1.0, DEG, -0.1, 0.0)
    with pytest.raises(ValueError, match="wavelength"):
        shimmy_energy(SaturatingStraightTangent(), -1.0, DEG, 0.1, 0.0)
    with pytest.raises(ValueError, match="method"):
        shimmy_energy("von_schlippe", 1.0, DEG, 0.1, 0.0, method="magic")
    with pytest.raises(ValueError, match="analytic route"):
        shimmy_energy(SaturatingStraightTangent(), 1.0, DEG, 0.1, 0.0, method="analytic")
    with pytest.raises(TypeError, match="tyre-only model"):
        shimmy_energy(object(), 1.0, DEG, 0.1, 0.0)
    with pytest.raises(ValueError, match="segel"):
        shimmy_energy("segel", 1.0, DEG, 0.1, 0.0, method="periodic")


def test_broadcasting_shapes():
    lam = a * np.array([10.0, 20.0, 40.0])[:, None]
    xi = np.linspace(0, np.pi, 5)[None, :]
    for method in ("analytic", "periodic"):
        r = shimmy_energy("kluiters", lam, DEG, 0.1, xi, method=method)
        assert r["W"].shape == (3, 5) and r["W_y"].shape == (3, 5) and r["W_z"].shape == (3, 5)
    assert np.ndim(shimmy_energy("von_schlippe", 1.0, DEG, 0.1, 0.0)["W"]) == 0


class CubicRelaxation:
    """A tyre nonlinear in its state: sigma dF/dt = V (C alpha - F - F^3/F0^2)."""

    name = "cubic_relaxation"
    states = ("Fy",)
    params = {"V": 20.0, "sigma": 0.45, "C": 6e4, "F0": 2000.0, "t_p": 0.045}

    def rhs(self, x, u, p):
        F = np.asarray(x)[0]
        alpha = np.asarray(u)[3] - np.asarray(u)[1] / p["V"]
        return (p["V"] / p["sigma"] * (p["C"] * alpha - F - F**3 / p["F0"] ** 2))[None, ...]

    def forces(self, x, u, p):
        F = np.asarray(x)[0]
        return F, -p["t_p"] * F


def test_settling_fallback_when_newton_fails_from_rest():
    """Newton limited to two iterations fails from rest; settling by simulation rescues it."""
    m = CubicRelaxation()
    args = (1.5, 8.0 * DEG, 0.3, 2.0)
    ref = shimmy_energy(m, *args)["W"]
    sim = energy_by_simulation(m, *args)
    assert ref == pytest.approx(sim["W"], rel=1e-6)
    with pytest.raises(NoPeriodicResponseError, match="did not converge"):
        shimmy_energy(m, *args, max_iter=2)
    W = shimmy_energy(m, *args, max_iter=2, settle_periods=8)["W"]
    assert W == pytest.approx(ref, rel=1e-9)


@pytest.mark.parametrize("lam_over_a", [10.0, 40.0])
def test_boundary_area_converges_to_the_circle_area(lam_over_a):
    P = shimmylib.load_parameters().replace(V=shimmylib.units.from_kmh(50.0))
    circ = zero_energy_circle("von_schlippe", lam_over_a * P["a"], P)
    xi = np.linspace(0.0, 2.0 * np.pi, 720, endpoint=False)
    b = zero_energy_boundary("von_schlippe", lam_over_a * P["a"], DEG, xi, P, eta_max=10.0)
    assert b.area() == pytest.approx(np.pi * float(circ["radius"]) ** 2, rel=1e-3)
