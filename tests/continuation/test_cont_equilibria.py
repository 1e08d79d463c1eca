"""Equilibrium branches: LP, H, BP against normal forms and classic systems."""

import numpy as np
import pytest
from cont_systems import brusselator, hopf_normal_form, lorenz

from shimmylib import continuation as cont


def fold_system():
    return cont.ODE(lambda x, p: np.array([p["mu"] - x[0] ** 2, -x[1]]), {"mu": 1.0})


def pitchfork_system():
    return cont.ODE(
        lambda x, p: np.array([p["mu"] * x[0] - x[0] ** 3, -x[1] + x[0] ** 2]), {"mu": -1.0}
    )


def test_fold_normal_form():
    eq = cont.equilibria(fold_system(), [1.0, 0.0], "mu", (-1, 1))
    lp = eq.of_kind("LP")
    assert len(lp) == 1
    assert abs(lp[0].params["mu"]) < 1e-10
    assert np.max(np.abs(lp[0].x)) < 1e-10
    df = eq.points
    assert np.max(np.abs(df.mu - df.x0**2)) < 1e-10
    # Both halves: x > 0 stable, x < 0 unstable.
    assert df.stable[df.x0 > 1e-3].all() and not df.stable[df.x0 < -1e-3].any()
    assert eq.stop_reason.startswith("reached the bound mu = 1")
    assert (df.residual < 1e-12).all()


def test_pitchfork_and_branch_switching():
    sys = pitchfork_system()
    eq = cont.equilibria(sys, [0.0, 0.0], "mu", (-1, 1))
    (bp,) = eq.of_kind("BP")
    assert abs(bp.params["mu"]) < 1e-12
    assert eq.points.mu.iloc[0] == -1.0 and eq.points.mu.iloc[-1] == 1.0
    sec = cont.equilibria(sys, bp, "mu", (-1, 1))
    df = sec.points
    assert len(df) > 20
    # The secondary branch is x^2 = mu on both sides (the Z2 pair), y = x^2.
    assert np.max(np.abs(df.x0**2 - df.mu)) < 1e-10
    assert np.max(np.abs(df.x1 - df.x0**2)) < 1e-10
    assert df.x0.min() < -0.9 and df.x0.max() > 0.9
    assert df.stable[df.mu > 1e-3].all()
    assert sys.params == {"mu": -1.0}


def test_hopf_supercritical_and_subcritical():
    for a, b, w in [(-1.0, 0.3, 2.0), (0.5, -0.7, 1.3)]:
        eq = cont.equilibria(hopf_normal_form(a, b, w), [0.0, 0.0], "mu", (-0.5, 0.5))
        (h,) = eq.of_kind("H")
        assert abs(h.params["mu"]) < 1e-10
        assert abs(h.data["omega"] - w) < 1e-10
        assert abs(h.data["l1"] - 2 * a / w) < 1e-7 * abs(2 * a / w)
        assert eq.points.stable[eq.points.mu < 0].all()


def test_lorenz_hopf():
    sys = lorenz(10.0)
    c = np.sqrt(8 / 3 * 9)
    eq = cont.equilibria(sys, [c, c, 9.0], "rho", (10, 30))
    (h,) = eq.of_kind("H")
    assert abs(h.params["rho"] - 470 / 19) < 1e-9
    assert abs(h.data["omega"] - np.sqrt(8 / 3 * (10 + 470 / 19))) < 1e-9
    assert h.data["l1"] > 0  # subcritical (known)


def test_brusselator_hopf():
    for A in (0.7, 1.0, 2.0):
        sys = brusselator(A, 1.0)
        eq = cont.equilibria(sys, [A, 1.0 / A], "B", (1.0, 1 + A * A + 1.5))
        (h,) = eq.of_kind("H")
        assert abs(h.params["B"] - (1 + A * A)) < 1e-10
        assert abs(h.data["omega"] - A) < 1e-10


def test_neutral_saddle_not_hopf():
    # Eigenvalues -mu +- 2 (real): their sum crosses zero at mu = 0 but it is no Hopf.
    def f(x, p):
        return np.array([-p["mu"] * x[0] + 2 * x[1], 2 * x[0] - p["mu"] * x[1]])

    sys = cont.ODE(f, {"mu": -1.0})
    eq = cont.equilibria(sys, [0.0, 0.0], "mu", (-1, 1))
    assert not eq.of_kind("H")


