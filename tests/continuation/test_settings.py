"""ContinuationSettings, the settings= keyword, SpecialPoint.system, and the import graph."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from cont_systems import bautin, hopf_normal_form

from shimmylib import continuation as cont
from shimmylib.continuation._engine import Options
from shimmylib.continuation.settings import ContinuationSettings

PACKAGE = Path(cont.__file__).parent
BOUNDS = (-0.5, 0.5)


def hnf() -> cont.ODE:
    """The Hopf normal form of the package docstring (l1 = -2), starting at mu = -0.5."""
    return hopf_normal_form(-1.0, 0.0, 1.0)


@pytest.fixture(scope="module")
def hopf():
    sys = hnf()
    eq = cont.equilibria(sys, [0.0, 0.0], "mu", BOUNDS)
    return sys, eq, eq.of_kind("H")[0]


def assert_same_points(a: cont.Branch, b: cont.Branch) -> None:
    pa, pb = a.points, b.points
    assert list(pa.columns) == list(pb.columns) and pa.shape == pb.shape
    num = [c for c in pa.columns if pd.api.types.is_numeric_dtype(pa[c])]
    assert np.allclose(pa[num].to_numpy(float), pb[num].to_numpy(float), rtol=0, atol=1e-14)
    assert (pa.special == pb.special).all()
    assert a.stop_reason == b.stop_reason


# ---------------------------------------------------------------- defaults
def test_defaults_are_the_former_numbers():
    # the former engine defaults, which every function used for the rest
    rest = dict(
        xtol=1e-10,
        loc_tol=1e-13,
        cos_min=0.9,
        grow=1.3,
        detect=True,
        ntst=40,
        ncol=4,
        adapt=3,
        time_limit=None,
        progress=None,
    )
    expected = {
        "EQUILIBRIA": dict(ds=0.01, ds_min=1e-9, ds_max=0.05, max_points=1000, max_newton=10),
        "CYCLES": dict(ds=0.01, ds_min=1e-9, ds_max=0.2, max_points=300, max_newton=10),
        "CURVES": dict(ds=0.01, ds_min=1e-9, ds_max=0.05, max_points=500, max_newton=10),
        "CYCLE_FOLD_CURVE": dict(ds=0.01, ds_min=1e-9, ds_max=0.05, max_points=500, max_newton=12),
    }
    for name, values in expected.items():
        s = getattr(cont, name)
        assert isinstance(s, cont.ContinuationSettings)
        chord = name == "CYCLES"  # chord steps pay on the large collocation systems only
        assert dataclasses.asdict(s) == {**values, **rest, "chord": chord}, name
    assert cont.ContinuationSettings().replace(chord=False) == cont.EQUILIBRIA
    assert cont.ContinuationSettings is ContinuationSettings


def test_options_carry_every_engine_field():
    opts = cont.CYCLE_FOLD_CURVE.options()
    assert isinstance(opts, Options)
    for f in dataclasses.fields(Options):
        if f.name != "t_start":  # the run's own clock, not a setting
            assert getattr(opts, f.name) == getattr(cont.CYCLE_FOLD_CURVE, f.name)
    assert opts is not cont.CYCLE_FOLD_CURVE.options()  # a fresh working copy per run


def test_immutable():
    s = cont.CYCLES
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.max_points = 5
    t = s.replace(max_points=5)
    assert (s.max_points, t.max_points) == (300, 5)
    assert hash(t) == hash(cont.CYCLES.replace(max_points=5))
    assert t.replace(max_points=300) == s


def test_values_are_normalised():
    s = cont.ContinuationSettings(ds=np.float64(0.02), max_points=np.int64(7), detect=np.True_)
    assert type(s.ds) is float and type(s.max_points) is int and s.detect is True


@pytest.mark.parametrize(
    ("field", "value", "reason"),
    [
        ("ds", 0.0, "> 0"),
        ("ds", 0.3, r"\[ds_min, ds_max\]"),
        ("ds", 1e-12, r"\[ds_min, ds_max\]"),
        ("ds_min", 0.3, "<= ds_max"),
        ("ds_min", -1.0, "> 0"),
        ("ds_max", float("inf"), "finite"),
        ("ds_max", "0.1", "finite number"),
        ("max_points", 0, ">= 1"),
        ("max_points", 2.5, "integer"),
        ("max_points", True, "integer"),
        ("max_newton", 0, ">= 1"),
        ("xtol", float("nan"), "finite"),
        ("xtol", -1e-10, "> 0"),
        ("loc_tol", 0.0, "> 0"),
        ("cos_min", 1.0, r"\[0, 1\)"),
        ("grow", 0.5, ">= 1"),
        ("detect", "yes", "True or False"),
        ("chord", 1, "True or False"),
        ("ntst", 1, r"\[2, 10000\]"),
        ("ntst", 10**6, r"\[2, 10000\]"),
        ("ncol", 0, r"\[1, 7\]"),
        ("ncol", 8, r"\[1, 7\]"),
        ("adapt", -1, ">= 0"),
    ],
)
def test_validation_names_the_field(field, value, reason):
    with pytest.raises(cont.ContinuationError, match=rf"^{field} .*{reason}"):
        cont.ContinuationSettings(**{field: value})
    with pytest.raises(cont.ContinuationError, match=rf"^{field} "):
        cont.CYCLES.replace(**{field: value})


def test_replace_suggests_the_right_name():
    with pytest.raises(cont.ContinuationError, match="did you mean 'max_points'") as err:
        cont.CYCLES.replace(max_pionts=5)
    for name in ContinuationSettings.names():
        assert name in str(err.value)
    with pytest.raises(cont.ContinuationError, match="did you mean 'ds_max'"):
        cont.EQUILIBRIA.replace(dsmax=0.1)
    with pytest.raises(cont.ContinuationError, match="no setting 'zzz'; valid settings: ds,"):
        cont.EQUILIBRIA.replace(zzz=1)


# ---------------------------------------------------------------- keywords and settings=
def test_unknown_keywords_are_refused(hopf):
    sys, _, h = hopf
    with pytest.raises(cont.ContinuationError, match="unknown option.*stepsize"):
        cont.equilibria(sys, [0.0, 0.0], "mu", BOUNDS, stepsize=0.1)
    with pytest.raises(cont.ContinuationError, match="unknown option.*did you mean 'ds_max'"):
        cont.cycles(sys, h, "mu", BOUNDS, ds_mx=0.1)
    # The mesh settings would be ignored outside cycles: refused as keywords, as before.
    with pytest.raises(cont.ContinuationError, match="unknown option.*ntst.*cycles only"):
        cont.equilibria(sys, [0.0, 0.0], "mu", BOUNDS, ntst=10)
    with pytest.raises(cont.ContinuationError, match="settings must be a ContinuationSettings"):
        cont.equilibria(sys, [0.0, 0.0], "mu", BOUNDS, settings={"ds": 0.1})
    with pytest.raises(cont.ContinuationError, match="^ds_min "):
        cont.equilibria(sys, [0.0, 0.0], "mu", BOUNDS, ds_min=0.1, ds_max=0.01)


def test_keyword_overrides_settings(hopf):
    sys, _, h = hopf
    x0 = [0.0, 0.0]
    long = cont.EQUILIBRIA.replace(max_points=50)
    eq = cont.equilibria(sys, x0, "mu", BOUNDS, settings=long, max_points=5)
    assert len(eq) <= 5 and eq.stop_reason == "reached max_points = 5"
    eq = cont.equilibria(sys, x0, "mu", BOUNDS, settings=cont.ContinuationSettings(max_points=5))
    assert len(eq) <= 5 and eq.stop_reason == "reached max_points = 5"
    lc = cont.cycles(
        sys, h, "mu", BOUNDS, settings=cont.CYCLES.replace(ntst=30), ntst=12, max_points=5
    )
    assert len(lc) <= 5 and lc.orbits[0].col.N == 12
    lc = cont.cycles(sys, h, "mu", BOUNDS, settings=cont.CYCLES.replace(max_points=5, ncol=3))
    assert len(lc) <= 5 and lc.orbits[0].col.m == 3


def test_keyword_step_is_clipped_as_before(hopf):
    sys, _, _ = hopf
    # ds = 0.01 is above this ds_max: the keyword form clips it, the object refuses it.
    kw = cont.equilibria(sys, [0.0, 0.0], "mu", BOUNDS, ds_max=0.004, max_points=20)
    same = cont.EQUILIBRIA.replace(ds=0.004, ds_max=0.004, max_points=20)
    assert_same_points(kw, cont.equilibria(sys, [0.0, 0.0], "mu", BOUNDS, settings=same))
    with pytest.raises(cont.ContinuationError, match=r"^ds must lie in \[ds_min, ds_max\]"):
        cont.EQUILIBRIA.replace(ds_max=0.004)


def test_settings_call_gives_the_keyword_result(hopf):
    sys, eq, h = hopf
    x0 = [0.0, 0.0]
    assert_same_points(eq, cont.equilibria(sys, x0, "mu", BOUNDS, settings=cont.EQUILIBRIA))
    kw = cont.equilibria(sys, x0, "mu", BOUNDS, ds=0.02, ds_max=0.1, chord=False)
    st = cont.EQUILIBRIA.replace(ds=0.02, ds_max=0.1, chord=False)
    assert_same_points(kw, cont.equilibria(sys, x0, "mu", BOUNDS, settings=st))

    kw = cont.cycles(sys, h, "mu", BOUNDS, ntst=20, ncol=3, adapt=0, max_points=30)
    st = cont.CYCLES.replace(ntst=20, ncol=3, adapt=0, max_points=30)
    assert_same_points(kw, cont.cycles(sys, h, "mu", BOUNDS, settings=st))
    assert_same_points(
        cont.cycles(sys, h, "mu", BOUNDS, max_points=30),
        cont.cycles(sys, h, "mu", BOUNDS, settings=cont.CYCLES, max_points=30),
    )

    b = bautin()
    hb = cont.equilibria(b, [0.0, 0.0], "b1", (-1, 1)).of_kind("H")[0]
    names, bnds = ("b1", "b2"), {"b1": (-1, 1), "b2": (-1, 1)}
    assert_same_points(
        cont.hopf_curve(b, hb, names, bnds, ds_max=0.1, max_points=15),
        cont.hopf_curve(
            b, hb, names, bnds, settings=cont.CURVES.replace(ds_max=0.1, max_points=15)
        ),
    )


# ---------------------------------------------------------------- SpecialPoint.system
def test_special_points_and_branches_carry_their_system(hopf):
    sys, eq, h = hopf
    assert eq.system is sys and h.system is sys
    assert all(s.system is sys for s in eq.special)
    lc = cont.cycles(sys, h, "mu", BOUNDS, max_points=5)
    assert lc.system is sys
    b = bautin()
    eqb = cont.equilibria(b, [0.0, 0.0], "b1", (-1, 1))
    hc = cont.hopf_curve(b, eqb.of_kind("H")[0], ("b1", "b2"), {"b1": (-1, 1), "b2": (-1, 1)})
    assert hc.system is b and hc.special and all(s.system is b for s in hc.special)
    lcb = cont.cycles(b, eqb.of_kind("H")[0], "b1", (-1, 1))
    (lpc,) = lcb.of_kind("LPC")
    assert lcb.system is b and lpc.system is b
    cf = cont.cycle_fold_curve(
        b, lpc, ("b1", "b2"), {"b1": (-1, 0), "b2": (0.3, 1.5)}, max_points=5
    )
    assert cf.system is b


def test_system_is_not_part_of_repr_or_equality(hopf):
    sys, _, h = hopf
    bare = dataclasses.replace(h, system=None)
    assert bare == h and repr(bare) == repr(h) and "ODE" not in repr(h)
    assert cont.SpecialPoint("H", {}, np.zeros(2)).system is None


# ---------------------------------------------------------------- import graph
def _imports(path: Path, modules: set[str]) -> set[str]:
    """Modules of the package that ``path`` imports anywhere (functions included)."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom):
            if node.level == 1:
                parts = node.module.split(".") if node.module else []
            elif node.level == 0 and (node.module or "").startswith("shimmylib.continuation"):
                parts = node.module.split(".")[2:]
            else:
                continue
            if parts:
                out.add(parts[0] if parts[0] in modules else "__init__")
            else:  # from . import x: a submodule, or a name from the package itself
                out |= {a.name if a.name in modules else "__init__" for a in node.names}
        elif isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                if parts[:2] == ["shimmylib", "continuation"]:
                    out.add(parts[2] if len(parts) > 2 and parts[2] in modules else "__init__")
    return out - {path.stem}


