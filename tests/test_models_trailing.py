"""Trailing wheel with models m, mc, mct: equilibrium, exact Jacobians, batching, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import shimmylib
from shimmylib.continuation.ode import ODE
from shimmylib.models import ModelError, trailing_wheel
from shimmylib.parameters import ParameterError
from shimmylib.symbolic.damping import StructureError

CASES = [(t, lat) for t in ("m", "mc", "mct") for lat in (False, True)]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"{c[0]}-{'lat' if c[1] else 'yaw'}")
def system(request):
    tyre, lateral = request.param
    return trailing_wheel(tyre, lateral=lateral)


def _state(system, rng, scale=0.02):
    return rng.normal(size=len(system.states)) * scale


def test_is_a_continuation_ode_with_named_states(system):
    assert isinstance(system, ODE)
    assert system.states[0] == "psi"
    for name in ("e", "k_psi", "V", "F_z", "zeta_s", "m_w", "m_s", "I_sz", "pDy1"):
        assert name in system.params
    assert not any(k.startswith("D_s") for k in system.params)
    base = shimmylib.load_parameters()
    assert all(system.params[k] == base[k] for k in system.params)


def test_zero_is_an_equilibrium_for_any_parameters(system):
    rng = np.random.default_rng(3)
    x0 = system.equilibrium
    for _ in range(5):
        p = dict(system.params)
        p.update(
            e=rng.uniform(-0.3, 0.5), k_psi=rng.uniform(1e3, 8e4), V=rng.uniform(5, 60),
            F_z=rng.uniform(1e3, 8e3), zeta_s=rng.uniform(0, 0.2),
        )  # fmt: skip
        assert np.all(system.f(x0, p) == 0)


def test_state_jacobian_matches_central_differences(system):
    rng = np.random.default_rng(11)
    n = len(system.states)
    for _ in range(3):
        x = _state(system, rng)
        J = system.jac(x)
        h = 1e-6
        Jn = np.column_stack(
            [(system.f(x + h * v) - system.f(x - h * v)) / (2 * h) for v in np.eye(n)]
        )
        assert np.allclose(J, Jn, rtol=1e-6, atol=1e-7 * np.abs(J).max())


def test_parameter_jacobian_matches_central_differences_for_every_parameter(system):
    rng = np.random.default_rng(5)
    x = _state(system, rng)
    f0 = np.abs(system.f(x))
    JP = system.jac_params(x)
    names = list(system.params)
    for j, name in enumerate(names):
        pv = system.params[name]
        h = 1e-5 * max(abs(pv), 1e-2)
        pp, pm = dict(system.params), dict(system.params)
        pp[name], pm[name] = pv + h, pv - h
        fd = (system.f(x, pp) - system.f(x, pm)) / (2 * h)
        exact = system.jac_p(x, None, name)
        assert np.array_equal(exact, JP[:, j])
        scale = f0 / max(abs(pv), 1e-2) + np.abs(exact) + 1e-12
        assert np.all(np.abs(fd - exact) <= 1e-6 * scale), name


def test_jac_p_includes_the_structural_damping(system):
    """D_s depends on e, k_psi and the masses: f changes with them through D_s alone."""
    x = np.zeros(len(system.states))
    x[system.states.index("dpsi")] = 0.3  # only a velocity: no tyre slip change from yaw
    p0 = dict(system.params, zeta_s=0.0)
    p1 = dict(system.params)
    for name in ("k_psi", "m_s", "I_sz"):
        d0 = system.jac_p(x, p0, name)
        d1 = system.jac_p(x, p1, name)
        assert not np.allclose(d0, d1), name


def test_batched_evaluation_equals_one_at_a_time(system):
    rng = np.random.default_rng(8)
    X = np.column_stack([_state(system, rng) for _ in range(6)])
    F = system.f_batch(X)
    J = system.jac_batch(X)
    assert F.shape == X.shape and J.shape == (6, len(system.states), len(system.states))
    for i in range(6):
        assert np.allclose(F[:, i], system.f(X[:, i]), rtol=1e-13, atol=1e-12)
        assert np.allclose(J[i], system.jac(X[:, i]), rtol=1e-13, atol=1e-12)
    # a batch's parameter column takes its own route (one column before the chain rule;
    # without the Magic Formula's coefficient gradient for a parameter it does not read):
    # every column against the single state's, which the composed code writes in full
    for name in ("e", "V", "k_psi", "F_z"):
        assert np.any(system.jac_p_batch(X, system.params, name) != 0), name
    for name in system.param_names:
        JP = system.jac_p_batch(X, system.params, name)
        assert JP.shape == X.shape, name
        for i in range(6):
            one = system.jac_p(X[:, i], None, name)
            tol = 1e-12 * max(np.max(np.abs(one)), 1e-300)
            assert np.allclose(JP[:, i], one, rtol=1e-12, atol=tol), name


def test_outputs_are_named_in_degrees_and_millimetres(system):
    x = np.zeros(len(system.states))
    x[0] = np.radians(2.0)
    out = system.outputs(x)
    assert out["psi_deg"] == pytest.approx(2.0)
    assert "Fy" in out and "Mz" in out and "alpha" in out


def test_unknown_model_lists_the_valid_ones():
    with pytest.raises(ModelError, match="m, mc, mct, mctr"):
        trailing_wheel("mx")


def test_unknown_parameter_name_is_refused(system):
    with pytest.raises(Exception, match="unknown parameter"):
        system.jac_p(system.equilibrium, None, "not_a_parameter")


@pytest.mark.parametrize(
    "change, match",
    [
        ({"k_psi": -100.0}, "not positive definite"),
        ({"V": 0.0}, "forward velocity"),
        ({"F_z": -1.0}, "vertical force"),
        ({"zeta_s": 1.5}, "damping ratio"),
    ],
)
def test_non_physical_parameters_are_refused_with_the_reason(change, match):
    sys_ = trailing_wheel("mc", lateral=True)
    p = dict(sys_.params, **change)
    with pytest.raises((ParameterError, StructureError), match=match):
        sys_.f(sys_.equilibrium, p)


def test_rim_without_mass_is_refused():
    sys_ = trailing_wheel("mc")
    p = dict(sys_.params, m_c=sys_.params["m_w"])
    with pytest.raises(ParameterError, match="rim mass"):
        sys_.f(sys_.equilibrium, p)


def test_singular_lateral_structure_is_refused():
    sys_ = trailing_wheel("m", lateral=True)
    p = dict(sys_.params, k_y=0.0)
    with pytest.raises(StructureError, match="stiffness matrix"):
        sys_.jac(sys_.equilibrium, p)


def test_model_m_linearisation_matches_the_straight_tangent_hand_derivation():
    """Yaw-only m at x = 0: I_t psi'' = -e Fy + Mz - D_s psi' - k_psi psi, sigma alpha' = ..."""
    sys_ = trailing_wheel("m")
    p = sys_.params
    J = sys_.jac(sys_.equilibrium)
    m = p["m_s"] + p["m_w"]
    I_t = p["I_sz"] + p["I_wz"] + m * p["e"] ** 2
    K = shimmylib.cornering_stiffness(p["F_z"])
    t_p = shimmylib.pneumatic_trail(p["F_z"])
    D_s = 2 * p["zeta_s"] * np.sqrt(I_t * p["k_psi"])
    V, e, s = p["V"], p["e"], p["sigma_mf"]
    expected = np.array(
        [
            [0, 1, 0],
            [-p["k_psi"] / I_t, -D_s / I_t, -(e + t_p) * K / I_t],
            [V / s, e / s, -V / s],
        ]
    )
    assert np.allclose(J, expected, rtol=1e-12)


def test_unknown_zeta7_form_is_refused():
    with pytest.raises(ModelError, match="zeta7"):
        trailing_wheel("mct", zeta7="tanh")