def test_user_points_and_bounds():
    eq = cont.equilibria(
        fold_system(), [1.0, 0.0], "mu", (0.0, 1.0), user_points={"mu": [0.25, 0.5]}
    )
    uz = eq.of_kind("UZ")
    assert [round(s.params["mu"], 14) for s in uz] == [0.5, 0.25, 0.25, 0.5]
    for s in uz:
        assert abs(s.params["mu"] - round(s.params["mu"], 2)) == 0.0
        assert abs(abs(s.x[0]) - np.sqrt(s.params["mu"])) < 1e-12
    # A start on the upper bound runs inward.
    assert eq.points.mu.max() == 1.0


def test_parameters_of_very_different_scales():
    # x' = (F - F0) / F0 * scale... a fold at F = 4000 N with a state in metres.
    def f(x, p):
        return np.array([(p["Fz"] - 4000.0) * 1e-4 - (x[0] / 0.01) ** 2 + p["e"] * 0.0])

    sys = cont.ODE(f, {"Fz": 5000.0, "e": 0.1})
    eq = cont.equilibria(sys, [0.01], "Fz", (3000, 6000))
    (lp,) = eq.of_kind("LP")
    assert abs(lp.params["Fz"] - 4000.0) < 1e-10 * 4000
    assert lp.params["e"] == 0.1


def test_special_points_params_are_independent_copies():
    sys = hopf_normal_form(-1, 0, 1)
    eq = cont.equilibria(sys, [0.0, 0.0], "mu", (-0.5, 0.5), user_points={"mu": [0.1]})
    sp = eq.special
    assert len(sp) == 2 and [s.kind for s in sp] == ["H", "UZ"]
    sp[0].params["mu"] = 99.0
    assert sp[1].params["mu"] == 0.1 and sys.params["mu"] == -0.5
    text = str(eq)
    assert "H " in text and "UZ" in text and "points" in text


def test_errors_in_user_terms():
    sys = fold_system()
    with pytest.raises(cont.ContinuationError, match="unknown parameter 'nu'"):
        cont.equilibria(sys, [1.0, 0.0], "nu", (0, 1))
    with pytest.raises(cont.ContinuationError, match="length 3"):
        cont.equilibria(sys, [1.0, 0.0, 0.0], "mu", (0, 1))
    with pytest.raises(cont.ContinuationError, match="not close to an equilibrium"):
        cont.equilibria(
            cont.ODE(lambda x, p: np.array([1.0 + x[0] ** 2]), {"mu": 0.0}), [0.0], "mu", (0, 1)
        )
    with pytest.raises(cont.ContinuationError, match="outside the bounds"):
        cont.equilibria(sys, [1.0, 0.0], "mu", (2, 3))
    with pytest.raises(cont.ContinuationError, match="unknown option"):
        cont.equilibria(sys, [1.0, 0.0], "mu", (0, 1), stepsize=0.1)
    with pytest.raises(cont.ContinuationError, match="user_points"):
        cont.equilibria(sys, [1.0, 0.0], "mu", (0, 1), user_points={"e": [1]})


def test_numerical_derivatives_and_no_complex_to_jac():
    seen = []

    def f(x, p):
        return np.array([p["mu"] * x[0] - x[0] ** 3 + np.sin(x[1]), -x[1] + p["mu"] ** 2])

    def jac(x, p):
        seen.append(np.iscomplexobj(x) or any(isinstance(v, complex) for v in p.values()))
        return np.array([[p["mu"] - 3 * x[0] ** 2, np.cos(x[1])], [0.0, -1.0]])

    sys = cont.ODE(f, {"mu": 0.3}, jac=jac)
    x = np.array([0.4, 0.2])
    jp = sys.jac_p(x, sys.params, "mu")
    assert np.allclose(jp, [0.4, 0.6], atol=1e-13)
    num = cont.ODE(f, {"mu": 0.3})
    assert np.allclose(num.jac(x, num.params), jac(x, sys.params), atol=1e-13)
    sys.params["mu"] = 2.0
    eq = cont.equilibria(sys, [0.4, 4.0], "mu", (2.0, 3.0))
    assert len(eq.points) > 5 and not any(seen)

    # A non-complex-safe f falls back to finite differences.
    g = cont.ODE(lambda x, p: np.array([abs(x[0]) ** 3 + x[1], -x[1]]), {"mu": 0.0})
    J = g.jac(np.array([0.5, 1.0]), g.params)
    assert np.allclose(J, [[0.75, 1.0], [0.0, -1.0]], atol=1e-8)


