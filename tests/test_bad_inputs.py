"""Bad input across the public API: a clear error naming the value, never a result.

Each case is a call that must fail, the exception type it must raise and a
pattern the message must contain (the offending name or value and the
reason, in the user's terms). No case may return.
"""

from __future__ import annotations

import numpy as np
import pytest

import shimmylib as sl
from shimmylib import continuation as cont
from shimmylib.analysis.bifurcation import stability_grid
from shimmylib.energy import periodic_response, shimmy_energy, zero_energy_boundary
from shimmylib.models import ModelError
from shimmylib.periodic import PeriodicProblem, solve_periodic
from shimmylib.symbolic.damping import StructureError

P = sl.load_parameters()
NAN = float("nan")
CE = cont.ContinuationError
PE = sl.ParameterError
UPE = sl.UnknownParameterError


@pytest.fixture(scope="module")
def m():
    return sl.trailing_wheel("m")


@pytest.fixture(scope="module")
def to():
    return sl.tyre_only("m")


def _ode(**kw):
    def f(x, q):
        return np.array([q["mu"] * x[0] - x[1], x[0] + q["mu"] * x[1]])

    return cont.ODE(f, {"mu": -0.5}, states=["x", "y"], **kw)


ODE = _ode()

# (id, call, exception, pattern); a call receives the fixtures (m, to)
CASES = [
    # --- parameter sets
    ("replace unknown", lambda m, to: P.replace(k_pzi=1.0), UPE, "k_pzi.*k_psi"),
    ("replace nan", lambda m, to: P.replace(m_w=NAN), PE, "m_w = nan.*finite"),
    ("replace inf", lambda m, to: P.replace(I_wz=np.inf), PE, "I_wz = inf"),
    ("replace text", lambda m, to: P.replace(m_w="heavy"), PE, "m_w = 'heavy' is not a number"),
    ("replace none", lambda m, to: P.replace(k_psi=None), PE, "k_psi = None"),
    ("replace negative mass", lambda m, to: P.replace(m_s=-1.0), PE, "m_s = -1.*mass"),
    ("replace zero inertia", lambda m, to: P.replace(I_sz=0.0), PE, "I_sz = 0.*inertia"),
    ("replace negative stiffness", lambda m, to: P.replace(k_psi=-5.0), PE, "k_psi = -5"),
    ("replace negative damping", lambda m, to: P.replace(d_psi=-1.0), PE, "d_psi = -1.*damping"),
    ("replace zeta 1", lambda m, to: P.replace(zeta_s=1.0), PE, "zeta_s = 1.*damping ratio"),
    ("replace zeta negative", lambda m, to: P.replace(zeta_s=-0.1), PE, "zeta_s = -0.1"),
    ("replace V zero", lambda m, to: P.replace(V=0.0), PE, "V = 0.*forward velocity"),
    ("replace F_z negative", lambda m, to: P.replace(F_z=-10.0), PE, "F_z = -10.*vertical force"),
    ("replace length zero", lambda m, to: P.replace(sigma_mf=0.0), PE, "sigma_mf = 0"),
    ("replace patch heavier", lambda m, to: P.replace(m_c=20.0), PE, "m_w - m_c"),
    ("getitem unknown", lambda m, to: P["k_pzi"], UPE, "k_pzi.*k_psi"),
    ("unit unknown", lambda m, to: P.unit("massw"), UPE, "massw"),
    ("with_tyre dict", lambda m, to: P.with_tyre({"pKy1": 1.0}), PE, "ParameterSet.*dict"),
    ("with_tyre whole set", lambda m, to: P.with_tyre(P), PE, "property-file entries only"),
    (
        "load folder",
        lambda m, to: sl.load_parameters("/nonexistent"),
        FileNotFoundError,
        "/nonexistent",
    ),
    (
        "read_tir missing",
        lambda m, to: sl.read_tir("/nonexistent.tir"),
        FileNotFoundError,
        "nonexistent.tir",
    ),
    # --- Magic Formula
    ("mf F_z zero", lambda m, to: sl.magic_formula(0.01, 0.0), ValueError, "F_z must be positive"),
    ("mf F_z negative", lambda m, to: sl.magic_formula(0.01, -100.0), ValueError, "F_z"),
    ("mf F_z array", lambda m, to: sl.magic_formula(0.01, [4000.0, 0.0]), ValueError, "F_z"),
    ("mf alpha nan", lambda m, to: sl.magic_formula(NAN, 4000.0), ValueError, "alpha.*NaN"),
    ("mf phi inf", lambda m, to: sl.magic_formula(0.0, 4000.0, phi=np.inf), ValueError, "phi"),
    (
        "mf params missing",
        lambda m, to: sl.magic_formula(0.01, 4000.0, params={"pKy1": 1.0}),
        KeyError,
        "missing: R_0",
    ),
    ("mf zeta7", lambda m, to: sl.magic_formula(0.01, 4000.0, zeta7="tan"), ValueError, "'tan'"),
    (
        "mf trail force",
        lambda m, to: sl.magic_formula(0.01, 4000.0, trail_force="F"),
        ValueError,
        "'F'",
    ),
    ("K_ya F_z negative", lambda m, to: sl.cornering_stiffness(-1.0), ValueError, "F_z"),
    ("t_p F_z nan", lambda m, to: sl.pneumatic_trail(NAN), ValueError, "F_z.*NaN"),
    # --- models
    ("tw tyre misspelt", lambda m, to: sl.trailing_wheel("mcx"), ModelError, "'mcx'.*mct"),
    ("tw tyre number", lambda m, to: sl.trailing_wheel(3), ModelError, "unknown tyre model 3"),
    (
        "tw delayed tyre",
        lambda m, to: sl.trailing_wheel("von_schlippe"),
        ModelError,
        "'von_schlippe'",
    ),
    (
        "tw lateral text",
        lambda m, to: sl.trailing_wheel("m", lateral="no"),
        ModelError,
        "lateral must be True or False, not 'no'",
    ),
    ("tw lateral int", lambda m, to: sl.trailing_wheel("m", lateral=2), ModelError, "not 2"),
    ("tw zeta7", lambda m, to: sl.trailing_wheel("m", zeta7="tan"), ModelError, "'tan'"),
    ("tw params list", lambda m, to: sl.trailing_wheel("m", params=[1, 2]), PE, "mapping.*list"),
    (
        "tw params misspelt",
        lambda m, to: sl.trailing_wheel("m", params=dict(P, k_pzi=1.0)),
        UPE,
        "'k_pzi'.*k_psi",
    ),
    (
        "tw params nan",
        lambda m, to: sl.trailing_wheel("m", params=dict(P, m_w=NAN)),
        PE,
        "m_w = .*nan.*finite",
    ),
    (
        "tw params text",
        lambda m, to: sl.trailing_wheel("m", params=dict(P, e="far")),
        PE,
        "e = 'far' is not a number",
    ),
    (
        "tw k_psi negative",
        lambda m, to: sl.trailing_wheel("m", params=dict(P, k_psi=-1.0, zeta_s=0.0)),
        PE,
        "k_psi = -1",
    ),  # fmt: skip
    (
        "tw mass negative",
        lambda m, to: sl.trailing_wheel("m", params=dict(P, m_s=-1.0, zeta_s=0.0)),
        PE,
        "m_s = -1.*mass",
    ),  # fmt: skip
    (
        "tw V zero",
        lambda m, to: sl.trailing_wheel("m", params=dict(P, V=0.0)),
        PE,
        "V = 0.*forward velocity",
    ),
    (
        "tw zeta 2",
        lambda m, to: sl.trailing_wheel("m", params=dict(P, zeta_s=2.0)),
        PE,
        "zeta_s = 2",
    ),
    (
        "tw structure",
        lambda m, to: sl.trailing_wheel("m", params=dict(P, k_psi=-100.0)),
        StructureError,
        "not positive definite.*k_psi = -100",
    ),
    (
        "tw missing",
        lambda m, to: sl.trailing_wheel("m", params={"V": 10.0}),
        PE,
        "missing for model m.*F_z",
    ),
    (
        "mc patch too heavy",
        lambda m, to: sl.trailing_wheel("mc", params=dict(P, m_c=30.0)),
        PE,
        "m_w - m_c",
    ),
    ("f state too long", lambda m, to: m.f(np.zeros(5)), ValueError, r"3 entries.*\(5,\)"),
    ("f state matrix", lambda m, to: m.f(np.zeros((3, 2))), ValueError, r"\(3, 2\)"),
    ("f scalar", lambda m, to: m.f(0.0), ValueError, r"shape \(\)"),
    ("jac state short", lambda m, to: m.jac(np.zeros(2)), ValueError, r"\(2,\)"),
    ("f_batch rows", lambda m, to: m.f_batch(np.zeros((4, 3))), ValueError, r"\(4, 3\)"),
    ("jac_batch rows", lambda m, to: m.jac_batch(np.zeros((2, 3))), ValueError, r"\(2, 3\)"),
    ("jac_params short", lambda m, to: m.jac_params(np.zeros(1)), ValueError, r"\(1,\)"),
    ("mass_matrix state", lambda m, to: m.mass_matrix(np.zeros(7)), ValueError, r"\(7,\)"),
    ("outputs rows", lambda m, to: m.outputs(np.zeros(4)), ValueError, r"\(4,\)"),
    ("f p misspelt", lambda m, to: m.f(np.zeros(3), dict(m.params, V_x=3.0)), UPE, "'V_x'"),
    ("f p text", lambda m, to: m.f(np.zeros(3), dict(m.params, V="fast")), PE, "V = 'fast'"),
    ("f p nan", lambda m, to: m.f(np.zeros(3), dict(m.params, e=NAN)), PE, "e = .*nan"),
    ("f p missing", lambda m, to: m.f(np.zeros(3), {"e": 0.1}), PE, "missing"),
    ("jac_p unknown", lambda m, to: m.jac_p(np.zeros(3), None, "k_pzi"), CE, "'k_pzi'"),
    ("param_vector bad", lambda m, to: m.param_vector(dict(m.params, F_z=-1.0)), PE, "F_z = -1"),
    (
        "param batch length",
        lambda m, to: m.f_batch(np.zeros((3, 2)), np.zeros((3, 2))),
        PE,
        "entries",
    ),
    ("to tyre misspelt", lambda m, to: sl.tyre_only("mctx"), ModelError, "'mctx'"),
    ("to zeta7", lambda m, to: sl.tyre_only("m", zeta7=1), ModelError, "not 1"),
    ("to state", lambda m, to: to.rhs(np.zeros(3), np.zeros(6)), ValueError, r"1 entries.*\(3,\)"),
    ("to input rows", lambda m, to: to.rhs(np.zeros(1), np.zeros(5)), ValueError, "u must have 6"),
    (
        "to forces input",
        lambda m, to: to.forces(np.zeros(1), np.zeros(7)),
        ValueError,
        "u must have 6",
    ),
    (
        "to jacobians state",
        lambda m, to: to.jacobians(np.zeros(2), np.zeros(6)),
        ValueError,
        r"\(2,\)",
    ),
    (
        "to p misspelt",
        lambda m, to: to.rhs(np.zeros(1), np.zeros(6), {"sigmamf": 1.0}),
        UPE,
        "'sigmamf'.*sigma_mf",
    ),
    # --- simulation
    (
        "sim t_end negative",
        lambda m, to: sl.simulate(m, -1.0, x0=np.zeros(3)),
        ValueError,
        "t_end.*-1.0",
    ),
    ("sim t_end nan", lambda m, to: sl.simulate(m, NAN, x0=np.zeros(3)), ValueError, "t_end"),
    (
        "sim span reversed",
        lambda m, to: sl.simulate(m, (1.0, 0.0), x0=np.zeros(3)),
        ValueError,
        r"\(1.0, 0.0\)",
    ),
    (
        "sim x0 long",
        lambda m, to: sl.simulate(m, 1.0, x0=np.zeros(4)),
        ValueError,
        r"x0 must have 3 entries.*\(4,\)",
    ),
    (
        "sim x0 nan",
        lambda m, to: sl.simulate(m, 1.0, x0=[NAN, 0, 0]),
        ValueError,
        "x0 must be finite.*nan",
    ),
    ("sim no x0", lambda m, to: sl.simulate(m, 1.0), TypeError, "x0"),
    (
        "sim tyre without u",
        lambda m, to: sl.simulate(to, 1.0, x0=np.zeros(1)),
        ValueError,
        r"u\(t\)",
    ),
    (
        "sim batch with events",
        lambda m, to: sl.simulate(m, 1.0, x0=np.zeros((3, 2)), events={"a": lambda t, x: x[0]}),
        ValueError,
        "batch",
    ),  # fmt: skip
    (
        "sim params misspelt",
        lambda m, to: sl.simulate(m, 0.1, x0=np.zeros(3), params={"kpsi": 1}),
        UPE,
        "'kpsi'",
    ),
    # --- studies
    ("modes p misspelt", lambda m, to: sl.modes(m, dict(m.params, k_pzi=1)), UPE, "'k_pzi'"),
    (
        "map range reversed",
        lambda m, to: sl.stability_map(m, ("e", 0.5, -0.5), ("V", 5, 50)),
        ValueError,
        r"range of e.*\(0.5, -0.5\)",
    ),
    (
        "map range nan",
        lambda m, to: sl.stability_map(m, ("e", NAN, 0.5), ("V", 5, 50)),
        ValueError,
        "range of e",
    ),
    (
        "map unknown parameter",
        lambda m, to: sl.stability_map(m, ("q", 0, 1), ("V", 5, 50)),
        CE,
        "'q'",
    ),
    (
        "map same parameter",
        lambda m, to: sl.stability_map(m, ("V", 5, 50), ("V", 5, 50)),
        CE,
        "two different parameter names",
    ),
    ("cycles unknown parameter", lambda m, to: sl.limit_cycles(m, "q", (0, 1)), CE, "'q'"),
    (
        "cycles bounds reversed",
        lambda m, to: sl.limit_cycles(m, "e", (1, 0)),
        CE,
        r"lo < hi.*\(1.0, 0.0\)",
    ),
    (
        "grid unknown parameter",
        lambda m, to: stability_grid(m, ("q", "V"), ([0.1], [10.0])),
        ValueError,
        "'q'",
    ),
    # --- continuation
    ("ODE without f", lambda m, to: cont.ODE(None, {"a": 1}), CE, "right-hand side"),
    ("ODE f not callable", lambda m, to: cont.ODE(3, {"a": 1}), CE, "callable"),
    ("ODE params list", lambda m, to: cont.ODE(lambda x, p: x, [1]), CE, "mapping"),
    (
        "ODE states repeated",
        lambda m, to: cont.ODE(lambda x, p: x, {}, states=["x", "x"]),
        CE,
        "unique",
    ),
    (
        "eq unknown parameter",
        lambda m, to: cont.equilibria(ODE, [0, 0], "nu", (-1, 1)),
        CE,
        "'nu'.*mu",
    ),
    (
        "eq bounds reversed",
        lambda m, to: cont.equilibria(ODE, [0, 0], "mu", (1, -1)),
        CE,
        r"\(1.0, -1.0\)",
    ),
    (
        "eq x0 long",
        lambda m, to: cont.equilibria(ODE, [0, 0, 0], "mu", (-1, 1)),
        CE,
        "length 3.*2 states",
    ),
    ("eq x0 nan", lambda m, to: cont.equilibria(ODE, [0, NAN], "mu", (-1, 1)), CE, "non-finite"),
    (
        "eq max_points 0",
        lambda m, to: cont.equilibria(ODE, [0, 0], "mu", (-1, 1), max_points=0),
        CE,
        "max_points.*0",
    ),
    (
        "eq ds negative",
        lambda m, to: cont.equilibria(ODE, [0, 0], "mu", (-1, 1), ds=-0.1),
        CE,
        "ds must be > 0.*-0.1",
    ),
    (
        "eq option misspelt",
        lambda m, to: cont.equilibria(ODE, [0, 0], "mu", (-1, 1), dsmax=0.1),
        CE,
        "dsmax.*ds_max",
    ),
    (
        "eq start outside",
        lambda m, to: cont.equilibria(ODE, [0, 0], "mu", (0.1, 1)),
        CE,
        "mu = -0.5 lies outside",
    ),
    (
        "eq user jac shape",
        lambda m, to: cont.equilibria(_ode(jac=lambda x, p: np.eye(3)), [0, 0], "mu", (-1, 1)),
        CE,
        r"shape \(3, 3\).*\(2, 2\)",
    ),  # fmt: skip
    (
        "eq user jac_p shape",
        lambda m, to: cont.equilibria(
            _ode(jac_p=lambda x, p, n: np.ones(3)), [0, 0], "mu", (-1, 1)
        ),
        CE,
        r"jac_p.*\(3,\)",
    ),  # fmt: skip
    (
        "cycles not a start",
        lambda m, to: cont.cycles(ODE, "H", "mu", (-1, 1)),
        CE,
        "Hopf SpecialPoint",
    ),
    (
        "cycles constant orbit",
        lambda m, to: cont.cycles(ODE, (np.linspace(0, 1, 20), np.zeros((20, 2))), "mu", (-1, 1)),
        CE,
        "constant",
    ),  # fmt: skip
    (
        "cycles orbit nan",
        lambda m, to: cont.cycles(
            ODE, (np.linspace(0, 1, 20), np.full((20, 2), NAN)), "mu", (-1, 1)
        ),
        CE,
        "non-finite",
    ),  # fmt: skip
    (
        "cycles few samples",
        lambda m, to: cont.cycles(ODE, (np.linspace(0, 1, 4), np.ones((4, 2))), "mu", (-1, 1)),
        CE,
        "at least 8",
    ),  # fmt: skip
    (
        "hopf_curve no start",
        lambda m, to: cont.hopf_curve(ODE, None, ("mu", "nu"), {}),
        CE,
        "SpecialPoint of kind 'H'",
    ),
    ("settings ds", lambda m, to: cont.ContinuationSettings(ds=-1), CE, "ds must be > 0"),
    (
        "settings ds_min above ds_max",
        lambda m, to: cont.ContinuationSettings(ds_min=1.0),
        CE,
        "ds_min",
    ),
    (
        "settings max_points float",
        lambda m, to: cont.ContinuationSettings(max_points=2.5),
        CE,
        "max_points",
    ),
    ("settings ntst", lambda m, to: cont.ContinuationSettings(ntst=0), CE, "ntst"),
    ("settings ncol", lambda m, to: cont.ContinuationSettings(ncol=12), CE, "ncol"),
    ("settings xtol nan", lambda m, to: cont.ContinuationSettings(xtol=NAN), CE, "xtol"),
    (
        "settings replace misspelt",
        lambda m, to: cont.CYCLES.replace(max_point=3),
        CE,
        "'max_point'.*max_points",
    ),
    # --- energy and periodic responses
    (
        "energy model misspelt",
        lambda m, to: shimmy_energy("vonschlippe", 1.0, 0.01, 0.1, 0.0),
        ValueError,
        "'vonschlippe'",
    ),
    (
        "energy wavelength negative",
        lambda m, to: shimmy_energy("von_schlippe", -1.0, 0.01, 0.1, 0.0),
        ValueError,
        "wavelength must be positive.*-1.0",
    ),  # fmt: skip
    (
        "energy A nan",
        lambda m, to: shimmy_energy("von_schlippe", 1.0, NAN, 0.1, 0.0),
        ValueError,
        "A must be finite",
    ),
    (
        "energy A negative",
        lambda m, to: shimmy_energy("von_schlippe", 1.0, -0.01, 0.1, 0.0),
        ValueError,
        "A must be non-negative.*-0.01",
    ),
    (
        "energy eta inf",
        lambda m, to: shimmy_energy("von_schlippe", 1.0, 0.01, np.inf, 0.0),
        ValueError,
        "eta",
    ),
    (
        "response model misspelt",
        lambda m, to: periodic_response("q", 1.0, 0.01, 0.1, 0.0),
        ValueError,
        "'q'",
    ),
    (
        "boundary model misspelt",
        lambda m, to: zero_energy_boundary("q", 1.0, 0.01),
        ValueError,
        "'q'",
    ),
    (
        "periodic omega zero",
        lambda m, to: PeriodicProblem(to, 0.0, 0.01, 0.1, 0.0),
        ValueError,
        "omega must be positive",
    ),
    (
        "periodic A negative",
        lambda m, to: PeriodicProblem(to, 1.0, -0.01, 0.1, 0.0),
        ValueError,
        "A must not be negative",
    ),
    (
        "periodic shapes",
        lambda m, to: PeriodicProblem(to, [1.0, 2.0], 0.01, [0.1, 0.2, 0.3], 0.0),
        ValueError,
        "do not broadcast",
    ),
    (
        "periodic method",
        lambda m, to: solve_periodic(PeriodicProblem(to, 1.0, 0.01, 0.1, 0.0), "euler"),
        ValueError,
        "'euler'",
    ),  # fmt: skip
    # --- chapter 2 linear analysis
    (
        "eigenvalue map axis",
        lambda m, to: sl.eigenvalue_map(
            "straight_tangent", False, ("e", np.zeros((2, 2))), ("V", [1, 2])
        ),
        ValueError,
        "1-D",
    ),  # fmt: skip
    (
        "eigenvalue map tyre",
        lambda m, to: sl.eigenvalue_map("m", False, ("e", [0, 1]), ("V", [1, 2])),
        ValueError,
        "'m'",
    ),  # fmt: skip
    (
        "eigenvalues V negative",
        lambda m, to: sl.eigenvalues("straight_tangent", False, V=-1.0),
        ValueError,
        "V must be positive.*-1",
    ),
]