def import_graph(package: Path) -> dict[str, set[str]]:
    modules = {p.stem for p in package.glob("*.py")}
    return {m: _imports(package / f"{m}.py", modules) for m in modules}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import circle as a list of modules (first == last), or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        path.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                return path[path.index(d) :] + [d]
            if d not in state and (found := visit(d)):
                return found
        path.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_find_cycle_sees_a_circle_inside_a_function(tmp_path):
    (tmp_path / "a.py").write_text("from .b import x\n")
    (tmp_path / "b.py").write_text("def f():\n    from .a import y\n")
    (tmp_path / "c.py").write_text("from . import a\n")
    assert find_cycle(import_graph(tmp_path)) == ["a", "b", "a"]


def test_no_import_circle_in_continuation():
    graph = import_graph(PACKAGE)
    assert {"settings", "cycle_problem", "cycles", "curves"} <= set(graph)
    assert find_cycle(graph) is None, " -> ".join(find_cycle(graph))
    # The arrows the move established: cycle_problem <- cycles, cycle_problem <- curves.
    assert "cycle_problem" in graph["cycles"] and "cycle_problem" in graph["curves"]
    assert not graph["cycle_problem"] & {"cycles", "curves", "__init__"}
    assert "cycles" not in graph["curves"] and "curves" not in graph["cycles"]


