"""The same sympy computation takes the same path in every process.

sympy's multivariate factorisation (Wang's algorithm) draws its evaluation
points from a random generator seeded afresh in each process, so the work a
``factor`` call does, and its time, change from one run to the next. Twice a
CI run spent minutes in a derivation that takes seconds here (a notebook cell
in ``hurwitz_conditions``, a test of the analytic Hopf trails); the cause is
not proven, and the random points are one candidate. The symbolic derivations
of the stability conditions run with that generator seeded to a fixed value,
so every run takes one path, and the caller's generator state is put back.
"""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Callable, Iterator
from typing import ParamSpec, TypeVar

__all__ = ["SEED", "fixed_sympy_random", "reproducible"]

#: the seed of sympy's generator inside :func:`fixed_sympy_random`
SEED = 20160101

P = ParamSpec("P")
R = TypeVar("R")


@contextlib.contextmanager
def fixed_sympy_random(seed: int = SEED) -> Iterator[None]:
    """sympy's random generator seeded to ``seed`` inside; its state restored after."""
    from sympy.core.random import rng  # the generator polys' randint is bound to

    state = rng.getstate()
    rng.seed(seed)
    try:
        yield
    finally:
        rng.setstate(state)


def reproducible(fn: Callable[P, R]) -> Callable[P, R]:
    """Decorator: run ``fn`` inside :func:`fixed_sympy_random`."""

    @functools.wraps(fn)
    def wrapped(*args: P.args, **kwargs: P.kwargs) -> R:
        with fixed_sympy_random():
            return fn(*args, **kwargs)

    return wrapped