@pytest.mark.parametrize(("call", "exc", "pattern"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])  # fmt: skip
def test_bad_input_is_a_clear_error(call, exc, pattern, m, to):
    with pytest.raises(exc, match=pattern):
        call(m, to)


def test_there_are_at_least_a_hundred_cases():
    assert len(CASES) >= 100
    assert len({c[0] for c in CASES}) == len(CASES)


def test_a_stability_grid_is_nan_where_the_parameters_are_not_admissible(m):
    G = stability_grid(m, ("e", "V"), ([0.1, 0.2], [-5.0, 0.0, 20.0]))
    assert np.all(np.isnan(G[:2])) and np.all(np.isfinite(G[2]))


def test_helpers_leave_the_model_and_the_options_unchanged(m):
    from shimmylib.analysis.bifurcation import equilibrium_branch, hopf_curves

    before = dict(m.params)
    options = {"ds_max": 0.05}
    equilibrium_branch(m, "e", (0.3, 0.5), **options)  # starts at e = 0.3, not the model's
    hopf_curves(m, ("e", "V"), {"e": (-0.2, 0.6), "V": (20.0, 40.0)}, **options)
    sl.stability_map(m, ("e", -0.2, 0.6), ("V", 20.0, 40.0), grid=(5, 5))
    assert m.params == before and options == {"ds_max": 0.05}
