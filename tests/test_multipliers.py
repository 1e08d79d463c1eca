"""shimmylib.analysis.multipliers: the nearest approach of Floquet multipliers to the unit circle.

Checked on branches whose multipliers are known in closed form: a Hopf normal
form in (x, y) with decoupled linear modes, where the cycle r^2 = mu has period
2 pi and the non-trivial multipliers exp(-4 pi mu) (radial), exp(2 pi (-a +- i b))
(a rotating mode) and exp(-2 pi c) (a real mode); the same with a rotating mode
that grows with mu (a Neimark-Sacker point at mu = s0); Rossler's period
doubling; and branches made by hand.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from shimmylib import continuation as cont
from shimmylib.analysis.multipliers import (
    CROSSINGS,
    closest_approach,
    crossing_kind,
    hopf_limit_multipliers,
    multipliers_on_mesh,
    nontrivial_multipliers,
)

A, B, C = 0.05, 0.3, 0.1  # rotating mode -a +- i b, real mode -c
S0 = 0.2  # the rotating mode of the second system grows as mu - S0


def _system(rotating_growth: bool) -> cont.ODE:
    def f(x, p):
        mu = p["mu"]
        r2 = x[0] ** 2 + x[1] ** 2
        s = (mu - S0) if rotating_growth else -A
        return np.array(
            [
                mu * x[0] - x[1] - x[0] * r2,
                x[0] + mu * x[1] - x[1] * r2,
                s * x[2] - B * x[3],
                B * x[2] + s * x[3],
                -C * x[4],
            ]
        )

    return cont.ODE(f, {"mu": -0.2}, states=["x", "y", "u", "v", "w"])


def _hopf_point(rotating_growth: bool) -> cont.SpecialPoint:
    sys = _system(rotating_growth)
    eq = cont.equilibria(sys, np.zeros(5), "mu", (-0.2, 0.5))
    h = min(eq.of_kind("H"), key=lambda s: abs(s.params["mu"]))
    assert abs(h.params["mu"]) < 1e-8
    return h


def _hopf_branch(rotating_growth: bool) -> cont.Branch:
    h = _hopf_point(rotating_growth)
    return cont.cycles(h.system, h, "mu", (-0.2, 0.5), ntst=20, max_points=80)


@pytest.fixture(scope="module")
def decaying():
    return _hopf_branch(False)


def test_multipliers_of_the_normal_form_are_the_analytic_ones(decaying):
    br = decaying
    mu = br.points["mu"].to_numpy()
    assert mu[-1] == pytest.approx(0.5)
    for m, mu_i in zip(nontrivial_multipliers(br), mu, strict=True):
        exact = np.array(
            [np.exp(-4 * np.pi * mu_i), *np.exp(2 * np.pi * (-A + np.array([1j, -1j]) * B)),
             np.exp(-2 * np.pi * C)]
        )  # fmt: skip
        assert m.size == 4
        # each exact multiplier is matched by a computed one
        assert np.abs(m[:, None] - exact[None, :]).min(axis=0).max() < 1e-6


def test_closest_approach_per_kind_on_the_normal_form(decaying):
    br = decaying
    a = closest_approach(br)
    mu = br.points["mu"].to_numpy()
    assert a.rows == len(br) and not a.found and a.special == []
    assert set(a.by_kind) == {"fold", "NS"}
    # real positive: the radial multiplier near the Hopf point (row 0, zero amplitude)
    fold = a.by_kind["fold"]
    assert fold.row == int(np.argmin(mu))
    assert fold.distance == pytest.approx(
        min(1 - np.exp(-4 * np.pi * mu.min()), 1 - np.exp(-2 * np.pi * C)), abs=1e-6
    )
    # the rotating mode: constant modulus and angle 2 pi b along the branch
    ns = a.by_kind["NS"]
    assert ns.modulus == pytest.approx(np.exp(-2 * np.pi * A), abs=1e-6)
    assert ns.distance == pytest.approx(1 - np.exp(-2 * np.pi * A), abs=1e-6)
    assert ns.angle == pytest.approx(2 * np.pi * B, abs=1e-6)
    assert ns.multiplier.imag > 0
    assert ns.period == pytest.approx(2 * np.pi, abs=1e-8)
    assert ns.second_frequency == pytest.approx(B / (2 * np.pi), abs=1e-6)
    assert ns.params == {"mu": pytest.approx(mu[ns.row])}
    assert a.closest is fold
    assert a.distance("PD") == np.inf
    with pytest.raises(ValueError, match="kind must be one of"):
        a.distance("LPC")


def test_rows_leave_out_the_cycles_next_to_the_hopf_point(decaying):
    br = decaying
    mu = br.points["mu"].to_numpy()
    keep = mu > 0.3
    a = closest_approach(br, rows=keep)
    assert a.rows == int(keep.sum())
    # the radial multiplier is now at most exp(-4 pi 0.3): the real mode is the nearest
    assert a.by_kind["fold"].distance == pytest.approx(1 - np.exp(-2 * np.pi * C), abs=1e-6)
    assert mu[a.by_kind["fold"].row] > 0.3
    assert closest_approach(br, rows=[0]).by_kind["fold"].row == 0


def test_a_neimark_sacker_point_is_listed_with_its_multiplier():
    br = _hopf_branch(True)
    a = closest_approach(br)
    assert a.found
    (ns,) = a.special
    assert ns.kind == "NS"
    assert ns.params["mu"] == pytest.approx(S0, abs=1e-6)
    assert abs(ns.data["theta"]) == pytest.approx(2 * np.pi * B, abs=1e-6)
    # the nearest NS approach is at (or next to) the detected point, at distance ~ 0
    assert a.by_kind["NS"].distance < 1e-6
    assert a.by_kind["NS"].row == ns.index
    assert a.by_kind["NS"].angle == pytest.approx(2 * np.pi * B, abs=1e-6)


def test_period_doubling_of_rossler():
    def f(x, p):
        return np.array([-x[1] - x[2], x[0] + p["a"] * x[1], p["b"] + x[2] * (x[0] - p["c"])])

    sys = cont.ODE(f, {"a": 0.05, "b": 2.0, "c": 4.0}, states=["x", "y", "z"])
    x = (4.0 - np.sqrt(16.0 - 4 * 0.05 * 2.0)) / 2
    eq = cont.equilibria(sys, [x, -x / 0.05, x / 0.05], "a", (0.05, 0.4))
    br = cont.cycles(sys, eq.of_kind("H")[0], "a", (0.05, 0.4))
    a = closest_approach(br)
    (pd_,) = a.special
    assert pd_.kind == "PD"
    assert a.by_kind["PD"].row == pd_.index
    assert a.by_kind["PD"].distance < 1e-8
    assert a.by_kind["PD"].multiplier.real == pytest.approx(-1.0, abs=1e-8)
    assert a.by_kind["PD"].params["a"] == pytest.approx(pd_.params["a"])


def _hand_branch(mults, special=()):
    pts = pd.DataFrame({"e": np.linspace(0.0, 0.1, len(mults)), "period": 0.07})
    return cont.Branch("cycles", ("e",), pts, list(special), "done", [np.asarray(m) for m in mults])


def test_made_by_hand_kinds_and_conjugates():
    th = 2.0
    mults = [
        [1.0, 0.2, 0.9 * np.exp(1j * th), 0.9 * np.exp(-1j * th), -0.5],
        [1.0, 0.3, 0.95 * np.exp(1j * th), 0.95 * np.exp(-1j * th), -0.7],
        [1.0, 0.4, 0.8 * np.exp(1j * th), 0.8 * np.exp(-1j * th), -1.02],
    ]
    pd_point = cont.SpecialPoint("PD", {"e": 0.1}, np.zeros(2), {}, 2)
    lpc = cont.SpecialPoint("LPC", {"e": 0.05}, np.zeros(2), {}, 1)
    a = closest_approach(_hand_branch(mults, [lpc, pd_point]))
    assert a.special == [pd_point] and a.found
    assert a.by_kind["NS"].row == 1 and a.by_kind["NS"].modulus == pytest.approx(0.95)
    assert a.by_kind["NS"].angle == pytest.approx(th)
    assert a.by_kind["PD"].row == 2 and a.by_kind["PD"].distance == pytest.approx(0.02)
    assert a.by_kind["PD"].modulus == pytest.approx(1.02)
    assert a.by_kind["fold"].row == 2 and a.by_kind["fold"].distance == pytest.approx(0.6)
    assert a.closest.kind == "PD"
    assert a.by_kind["PD"].params == {"e": pytest.approx(0.1)}
    assert list(a.by_kind) == sorted(a.by_kind)


def test_a_pair_split_by_rounding_at_plus_one_is_a_fold():
    # the trivial multiplier and its partner near a Hopf point: 1 +- i 1e-7
    mults = [[1 + 1e-7j, 1 - 1e-7j, 0.5]]
    a = closest_approach(_hand_branch(mults))
    assert set(a.by_kind) == {"fold"}
    assert a.by_kind["fold"].multiplier.imag >= 0
    assert a.by_kind["fold"].distance < 1e-12


def test_crossing_kind():
    assert crossing_kind(1.1) == "fold"
    assert crossing_kind(-0.3) == "PD"
    assert crossing_kind(-1 + 1e-5j) == "PD"
    assert crossing_kind(np.exp(0.5j)) == "NS"
    assert crossing_kind(np.exp(0.5j), angle_tol=0.6) == "fold"
    assert set(CROSSINGS) == {"fold", "PD", "NS"}


def test_bad_branches():
    eq = cont.Branch("equilibria", ("e",), pd.DataFrame({"e": [0.0]}), [], "done", [np.ones(2)])
    with pytest.raises(ValueError, match="cycle branch"):
        closest_approach(eq)
    br = _hand_branch([[1.0, 0.5]])
    br.eigenvalues = []
    with pytest.raises(ValueError, match="sets of multipliers"):
        closest_approach(br)
    empty = closest_approach(_hand_branch([[1.0]]))
    assert empty.closest is None and empty.by_kind == {}


def test_hopf_limit_is_exp_lambda_t_and_the_branch_starts_there(decaying):
    h = _hopf_point(False)
    lim = hopf_limit_multipliers(h)
    exact = np.array([1.0, np.exp(2 * np.pi * (-A + 1j * B)), np.exp(2 * np.pi * (-A - 1j * B)),
                      np.exp(-2 * np.pi * C)])  # fmt: skip
    assert lim.size == 4
    assert np.abs(lim[:, None] - exact[None, :]).min(axis=0).max() < 1e-10
    assert np.all(np.diff(np.abs(lim)) <= 1e-12)  # largest modulus first
    row0 = nontrivial_multipliers(decaying)[0]
    assert np.abs(row0[:, None] - lim[None, :]).min(axis=0).max() < 1e-6
    with pytest.raises(ValueError, match="Hopf point"):
        hopf_limit_multipliers(cont.SpecialPoint("LP", {"mu": 0.0}, np.zeros(5)))


def test_multipliers_on_another_mesh(decaying):
    br = decaying
    row = len(br) // 2
    mu = br.points["mu"].iloc[row]
    exact = np.array([np.exp(-4 * np.pi * mu), *np.exp(2 * np.pi * (-A + np.array([1j, -1j]) * B)),
                      np.exp(-2 * np.pi * C)])  # fmt: skip
    for kw in ({"ntst": 40}, {"ntst": 10, "adapt": 0}):
        m = multipliers_on_mesh(br, row, **kw)
        assert m.size == 4
        assert np.all(np.diff(np.abs(m)) <= 1e-12)
        assert np.abs(m[:, None] - exact[None, :]).min(axis=0).max() < 1e-6
    hand = _hand_branch([[1.0, 0.5]])
    with pytest.raises(ValueError, match="no system"):
        multipliers_on_mesh(hand, 0, ntst=10)


# ------------------------------------------------ the page's thesis-layer helpers


def test_page_helpers_on_the_normal_form(decaying):
    from shimmylib.thesis import cycle_bifurcations as cb

    br = decaying
    row = len(br) // 2
    # x, y -> -x, -y half a period later; u, v, w are zero on the cycle
    assert cb.half_period_symmetry(br, row) < 1e-8
    exact, computed = cb.hopf_limit_check(br, _hopf_point(False))
    assert exact == pytest.approx(np.exp(-2 * np.pi * A), abs=1e-10)
    assert computed == pytest.approx(exact, abs=1e-6)
    coarse, fine = cb.mesh_check(br, row, factor=2)
    assert abs(coarse) == pytest.approx(np.exp(-2 * np.pi * A), abs=1e-6)
    assert abs(fine) == pytest.approx(abs(coarse), abs=1e-6) and coarse.imag > 0
    real, _ = cb.mesh_check(br, row, kind="fold")
    mu = br.points["mu"].iloc[row]
    assert abs(real) == pytest.approx(max(np.exp(-4 * np.pi * mu), np.exp(-2 * np.pi * C)))


def test_unstable_pairs_counts_the_shimmy_mode():
    from shimmylib.thesis import cycle_bifurcations as cb

    e = np.array([0.0, 0.1, 0.6])
    n = cb.unstable_pairs("mct", e, [150 / 3.6], [20e3, 60e3])
    assert n.shape == (1, 2, 3)
    # Fig. 6.17's point (e = 0.1 m, 20 kNm/rad) is unstable in one mode; stiff yaw is stable
    assert n[0, 0, 1] == 1 and n[0, 1].max() == 0
