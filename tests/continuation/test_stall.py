"""Branches that stall: told apart from folds, refined, and reported."""

import warnings

import numpy as np
import pytest

import shimmylib as sl
from shimmylib.continuation._engine import STALL_WINDOW, Problem, Rec, stalled


class _Coords(Problem):
    def stall_coords(self, rec):
        return rec.y


def _recs(coords):
    return [Rec(np.array(c, dtype=float), np.zeros(len(c)), {}) for c in coords]


def test_to_and_fro_is_a_stall_a_fold_and_a_vertical_family_are_not():
    n = STALL_WINDOW
    zigzag = [(0.17 + 0.002 * (-1) ** i, 0.18 + 1e-4 * (-1) ** i) for i in range(n)]
    fold = [(1.0 - (i / n - 0.5) ** 2, i / n) for i in range(n)]  # the parameter turns once
    vertical = [(0.3 + 1e-16 * (-1) ** i, 0.01 * i) for i in range(n)]  # only the state moves
    assert stalled(_Coords(), _recs(zigzag))
    assert not stalled(_Coords(), _recs(fold))
    assert not stalled(_Coords(), _recs(vertical))
    assert not stalled(_Coords(), _recs(zigzag[:-2]))  # too few points to tell
    assert not stalled(Problem(), _recs(zigzag))  # a problem without coordinates: off


@pytest.fixture(scope="module")
def mc_5kN():
    from shimmylib.thesis import chapter5 as sb

    # Hopf points at e = 0.0566 and 0.4418 m; on the default mesh of 40 intervals
    # the branch used to run to and fro near e = 0.17 m until max_points
    return sb.shimmy_model("mc", zeta_s=0.02, F_z=5000.0, e=0.0)


def test_the_mc_5kN_branch_completes_with_default_settings(mc_5kN):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no IncompleteBranchWarning
        (br,) = sl.limit_cycles(mc_5kN, "e", (-0.1, 0.7))
    assert br.complete, br.stop_reason
    assert br.points["e"].iloc[0] == pytest.approx(0.0566278, abs=1e-6)
    assert [round(end["e"], 5) for end in br.hopf_ends] == [0.44181]
    # it got there by refining the mesh where it stalled, and says so
    assert len(br.notes) == 1 and br.notes[0].startswith("mesh refined from 40 to 80 intervals")
    assert "note: mesh refined" in br.summary()
    e = br.points["e"].to_numpy()
    # one sweep from the lower Hopf point to the upper, but for a point or two of the
    # stretch run to and fro on the coarse mesh before it was refined
    assert np.sum(np.diff(e) <= 0) <= 2
    assert len(br.points) < 300
