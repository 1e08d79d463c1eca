"""The generated model code compiled to C (shimmylib.symbolic.compiled)."""

from types import ModuleType

import numpy as np
import pytest

import shimmylib as sl
from shimmylib.symbolic import compiled
from shimmylib.symbolic.pointwise import PointwiseModule

needs_cc = pytest.mark.skipif(compiled._compiler() is None, reason="no C compiler on this machine")


def _arguments(model, rng):
    """A state, and the inputs of every generated function at it."""
    mod, P = model._mod, model.param_vector()
    X = model.equilibrium + 0.05 * rng.standard_normal(len(model.states))
    S = mod.module.slips_val(X, P)[0]
    T = mod.module.mf_val(S, P)[0]
    XT = np.concatenate([X, T])
    return P, {
        "slips_val": X, "slips_jac": X, "mf_val": S, "mf_grad": S, "mf_grad_s": S,
        "dyn_val": XT, "dyn_jac": XT, "dyn_jac_x": XT, "struct_val": None,
    }  # fmt: skip


@needs_cc
@pytest.mark.parametrize(("tyre", "lateral"), [("m", False), ("mct", True), ("mctr", False)])
def test_c_equals_the_float_twin_bit_for_bit_and_the_numpy_batch(tyre, lateral):
    """Same operations in the same order on the same C library: identical doubles at a
    point; a batch (one parameter vector, or one per point) agrees with numpy's code."""
    model = sl.trailing_wheel(tyre, lateral=lateral)
    mod = model._mod
    assert mod.compiled is not None, mod.backend
    rng = np.random.default_rng(7)
    for _ in range(3):
        P, calls = _arguments(model, rng)
        for name, arg in calls.items():
            if name not in mod.compiled:
                continue
            c = mod.compiled[name](arg, P)
            twin = getattr(mod.twin, name)(None if arg is None else arg.tolist(), P.tolist())
            for a, b in zip(c, twin, strict=True):
                assert a.shape == np.shape(b), name
                np.testing.assert_array_equal(a, b, err_msg=name)
            if arg is None:
                continue
            Xb = np.stack([arg, 1.01 * arg, 0.99 * arg], axis=1)
            Pb = np.stack([P, P, 1.001 * P], axis=1)
            for Pk in (P, Pb):
                got = mod.compiled[name](Xb, Pk)
                ref = getattr(mod.module, name)(Xb, Pk)
                for a, b in zip(got, ref, strict=True):
                    assert a.shape == b.shape, name
                    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * (1 + np.abs(b).max()))


@needs_cc
def test_the_model_calls_take_the_c_route_and_keep_their_shapes():
    model = sl.trailing_wheel("mct")
    assert model._mod.backend.startswith("compiled"), model._mod.backend
    x = model.equilibrium + 1e-3
    J = model.jac(x)
    assert J.shape == (model.n, model.n)
    X = np.stack([x, 2 * x], axis=1)
    Jb = model.jac_batch(X)
    np.testing.assert_allclose(Jb[0], J, rtol=1e-13, atol=1e-13 * np.abs(J).max())
    # a batch with two batch dimensions comes back with both
    X3 = np.repeat(X[:, :, None], 4, axis=2)
    f3 = model._mod.slips_val(X3, model.param_vector())[0]
    assert f3.shape[1:] == (2, 4)


SOURCE = (
    "import math\nimport numpy\n\n\n"
    "def f_val(X, P):\n"
    "    a = X[0]\n"
    "    b = P[0]\n"
    "    _shape = numpy.shape(X)[1:]\n"
    "    _out_Y = numpy.zeros((4,) + _shape)\n"
    "    _out_Y[0] = numpy.sqrt(a)\n"
    "    _out_Y[1] = b/a\n"
    "    _out_Y[2] = numpy.sign(a - 1)*numpy.arctan(a)**2\n"
    "    _out_Y[3] = -a**(-1.0) + 2*b/3\n"
    "    return _out_Y,\n"
)


def _module_in(folder, source=SOURCE):
    """A module as the code cache makes it: its file in ``folder``, the text that ran."""
    path = folder / "demo_gen.py"
    path.write_text(source)
    mod = ModuleType("demo_gen")
    mod.__file__ = str(path)
    code = compile(source, str(path), "exec")
    exec(code, mod.__dict__)
    mod.__dict__.update(__source__=source, __code_object__=code)
    return mod