def test_l1_with_quadratic_terms_against_planar_formula():
    """Random quadratic + cubic terms: l1 = 2 a / omega with a from the classical
    planar formula (Guckenheimer & Holmes, eq. 3.4.11)."""
    rng = np.random.default_rng(3)
    w = 1.7
    c2 = rng.normal(size=(2, 3))  # x^2, xy, y^2
    c3 = rng.normal(size=(2, 4))  # x^3, x^2 y, x y^2, y^3

    def f(X, p):
        x, y = X[0], X[1]
        nl = c2[:, 0] * x * x + c2[:, 1] * x * y + c2[:, 2] * y * y
        nl = nl + c3[:, 0] * x**3 + c3[:, 1] * x * x * y + c3[:, 2] * x * y * y + c3[:, 3] * y**3
        return np.array([p["mu"] * x - w * y + nl[0], w * x + p["mu"] * y + nl[1]])

    fxx, fxy, fyy = 2 * c2[0, 0], c2[0, 1], 2 * c2[0, 2]
    gxx, gxy, gyy = 2 * c2[1, 0], c2[1, 1], 2 * c2[1, 2]
    fxxx, fxyy, gxxy, gyyy = 6 * c3[0, 0], 2 * c3[0, 2], 2 * c3[1, 1], 6 * c3[1, 3]
    a = (fxxx + fxyy + gxxy + gyyy) / 16 + (
        fxy * (fxx + fyy) - gxy * (gxx + gyy) - fxx * gxx + fyy * gyy
    ) / (16 * w)
    eq = cont.equilibria(cont.ODE(f, {"mu": -0.1}), [0.0, 0.0], "mu", (-0.1, 0.1))
    (h,) = eq.of_kind("H")
    assert abs(h.data["l1"] - 2 * a / w) < 1e-9 * abs(2 * a / w)
    # the error estimate covers the actual error and stays far below l1 itself
    assert abs(h.data["l1"] - 2 * a / w) <= h.data["l1_error"] <= 1e-8 * abs(2 * a / w)


def test_l1_error_estimate_covers_the_scatter_on_model_m():
    """The differences of l1 depend on the phase of the eigenvector q; on model m
    (Jacobian entries from 1 to 2e4) their scatter stays within each estimate,
    which is far below |l1|: the estimate is neither blind nor so wide that it
    would hide a sign."""
    import shimmylib as sl
    from shimmylib.continuation._systems import first_lyapunov

    m = sl.trailing_wheel("m").replace(F_z=4000.0, zeta_s=0.02)
    eq = cont.equilibria(m, m.equilibrium, "e", (-0.1, 0.7))
    for h in eq.of_kind("H"):
        vals, errs = [], []
        for phase in np.linspace(0.0, 3.0, 7):
            noise: list[float] = []
            q = h.data["q"] * np.exp(1j * phase)
            vals.append(first_lyapunov(m, h.x, dict(h.params), h.data["omega"], q, noise)[0])
            errs.append(noise[0])
        assert np.ptp(vals) <= 2 * min(errs), (np.ptp(vals), min(errs))
        assert max(errs) <= 1e-4 * abs(h.data["l1"])


class OutsideDomain(ValueError):
    pass


def test_a_step_past_the_domain_is_shortened_not_fatal():
    """f is defined for mu >= 0 only; long steps towards the bound mu = 0 predict past
    it: the step is shortened and the branch lands on the bound."""

    def f(x, p):
        if p["mu"] < 0:
            raise OutsideDomain(f"mu = {p['mu']:.3g} < 0")
        return np.array([p["mu"] + 1.0 - x[0]])

    def jac(x, p):
        return np.array([[-1.0]])

    def jac_p(x, p, name):  # exact: differences across the bound would leave the domain
        return np.array([1.0])

    sys = cont.ODE(f, {"mu": 1.0}, jac=jac, jac_p=jac_p, domain_errors=(OutsideDomain,))
    eq = cont.equilibria(sys, [2.0], "mu", (0.0, 1.0), ds=0.5, ds_max=2.0)
    assert eq.stop_reason == "reached the bound mu = 0"
    assert np.max(np.abs(eq.points.x0 - 1.0 - eq.points.mu)) < 1e-10
    plain = cont.ODE(f, {"mu": 1.0}, jac=jac, jac_p=jac_p)
    with pytest.raises(OutsideDomain):  # without it the error is the user's to see
        cont.equilibria(plain, [2.0], "mu", (0.0, 1.0), ds=0.5, ds_max=2.0)
    with pytest.raises(cont.ContinuationError, match="tuple of exception classes"):
        cont.ODE(f, {"mu": 1.0}, domain_errors=OutsideDomain)
