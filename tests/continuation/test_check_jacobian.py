"""ODE(check_jacobian=True): supplied derivatives are compared with those of f."""

import numpy as np
import pytest

from shimmylib import continuation as cont


def f(x, p):
    r2 = x[0] ** 2 + x[1] ** 2
    return np.array([p["mu"] * x[0] - x[1] - x[0] * r2, x[0] + p["mu"] * x[1] - x[1] * r2])


def jac(x, p):
    r2 = x[0] ** 2 + x[1] ** 2
    return np.array(
        [
            [p["mu"] - r2 - 2 * x[0] ** 2, -1 - 2 * x[0] * x[1]],
            [1 - 2 * x[0] * x[1], p["mu"] - r2 - 2 * x[1] ** 2],
        ]
    )


def jac_p(x, p, name):
    return np.array([x[0], x[1]])


def real_only(x, p):
    # not complex-safe (abs of a complex number is real): central differences are used
    x = np.asarray(x)
    if np.iscomplexobj(x):
        return np.abs(x)
    return f(x, p)


def test_right_derivatives_pass_and_find_the_hopf_point():
    sys = cont.ODE(f, {"mu": -0.5}, jac=jac, jac_p=jac_p, states=["x", "y"], check_jacobian=True)
    eq = cont.equilibria(sys, [0.0, 0.0], "mu", (-0.5, 0.5))
    assert [round(h.params["mu"], 12) for h in eq.of_kind("H")] == [0.0]


def test_a_wrong_entry_is_named():
    def bad(x, p):
        J = jac(x, p)
        J[1, 0] += 0.3
        return J

    sys = cont.ODE(f, {"mu": -0.5}, jac=bad, states=["x", "y"], check_jacobian=True)
    with pytest.raises(cont.ContinuationError, match=r"df\[y\]/dx: supplied 1\.3, from f 1\b") as e:
        cont.equilibria(sys, [0.0, 0.0], "mu", (-0.5, 0.5))
    assert "1 entry" in str(e.value) and "first state" in str(e.value)


def test_a_jacobian_right_only_at_the_equilibrium_is_caught_nearby():
    # the linearisation at the origin: exact there, wrong anywhere else
    lin = lambda x, p: np.array([[p["mu"], -1.0], [1.0, p["mu"]]])  # noqa: E731
    sys = cont.ODE(f, {"mu": -0.5}, jac=lin, states=["x", "y"], check_jacobian=True)
    with pytest.raises(cont.ContinuationError, match="near the first one") as e:
        sys.jac(np.zeros(2))
    assert "4 entries" in str(e.value)


def test_a_wrong_parameter_derivative_is_named():
    wrong = lambda x, p, name: np.array([x[0], 0.0])  # noqa: E731
    sys = cont.ODE(f, {"mu": -0.5}, jac=jac, jac_p=wrong, states=["x", "y"], check_jacobian=True)
    with pytest.raises(cont.ContinuationError, match=r"(?s)jac_p for 'mu'.*df\[y\]/dmu"):
        sys.jac_p(np.array([0.1, 0.0]), sys.params, "mu")


def test_central_differences_when_f_is_not_complex_safe():
    def bad(x, p):
        J = jac(x, p)
        J[0, 1] *= 1.001  # a 0.1 % error is found even by central differences
        return J

    ok = cont.ODE(real_only, {"mu": -0.5}, jac=jac, states=["x", "y"], check_jacobian=True)
    ok.jac(np.array([0.2, -0.1]))
    sys = cont.ODE(real_only, {"mu": -0.5}, jac=bad, states=["x", "y"], check_jacobian=True)
    with pytest.raises(cont.ContinuationError, match=r"(?s)central differences.*df\[x\]/dy"):
        sys.jac(np.array([0.2, -0.1]))


def test_off_by_default_and_checked_once():
    calls = []

    def counted(x, p):
        calls.append(1)
        return jac(x, p)

    sys = cont.ODE(f, {"mu": -0.5}, jac=counted, states=["x", "y"], check_jacobian=True)
    for _ in range(3):
        sys.jac(np.array([0.1, 0.2]))
    assert len(calls) == 4  # three calls, and one more at the nearby state, once
    wrong = cont.ODE(f, {"mu": -0.5}, jac=lambda x, p: 0 * jac(x, p), states=["x", "y"])
    assert np.all(wrong.jac(np.zeros(2)) == 0)  # not checked unless asked


def test_check_jacobian_must_be_a_bool():
    with pytest.raises(cont.ContinuationError, match="check_jacobian must be True or False"):
        cont.ODE(f, {"mu": 0.0}, states=["x", "y"], check_jacobian="yes")
