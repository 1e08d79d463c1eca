"""One front for the forced periodic response: both methods, one problem, one result type."""

from __future__ import annotations

import numpy as np
import pytest

import shimmylib as sl
from shimmylib.energy import shimmy_energy
from shimmylib.periodic import PeriodicProblem, PeriodicSolution, solve_periodic
from shimmylib.tyres.linear_tyre_only import string_tyre_only

DEG = np.pi / 180
P50 = sl.load_parameters().replace(V=sl.units.from_kmh(50.0))


def test_both_methods_give_the_analytic_energy_of_a_linear_string_tyre():
    tyre = string_tyre_only("kluiters", P50)
    lam = 40 * P50["a"]
    xi = np.array([0.5, 2.0, 4.0])
    exact = np.asarray(shimmy_energy("kluiters", lam, DEG, 0.3, xi, P50)["W"])
    pb = PeriodicProblem(tyre, 2 * np.pi * P50["V"] / lam, DEG, 0.3, xi)
    for method, options in (("fourier", {}), ("radau", {"n_steps": 64})):
        sol = solve_periodic(pb, method, **options)
        assert isinstance(sol, PeriodicSolution) and sol.method == method
        assert sol.converged.all() and sol.x.shape[:2] == (3, len(tyre.states))
        assert sol.theta.shape == (sol.x.shape[2],)
        np.testing.assert_allclose(sol.W, exact, rtol=1e-6)
        sol.raise_failures()


def test_both_methods_agree_on_a_nonlinear_tyre():
    tyre = sl.tyre_only("mc", P50)
    xi = np.linspace(0, 2 * np.pi, 4, endpoint=False)
    pb = PeriodicProblem(tyre, 2 * np.pi * 5.0, DEG, 0.2, xi)
    f = solve_periodic(pb, "fourier")
    r = solve_periodic(pb, "radau", n_steps=128)
    assert f.converged.all() and r.converged.all()
    np.testing.assert_allclose(r.W, f.W, rtol=1e-5, atol=1e-9 * np.abs(f.W).max())


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"omega": 0.0}, "omega must be positive"),
        ({"A": -1.0}, "must not be negative"),
        ({"eta": [0.1, 0.2], "xi": [0.0, 1.0, 2.0]}, "do not broadcast"),
        ({"omega": np.nan}, "finite"),
    ],
)
def test_bad_problems_are_refused(kwargs, match):
    tyre = string_tyre_only("straight_tangent", P50)
    args = {"omega": 10.0, "A": DEG, "eta": 0.1, "xi": 0.0} | kwargs
    with pytest.raises(ValueError, match=match):
        PeriodicProblem(tyre, **args)


def test_an_unknown_method_is_refused():
    pb = PeriodicProblem(string_tyre_only("straight_tangent", P50), 10.0, DEG, 0.1, 0.0)
    with pytest.raises(ValueError, match="fourier, radau"):
        solve_periodic(pb, "euler")
