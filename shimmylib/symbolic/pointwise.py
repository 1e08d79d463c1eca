"""Generated model code evaluated at one point on Python floats.

The generated functions are written for numpy arrays, so that a batch of
states (a collocation mesh, a grid of parameters) costs one call. At a single
state, as in every step of a time simulation, each of their thousands of
operations is then a numpy scalar operation (about 1 µs for ``numpy.arctan``
of a scalar against 0.05 µs for ``math.atan``). :class:`PointwiseModule`
runs the same compiled code a second time in a namespace whose ``numpy``
holds the functions of :mod:`math`, and calls that twin whenever the state
and the parameters are single vectors.

The two are the same arithmetic: one code object, one order of operations.
Where they could differ, the scalar twin raises instead (``math.sqrt`` of a
negative number, a division by zero, a complex power, an overflow) and the
call is made again by the numpy code, whose nan, inf and warnings the callers
already handle.
"""

from __future__ import annotations

import math
from types import CodeType, ModuleType
from typing import Any

import numpy as np

__all__ = ["PointwiseModule", "pointwise"]

#: what a scalar evaluation may raise where numpy would return nan or inf
_SCALAR_FAILURES = (ArithmeticError, ValueError, TypeError)


def _shape(x) -> tuple:
    """numpy.shape without turning a list of floats into an array first."""
    return (len(x),) if type(x) is list else np.shape(x)


def _sign(x: float) -> float:
    """numpy.sign of a float: -1, 0, +1, nan for nan."""
    return x if x != x else float((x > 0) - (x < 0))


class _MathAsNumpy:
    """The names the generated code calls on ``numpy``, on Python floats.

    Anything else (``zeros``, ``where``, ``ndim``, ``asarray``:
    array construction and the batch branch of ``_rsqrt0``) is numpy's own.
    """

    abs = staticmethod(abs)
    arccos = staticmethod(math.acos)
    arctan = staticmethod(math.atan)
    cos = staticmethod(math.cos)
    sin = staticmethod(math.sin)
    sqrt = staticmethod(math.sqrt)
    tan = staticmethod(math.tan)
    sign = staticmethod(_sign)
    shape = staticmethod(_shape)
    pi = math.pi

    def __getattr__(self, name: str) -> Any:
        return getattr(np, name)


_MATH_AS_NUMPY = _MathAsNumpy()


def _rsqrt0_float(x: float) -> float:
    """The generated ``_rsqrt0`` on a float: its scalar branch, without ``numpy.ndim``."""
    return 1.0 / math.sqrt(x) if x > 0 else 0.0


def _scalar_twin(module: ModuleType, code: CodeType) -> ModuleType:
    twin = ModuleType(module.__name__ + "_pointwise")
    twin.__file__ = getattr(module, "__file__", None)
    exec(code, twin.__dict__)
    # globals are looked up at each call, so these replace the imported names
    twin.__dict__["numpy"] = _MATH_AS_NUMPY
    if "_rsqrt0" in twin.__dict__:  # thousands of calls per Jacobian of the turn-slip MF
        twin.__dict__["_rsqrt0"] = _rsqrt0_float
    return twin


def _ndim(a) -> int:
    return a.ndim if type(a) is np.ndarray else np.ndim(a)


def _dispatch(batched, scalar):
    def call(X, P, *args):
        # one state (or none) and one parameter vector: the float twin
        if (X is None or _ndim(X) == 1) and _ndim(P) == 1:
            try:
                return scalar(
                    None if X is None else X.tolist() if isinstance(X, np.ndarray) else X,
                    P.tolist() if isinstance(P, np.ndarray) else P,
                    *args,
                )
            except _SCALAR_FAILURES:
                pass  # numpy's nan/inf semantics, below
        return batched(X, P, *args)

    call.__name__ = batched.__name__
    call.__doc__ = batched.__doc__
    call.__wrapped__ = batched
    return call


