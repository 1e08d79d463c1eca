"""The float route of the generated code (symbolic.pointwise) against the numpy route."""

import math
import warnings
from types import ModuleType

import numpy as np
import pytest

import shimmylib as sl
from shimmylib.symbolic.pointwise import PointwiseModule, pointwise


def _module(source: str) -> ModuleType:
    mod = ModuleType("_test_generated")
    code = compile(source, "<test>", "exec")
    exec(code, mod.__dict__)
    mod.__dict__["__code_object__"] = code
    return mod


@pytest.mark.parametrize("tyre", ["m", "mct", "mctr"])
def test_every_function_agrees_with_numpy_at_single_states(tyre):
    model = sl.trailing_wheel(tyre)
    mod = model._mod
    assert isinstance(mod, PointwiseModule)
    rng = np.random.default_rng(1)
    P = model.param_vector()
    n = len(model.states)
    for _ in range(5):
        X = model.equilibrium + 0.05 * rng.standard_normal(n)
        S = mod.slips_val(X, P)[0]
        T = mod.mf_val(S, P)[0]
        XT = np.concatenate([X, T])
        calls = {
            "slips_val": (X,), "slips_jac": (X,), "mf_val": (S,), "mf_grad": (S,),
            "mf_grad_s": (S,), "dyn_val": (XT,), "dyn_jac": (XT,), "struct_val": (None,),
        }  # fmt: skip
        for name, (arg,) in calls.items():
            # the twin itself: a raise on the float route would hide behind the fallback
            fast = getattr(mod.twin, name)(None if arg is None else arg.tolist(), P.tolist())
            slow = getattr(mod.module, name)(arg, P)
            for a, b in zip(fast, slow, strict=True):
                np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * (1 + np.abs(b).max()))


def test_single_points_take_the_float_route_and_batches_numpy():
    source = (
        "import numpy\n"
        "SEEN = []\n"
        "def f_val(X, P):\n"
        "    SEEN.append(type(X).__name__)\n"
        "    return (numpy.zeros(numpy.shape(X)),)\n"
    )
    mod = pointwise(_module(source))
    P = np.ones(2)
    mod.f_val(np.ones(3), P)
    mod.f_val(np.ones((3, 4)), P)
    mod.f_val(np.ones(3), np.ones((2, 4)))  # a batch of parameters
    assert mod.module.SEEN == ["ndarray", "ndarray"]  # the numpy code saw the batches only
    assert mod.f_val.__wrapped__ is mod.module.f_val


def test_where_floats_raise_the_numpy_result_is_returned():
    """sqrt of a negative, a division by zero: numpy's nan and inf, as before."""
    mod = pointwise(_module(
        "import numpy\n"
        "def f_val(X, P):\n"
        "    out = numpy.zeros((3,) + numpy.shape(X)[1:])\n"
        "    out[0] = numpy.sqrt(X[0])\n"
        "    out[1] = P[0] / X[1]\n"
        "    out[2] = numpy.arctan(X[0]) * numpy.sign(X[1])\n"
        "    return (out,)\n"
    ))  # fmt: skip
    P = np.array([2.0])
    (ok,) = mod.f_val(np.array([4.0, 2.0]), P)
    np.testing.assert_array_equal(ok, [2.0, 1.0, math.atan(4.0)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        (bad,) = mod.f_val(np.array([-1.0, 0.0]), P)
        (ref,) = mod.module.f_val(np.array([-1.0, 0.0]), P)
    assert np.isnan(bad[0]) and np.isinf(bad[1]) and bad[2] == 0.0
    np.testing.assert_array_equal(bad, ref)


@pytest.mark.parametrize("tyre", ["mc", "mctr"])
def test_the_single_state_rhs_and_jacobian_equal_the_batch(tyre):
    """One state (floats, 2x2 mass matrix in closed form for mc) against a batch column."""
    model = sl.trailing_wheel(tyre)
    rng = np.random.default_rng(2)
    X = model.equilibrium[:, None] + 0.05 * rng.standard_normal((len(model.states), 3))
    F, J = model.f_batch(X), model.jac_batch(X)
    for k in range(3):
        f = model.f(X[:, k])
        np.testing.assert_allclose(f, F[:, k], rtol=1e-12, atol=1e-12 * np.abs(F).max())
        np.testing.assert_allclose(
            model.jac(X[:, k]), J[k], rtol=1e-12, atol=1e-12 * np.abs(J).max()
        )


def test_a_single_run_and_a_batch_agree():
    """A batch of one takes the float route, a batch of four the numpy one: same motion."""
    model = sl.trailing_wheel("m")
    p = {"V": 40.0, "e": 0.1}
    x0 = np.zeros(len(model.states))
    x0[model.states.index("psi")] = np.radians(1.0)
    t = np.linspace(0, 1.0, 201)
    kw = {"params": p, "t_eval": t, "rtol": 1e-10, "atol": 1e-12, "method": "DOP853"}
    one = sl.simulate(model, 1.0, x0=x0[:, None], **kw)[0]
    four = sl.simulate(model, 1.0, x0=np.stack([x0] * 4, 1), **kw)
    assert np.abs(one["psi"]).max() > 0.5 * np.radians(1.0)  # a real motion, not a decayed one
    for run in four:
        np.testing.assert_allclose(one.x, run.x, rtol=0, atol=1e-8)


def test_the_float_rsqrt0_is_the_generated_one_on_floats():
    """The twin's _rsqrt0 (no numpy.ndim per call) against the generated helper."""
    from shimmylib.symbolic.pointwise import _rsqrt0_float

    mod = sl.trailing_wheel("mct")._mod.module
    for x in (4.0, 1e-300, 0.0, -0.0, -2.5, float("nan"), float("inf"), 5e-324):
        a, b = _rsqrt0_float(x), mod._rsqrt0(x)
        assert a == b or (a != a and b != b), x
