"""The simplified Magic Formula of Appendix I."""

import numpy as np
import pytest
import sympy as sp

from shimmylib import (
    cornering_stiffness,
    load_parameters,
    magic_formula,
    pneumatic_trail,
    turn_slip_factors,
)
from shimmylib.tyres.magic_formula import MF_PARAMETER_NAMES, mf_expressions

FZ = 4000.0


def test_zetas_are_one_without_turn_slip():
    alpha = np.linspace(-0.4, 0.4, 9)
    for Fz in (2000.0, 4000.0, 6000.0):
        for k, z in turn_slip_factors(alpha, Fz, 0.0).items():
            np.testing.assert_array_equal(z, 1.0, err_msg=k)


@pytest.mark.parametrize("Fz", [2000.0, 4000.0, 6000.0])
def test_odd_in_alpha(Fz):
    a = np.linspace(0, 0.5, 51)
    Fy, Mz = magic_formula(a, Fz)
    Fy_, Mz_ = magic_formula(-a, Fz)
    np.testing.assert_allclose(Fy_, -Fy, rtol=0, atol=1e-9)
    np.testing.assert_allclose(Mz_, -Mz, rtol=0, atol=1e-9)


def test_slopes_at_origin():
    """dFy/dalpha = K_ya and -dMz/dFy = t_p = D_t0 at zero slip (READING-NOTES, 4 kN)."""
    h = 1e-6
    (Fp, Mp), (Fm, Mm) = magic_formula(h, FZ), magic_formula(-h, FZ)
    K = (Fp - Fm) / (2 * h)
    assert K == pytest.approx(cornering_stiffness(FZ), rel=1e-8)
    assert cornering_stiffness(FZ) == pytest.approx(53.35e3, rel=1e-3)  # printed value
    t_p = -(Mp - Mm) / (Fp - Fm)
    assert t_p == pytest.approx(pneumatic_trail(FZ), rel=1e-7)
    assert pneumatic_trail(FZ) == pytest.approx(0.03762, rel=1e-9)  # R0 qDz1 at rated load


def test_finite_everywhere():
    alpha = np.linspace(-np.pi / 2 + 1e-3, np.pi / 2 - 1e-3, 61)[:, None]
    phi = np.concatenate([[0.0, -0.0, 1e-12, -1e-12], np.linspace(-200, 200, 41)])[None, :]
    for form in ("atan", "acos"):
        Fy, Mz = magic_formula(alpha, FZ, phi, zeta7=form)
        assert Fy.shape == (61, 45)
        assert np.all(np.isfinite(Fy)) and np.all(np.isfinite(Mz)), form


def test_broadcasting():
    a = np.linspace(-0.2, 0.2, 5)
    Fz = np.array([[2000.0], [4000.0], [6000.0]])
    Fy, Mz = magic_formula(a, Fz, 1.0)
    assert Fy.shape == Mz.shape == (3, 5)
    for i, fz in enumerate(Fz[:, 0]):
        for j, aj in enumerate(a):
            f, m = magic_formula(aj, fz, 1.0)
            assert Fy[i, j] == pytest.approx(f, rel=1e-14)
            assert Mz[i, j] == pytest.approx(m, rel=1e-14)


def test_separate_moment_inputs():
    # the moment follows alpha_t and phi_M; the force does not
    F1, M1 = magic_formula(0.05, FZ, 0.5)
    F2, M2 = magic_formula(0.05, FZ, 0.5, alpha_t=0.02, phi_M=1.0)
    assert F2 == F1
    assert M2 != M1
    Mz_only = magic_formula(0.02, FZ, 1.0)[1]
    # with alpha = alpha_t and phi = phi_M the two routes coincide
    assert magic_formula(0.02, FZ, 1.0, alpha_t=0.02, phi_M=1.0)[1] == Mz_only


def test_zeta7_forms_differ_only_with_turn_slip():
    a = np.linspace(-0.3, 0.3, 31)
    for phi in (0.0,):
        np.testing.assert_array_equal(
            magic_formula(a, FZ, phi, zeta7="atan")[1], magic_formula(a, FZ, phi, zeta7="acos")[1]
        )
    Ma = magic_formula(a, FZ, 2.0, zeta7="atan")[1]
    Mc = magic_formula(a, FZ, 2.0, zeta7="acos")[1]
    assert np.max(np.abs(Ma - Mc)) > 1.0  # N m: the choice matters under turn slip
    # acos tends to the pure side slip value 1 as phi -> 0; the printed atan does not
    z_acos = turn_slip_factors(0.0, FZ, 1e-6, zeta7="acos")["zeta7"]
    z_atan = turn_slip_factors(0.0, FZ, 1e-6, zeta7="atan")["zeta7"]
    assert z_acos > 0.99 and z_atan < 0.01


def test_turn_slip_reduces_force_peak():
    a = np.linspace(0, 0.35, 200)
    F0 = magic_formula(a, FZ, 0.0)[0].max()
    F3 = magic_formula(a, FZ, 3.0)[0].max()
    assert F3 < F0


def test_options_and_errors():
    with pytest.raises(ValueError, match="zeta7"):
        magic_formula(0.1, FZ, zeta7="asin")
    with pytest.raises(ValueError, match="F_z must be positive"):
        magic_formula(0.1, -10.0)
    with pytest.raises(ValueError, match="alpha contains NaN"):
        magic_formula(np.nan, FZ)
    with pytest.raises(KeyError, match="missing"):
        magic_formula(0.1, FZ, params={"R_0": 0.3})
    # MF 6.1's cos(alpha) on the trail changes Mz away from zero slip only
    assert magic_formula(0.2, FZ, trail_cos_alpha=True)[1] != magic_formula(0.2, FZ)[1]
    assert magic_formula(0.0, FZ, trail_cos_alpha=True)[1] == 0.0


def test_params_from_a_set():
    p = load_parameters()
    assert magic_formula(0.1, FZ, 0.3, params=p) == magic_formula(0.1, FZ, 0.3)


def test_sympy_backend_matches_numpy():
    aF, pF, at, pM, Fz = sp.symbols("alpha_F phi_F alpha_t phi_M F_z")
    p = load_parameters()
    P = {n: p[n] for n in MF_PARAMETER_NAMES}
    ex = mf_expressions(aF, pF, at, pM, Fz, P)
    f = sp.lambdify((aF, pF, at, pM, Fz), [ex["Fy"], ex["Mz"]], "numpy")
    for args in [(0.1, 0.5, 0.08, 0.7, 3500.0), (-0.2, -1.0, -0.1, -2.0, 5000.0)]:
        Fy_s, Mz_s = f(*args)
        Fy_n, Mz_n = magic_formula(args[0], args[4], args[1], alpha_t=args[2], phi_M=args[3])
        assert Fy_s == pytest.approx(Fy_n, rel=1e-12)
        assert Mz_s == pytest.approx(Mz_n, rel=1e-12)
