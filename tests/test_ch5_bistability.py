"""Chapter 5: subcritical Hopf points, folds of cycles, and simulation against continuation."""

import numpy as np
import pytest

from shimmylib.thesis import chapter5 as sb
from shimmylib.units import from_kmh


def _nontrivial_nearest_one(mu: np.ndarray) -> complex:
    mu = np.asarray(mu)
    k = int(np.argmin(np.abs(mu - 1.0)))  # the trivial multiplier
    rest = np.delete(mu, k)
    return rest[int(np.argmin(np.abs(rest - 1.0)))]


@pytest.fixture(scope="module")
def fig514():
    model = sb.shimmy_model("m", zeta_s=0.02, F_z=2000.0, e=0.2)
    hs = sb.hopf_points(model, "e", (-0.1, 0.7))
    br = sb.limit_cycle_branch(model, hs[0], "e", (-0.1, 0.7), ds_max=0.05)
    return hs, br


def test_fig514_subcritical_hopf_in_the_thesis_window(fig514):
    hs, br = fig514
    h = hs[0]
    assert 0.196 < h.params["e"] < 0.199  # Fig. 5.14 axis: e = 196-199 mm
    assert h.data["l1"] > 0  # subcritical
    lpc = [s for s in br.special if s.kind == "LPC"]
    assert lpc, br.summary()
    assert 0.196 < lpc[0].params["e"] < h.params["e"]


def test_fig514_lpc_is_a_fold_with_a_multiplier_through_one(fig514):
    _, br = fig514
    s = [s for s in br.special if s.kind == "LPC"][0]
    i = s.index
    e = br.points["e"].to_numpy()
    # a fold: the branch turns in e at the LPC (neighbours on the same side)
    assert (e[i - 2] - e[i]) * (e[i + 2] - e[i]) > 0
    assert e[i] == pytest.approx(
        e[i - 3 : i + 4].min() if e[i - 2] > e[i] else e[i - 3 : i + 4].max(), abs=1e-9
    )
    # stability changes across it, and a non-trivial multiplier passes through +1
    st = br.points["stable"].to_numpy()
    assert st[i - 2] != st[i + 2]
    before = _nontrivial_nearest_one(br.eigenvalues[i - 2])
    after = _nontrivial_nearest_one(br.eigenvalues[i + 2])
    assert abs(before.imag) < 1e-8 and abs(after.imag) < 1e-8
    assert (before.real - 1.0) * (after.real - 1.0) < 0
    at = _nontrivial_nearest_one(s.data["multipliers"])
    assert abs(at - 1.0) < 1e-4


def test_fig513_bistable_at_the_thesis_trail():
    """mct at 5 kN: e = 0.1855 m lies between the fold and the subcritical Hopf point,
    and the unstable cycle there separates the thesis's initial angles 2.2 and 5.6 deg."""
    model = sb.shimmy_model("mct", zeta_s=0.02, F_z=5000.0, e=0.2)
    hs = sb.hopf_points(model, "e", (-0.1, 0.7))
    assert hs[0].data["l1"] > 0
    br = sb.limit_cycle_branch(model, hs[0], "e", (-0.1, 0.7), user_points={"e": [0.1855]})
    lpc = [s for s in br.special if s.kind == "LPC"]
    assert lpc and lpc[0].params["e"] < 0.1855 < hs[0].params["e"]
    tab = sb.cycle_table(br)
    at = tab[np.isclose(tab["e"], 0.1855, atol=1e-9)]
    sep = at.loc[~at["stable"], "psi_deg"]
    assert len(sep) == 1 and 2.2 < sep.iloc[0] < 5.6


def test_fig512_simulated_amplitude_matches_continuation():
    """mct at e = 0.41 m, V = 200 km/h: the stable cycle of the continuation is the
    attractor of the simulation (started on the continued orbit's phase, perturbed)."""
    model = sb.shimmy_model("mct", zeta_s=0.02, e=0.41, V=from_kmh(200.0))
    hs = sb.hopf_points(model, "e", (-0.1, 0.7))
    br = sb.limit_cycle_branch(model, hs[-1], "e", (0.41, 0.7))
    tab = sb.cycle_table(br)
    assert tab["e"].iloc[-1] == pytest.approx(0.41, abs=1e-12)
    assert bool(tab["stable"].iloc[-1])
    amp_cont = tab["psi_deg"].iloc[-1]
    # start 20 % below the cycle's amplitude: the run must grow back onto it
    run = sb.free_response(model, 0.8 * amp_cont, 4.0, method="CVODE")
    tail = run.t > 3.5
    amp_sim = np.degrees(np.abs(run["psi"][tail]).max())
    assert amp_sim == pytest.approx(amp_cont, rel=2e-3)
    f_sim = 1.0 / np.mean(np.diff(sb.positive_peaks(run.t[tail], run["psi"][tail])[0]))
    assert f_sim == pytest.approx(tab["frequency_hz"].iloc[-1], rel=2e-3)