@needs_cc
def test_where_python_floats_raise_c_gives_numpys_nan_and_inf(tmp_path):
    mod = _module_in(tmp_path)
    f = compiled.compiled_functions(mod)["f_val"]
    X = np.array([[4.0, -1.0, 0.0, np.nan, 0.3]])
    with np.errstate(all="ignore"):
        ref = mod.f_val(X, np.array([2.0]))[0]
    got = f(X, np.array([2.0]))[0]
    np.testing.assert_array_equal(got, ref)  # nan, inf and -inf where numpy has them
    assert np.isnan(got[0, 1]) and np.isinf(got[1, 2])


def test_code_outside_the_subset_is_refused_by_name():
    source = (
        "import numpy\n\n\ndef g_val(X, P):\n    _shape = numpy.shape(X)[1:]\n"
        "    _out_Y = numpy.zeros((1,) + _shape)\n    _out_Y[0] = numpy.exp(X[0])\n"
        "    return _out_Y,\n"
    )
    with pytest.raises(compiled.Unsupported, match=r"g_val: call numpy\.exp"):
        compiled.translate(source)


@needs_cc
def test_bad_shapes_are_refused_and_the_model_falls_back():
    model = sl.trailing_wheel("m")
    P = model.param_vector()
    f = model._mod.compiled["dyn_jac"]
    with pytest.raises(ValueError, match="reads"):
        f(np.zeros((1, 3)), P)  # too short: C would read past the end
    with pytest.raises(ValueError, match="X is None"):
        f(None, P)
    # through the model's dispatch the numpy code gets the call, and raises its own error
    with pytest.raises(IndexError):
        model._mod.dyn_jac(np.zeros((1, 3)), P)


@needs_cc
def test_the_library_is_built_once_and_switched_off_by_the_environment(tmp_path, monkeypatch):
    mod = _module_in(tmp_path)
    assert compiled.compiled_functions(mod) is not None
    libs = sorted(tmp_path.glob("demo_gen.*.so"))
    assert len(libs) == 1, libs
    stamp = libs[0].stat().st_mtime_ns
    assert compiled.compiled_functions(mod) is not None
    assert sorted(tmp_path.glob("demo_gen.*.so")) == libs
    assert libs[0].stat().st_mtime_ns == stamp  # loaded, not built again
    assert mod.__compiled_note__ == f"compiled: {libs[0].name}"
    monkeypatch.setenv("SHIMMYLIB_COMPILE", "0")
    assert compiled.compiled_functions(mod) is None
    assert mod.__compiled_note__ == "SHIMMYLIB_COMPILE=0"


def test_without_a_compiler_the_python_routes_serve(tmp_path, monkeypatch):
    monkeypatch.setattr(compiled, "_compiler", lambda: None)
    mod = _module_in(tmp_path)
    assert compiled.compiled_functions(mod) is None
    assert mod.__compiled_note__ == "no C compiler"
    pw = PointwiseModule(mod, mod.__code_object__)
    assert pw.compiled is None and pw.backend == "no C compiler"
    np.testing.assert_array_equal(pw.f_val(np.array([4.0]), np.array([2.0]))[0][:2], [2.0, 0.5])


@needs_cc
def test_every_route_the_model_picks_gives_the_numpy_result():
    """Single points, small batches (C) and large ones (numpy for the Magic Formula,
    C for the equations of motion) through the model's dispatch agree with numpy."""
    model = sl.trailing_wheel("mct", lateral=True)
    mod = model._mod
    rng = np.random.default_rng(3)
    P, calls = _arguments(model, rng)
    for name in ("mf_grad_s", "dyn_jac_x", "slips_jac"):
        arg = calls[name]
        for m in (0, 13, 300):
            X = arg if m == 0 else arg[:, None] * (1 + 0.01 * rng.standard_normal((1, m)))
            for a, b in zip(getattr(mod, name)(X, P), getattr(mod.module, name)(X, P), strict=True):
                np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * (1 + np.abs(b).max()))
