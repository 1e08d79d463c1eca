"""sympy's random generator is fixed inside the symbolic derivations, and given back."""

from __future__ import annotations

import random

import pytest
import sympy as sp
from sympy.core import random as srandom

from shimmylib.symbolic.hurwitz import lienard_chipart
from shimmylib.symbolic.reproducible import SEED, fixed_sympy_random


@pytest.fixture(autouse=True)
def _keep_sympy_random():
    """These tests seed sympy's generator; the other tests of the worker get it back."""
    state = srandom.rng.getstate()
    yield
    srandom.rng.setstate(state)


def test_the_callers_generator_state_is_given_back():
    srandom.seed(7)
    before = srandom.rng.getstate()
    with fixed_sympy_random():
        srandom.rng.random()
    assert srandom.rng.getstate() == before


def test_inside_the_draws_are_the_same_whatever_the_caller_seeded():
    draws = []
    for outer in (1, 2):
        srandom.seed(outer)
        with fixed_sympy_random():
            draws.append([srandom.rng.randint(-100, 100) for _ in range(5)])
    fixed = random.Random(SEED)
    assert draws[0] == draws[1] == [fixed.randint(-100, 100) for _ in range(5)]


def test_the_factorisations_of_lienard_chipart_draw_from_the_fixed_generator(monkeypatch):
    seen = []
    factor = sp.factor

    def spy(*args, **kwargs):
        seen.append(srandom.rng.getstate())
        return factor(*args, **kwargs)

    monkeypatch.setattr(sp, "factor", spy)
    a, b, c = sp.symbols("a b c", positive=True)
    srandom.seed(3)
    conds = lienard_chipart([1, a + b, a * b + c, a * c])
    assert seen and seen[0] == random.Random(SEED).getstate()
    # and the conditions themselves: a cubic s^3 + a1 s^2 + a2 s + a3 needs a1 a2 > a3
    assert sp.expand(conds["Delta_2"] - ((a + b) * (a * b + c) - a * c)) == 0