# ---------------------------------------------------------------- long runs
def test_progress_is_reported_after_every_point():
    seen = []
    br = cont.equilibria(
        hnf(), [0.0, 0.0], "mu", BOUNDS,
        progress=lambda n, nmax, where: seen.append((n, nmax, where)),
    )  # fmt: skip
    # once per accepted step: every point but the common start and the located special points
    assert len(seen) == len(br.points) - 1 - len(br.special)
    assert all(nmax == cont.EQUILIBRIA.max_points for _, nmax, _ in seen)
    assert "mu =" in seen[-1][2]


def test_a_wall_time_limit_stops_cleanly_with_a_partial_branch():
    import time

    def slow(n, nmax, where):
        time.sleep(0.02)

    br = cont.equilibria(
        hnf(), [0.0, 0.0], "mu", BOUNDS, ds_max=0.002, progress=slow,
        time_limit=0.2,
    )  # fmt: skip
    assert (
        br.stop_reason.startswith("incomplete: ") and "wall-time limit of 0.2 s" in br.stop_reason
    )
    assert not br.complete and 2 <= len(br.points) < 100


def test_a_bad_time_limit_is_refused():
    with pytest.raises(cont.ContinuationError, match="time_limit"):
        cont.ContinuationSettings(time_limit=-1.0)
    with pytest.raises(cont.ContinuationError, match="progress"):
        cont.ContinuationSettings(progress=3)
