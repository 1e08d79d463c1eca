"""The trailing wheel composed in C (symbolic.composed) against the numpy chain rule."""

import numpy as np
import pytest

import shimmylib as sl
from shimmylib.symbolic.composed import COMPOSED

pytestmark = pytest.mark.skipif(
    sl.trailing_wheel("m")._c_f is None, reason="no C compiler: the numpy route serves alone"
)

VARIANTS = [("m", False), ("mc", False), ("mct", False), ("mctr", False), ("mct", True)]


def _numpy_route(model):
    """The same model with the composition switched off (the parts and numpy's glue)."""
    c_f, c_jac = model._c_f, model._c_jac
    model._c_f, model._c_jac = None, {True: None, False: None}
    return c_f, c_jac


def _restore(model, saved):
    model._c_f, model._c_jac = saved


def _states(model, k: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return 0.05 * rng.standard_normal((len(model.states), k))


@pytest.mark.parametrize(("tyre", "lateral"), VARIANTS)
def test_f_and_both_jacobians_equal_the_numpy_composition(tyre, lateral):
    model = sl.trailing_wheel(tyre, lateral=lateral)
    assert set(COMPOSED) <= set(model._mod.compiled)
    P = model.param_vector()
    X = _states(model, 6)
    fast = [(model._rhs(x, P), *model._jacs(x, P)) for x in X.T]
    fast_batch = (model._rhs(X, P), *model._jacs(X, P))
    saved = _numpy_route(model)
    try:
        slow = [(model._rhs(x, P), *model._jacs(x, P)) for x in X.T]
        slow_batch = (model._rhs(X, P), *model._jacs(X, P))
    finally:
        _restore(model, saved)
    for a, b in [*zip(fast, slow, strict=True), (fast_batch, slow_batch)]:
        for u, v in zip(a, b, strict=True):
            np.testing.assert_allclose(u, v, rtol=1e-12, atol=1e-12 * np.abs(v).max())


@pytest.mark.parametrize(("tyre", "lateral"), [("m", False), ("mct", True)])
def test_the_jacobians_are_the_derivatives_of_f(tyre, lateral):
    # independent of both compositions: central differences of f itself
    model = sl.trailing_wheel(tyre, lateral=lateral)
    P = model.param_vector()
    x = _states(model, 1, seed=3)[:, 0]
    J, JP = model._jacs(x, P)
    for k in range(x.size):
        h = 1e-6 * (1 + abs(x[k]))
        e = np.zeros_like(x)
        e[k] = h
        d = (model.f(x + e, P) - model.f(x - e, P)) / (2 * h)
        np.testing.assert_allclose(J[:, k], d, rtol=1e-5, atol=1e-6 * np.abs(J).max())
    for name in ("e", "V", "k_psi"):
        i = model.param_names.index(name)
        h = 1e-6 * max(1.0, abs(P[i]))
        Pp, Pm = P.copy(), P.copy()
        Pp[i] += h
        Pm[i] -= h
        d = (model.f(x, Pp) - model.f(x, Pm)) / (2 * h)
        np.testing.assert_allclose(JP[:, i], d, rtol=1e-5, atol=1e-6 * np.abs(JP).max())


def test_f_and_jac_is_f_and_jac():
    model = sl.trailing_wheel("mct")
    x = _states(model, 1)[:, 0]
    f, J = model.f_and_jac(x)
    np.testing.assert_array_equal(f, model.f(x))
    np.testing.assert_array_equal(J, model.jac(x))


def test_a_state_that_is_not_finite_takes_the_numpy_route():
    # the C code gives nan where the numpy route may warn or raise: the numpy route's
    # own result is what the caller gets
    model = sl.trailing_wheel("m")
    x = np.array([0.01, np.nan, 0.0])
    fast = model.f(x)
    saved = _numpy_route(model)
    try:
        slow = model.f(x)
    finally:
        _restore(model, saved)
    np.testing.assert_array_equal(fast, slow)


def test_large_batches_stay_on_numpy_where_it_is_quicker(monkeypatch):
    model = sl.trailing_wheel("m")
    assert not model._c_large  # model m's Magic Formula: numpy on large batches
    calls = []
    f = model._c_f

    def counting(X, P):
        calls.append(X.shape)
        return f(X, P)

    monkeypatch.setattr(model, "_c_f", counting)
    P = model.param_vector()
    model.f_batch(_states(model, 8), P)
    model.f_batch(_states(model, 400), P)
    assert calls == [(3, 8)]


@pytest.mark.parametrize("tyre", ["m", "mctr"])
def test_the_quick_parameter_check_admits_exactly_what_the_rules_admit(tyre):
    # validate compares a vector with open and closed bounds at once and goes rule by
    # rule only when that fails: a value the rules refuse must still be refused
    from shimmylib.models import _POSITIVE
    from shimmylib.parameters import ParameterError
    from shimmylib.symbolic.damping import StructureError

    model = sl.trailing_wheel(tyre)
    num = model._num
    P0 = num.pvec(None)
    # the structure's stiffness matrix (eqs. 4.16-4.19) is diagonal: positive definite
    stiff = ["k_psi"] + (["k_y"] if model.lateral else [])
    for i, name in enumerate(num.param_names):
        for v in (-1.0, 0.0, 0.5, 1.0, 2.0, np.nan, np.inf, -np.inf):
            P = P0.copy()
            P[i] = v
            ok = bool(num._kind_ok(P).all()) and all(
                P[num._index[n]] > 0 for n in _POSITIVE if n in num._index
            )
            if name == "zeta_s":
                ok = ok and 0 <= v < 1
            ok = ok and all(P[num._index[n]] > 0 for n in stiff)
            for names, _, _ in num._rims:  # derived rim masses and inertia
                ix = [num._index[n] for n in names]
                ok = ok and P[ix[0]] - sum(P[j] for j in ix[1:]) > 0
            try:
                num.validate(P)
                admitted = True
            except ParameterError:
                admitted = False
            except StructureError:  # refused by the structure check (e.g. k_psi < 0)
                admitted = False
            assert admitted == ok, (name, v)