# Which route is quicker, measured per function (benchmarks/bench_compiled.py, models
# m, mct and mctr): a call into C costs about 10 us of Python around it and the float
# twin about 0.2 us per statement, so at a single point functions shorter than
# SINGLE_POINT_C_FROM statements stay on the twin. Small batches go to C: numpy pays
# microseconds per operation there (a Hopf curve's 13-20 columns: 1.5 ms for the
# turn-slip Magic Formula's gradient). On large batches numpy's vectorised arctan and
# sin beat the C library's point by point: the Magic Formula (a library call per 3-6
# operations) stays on numpy there (C 0.7-1.1x at 640 points, 0.7x on a stability
# grid of 6916), and so do the equations of motion of model m (0.8-1.1x); the long
# arithmetic of those of mct and mctr (a call per 15-70 operations) goes to C (1.9-2.6x).
SINGLE_POINT_C_FROM = 80
LARGE_BATCH = 256  # points
LARGE_BATCH_C_CALLS_PER_OPERATION = 0.09  # at most, for C on a large batch


def c_on_large_batches(compiled) -> bool:
    """Is C the quicker route for ``compiled`` on a large batch (see above)?"""
    return compiled.calls <= LARGE_BATCH_C_CALLS_PER_OPERATION * compiled.operations


def is_large_batch(X) -> bool:
    """A batch of states (n, ...) of at least LARGE_BATCH points."""
    shape = np.shape(X)
    return len(shape) > 1 and math.prod(shape[1:]) >= LARGE_BATCH


def _compiled_first(compiled, fallback):
    """The C function where it is the quicker route (see above); the Python route
    otherwise, and for what C does not take (odd shapes)."""
    single_c = compiled.statements >= SINGLE_POINT_C_FROM
    large_c = c_on_large_batches(compiled)

    def call(X, P, *args):
        if X is None or _ndim(X) == 1:
            use_c = single_c if _ndim(P) == 1 else True
        else:
            use_c = large_c or not is_large_batch(X)
        if use_c and not args:
            try:
                return compiled(X, P)
            except (ValueError, TypeError):
                pass  # the Python route raises its own error, or copes
        return fallback(X, P, *args)

    call.__name__ = compiled.__name__
    call.__doc__ = fallback.__doc__
    call.__wrapped__ = fallback
    return call


class PointwiseModule:
    """A generated module whose functions take the fastest route available.

    With a C compiler the functions are compiled (:mod:`.compiled`) and serve
    single points and batches alike; otherwise a single point takes the float
    twin and a batch the numpy code. Attributes that are not generated
    functions (``NAME``, ``STATES``, ...) are the module's own. ``module`` is
    the numpy module itself, ``twin`` the same code on floats (called without
    the fallback to numpy), ``compiled`` the C functions (or None) and
    ``backend`` says whether they were compiled, or why not.
    """

    def __init__(self, module: ModuleType, code: CodeType):
        from .compiled import compiled_functions

        self.module = module
        self.twin = _scalar_twin(module, code)
        self.compiled = compiled_functions(module)
        self.backend = module.__dict__.get("__compiled_note__", "python")
        for name, fn in vars(module).items():
            if callable(fn) and getattr(fn, "__module__", None) == module.__name__:
                if not name.startswith("_"):
                    python = _dispatch(fn, getattr(self.twin, name))
                    c = (self.compiled or {}).get(name)
                    setattr(self, name, python if c is None else _compiled_first(c, python))

    def __getattr__(self, name: str) -> Any:
        return getattr(self.module, name)

    def __repr__(self) -> str:
        return f"<PointwiseModule of {self.module.__name__}>"


def pointwise(module: ModuleType) -> PointwiseModule:
    """The :class:`PointwiseModule` of a module made by :func:`.codegen.load_module` (cached)."""
    twin = module.__dict__.get("__pointwise__")
    if twin is None:
        twin = PointwiseModule(module, module.__dict__["__code_object__"])
        module.__dict__["__pointwise__"] = twin
    return twin
