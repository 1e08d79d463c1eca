"""Code generation: reverse-mode gradients, printing, on-disk cache with atomic writes."""

from __future__ import annotations

import concurrent.futures
import subprocess
import sys

import numpy as np
import sympy as sp

from shimmylib.symbolic import codegen


def test_reverse_gradient_equals_sympy_diff():
    x, y, a = sp.symbols("x y a", real=True)
    shared = sp.sin(x * y) + sp.atan(a * x)
    exprs = [shared**2 + sp.sqrt(x**2 + 1), sp.cos(shared) * y + sp.Abs(y)]
    prog, (vals, g0, g1) = codegen.reverse_gradient(exprs, [x, y, a])
    prog.outputs = {
        "v": ((2,), {(0,): vals[0], (1,): vals[1]}),
        "g": (
            (2, 3),
            {**{(0, j): e for j, e in enumerate(g0)}, **{(1, j): e for j, e in enumerate(g1)}},
        ),
    }
    src = codegen.MODULE_HEADER.format(key="test") + codegen.render_function(
        "fn", [x, y], [a], prog
    )
    ns: dict = {}
    exec(src, ns)  # noqa: S102 - generated test code
    X = np.array([[0.3, -0.2, 1.1], [0.7, 0.4, -0.5]])
    P = np.array([1.7])
    v, g = ns["fn"](X, P)
    for k in range(3):
        sub = {x: X[0, k], y: X[1, k], a: P[0]}
        for i, e in enumerate(exprs):
            assert np.isclose(v[i, k], float(e.subs(sub)))
            for j, w in enumerate((x, y, a)):
                assert np.isclose(g[i, j, k], float(sp.diff(e, w).subs(sub)))


def test_gradient_shares_the_nested_calls_of_its_nodes():
    """A call nested in a node (atan inside sin) is evaluated once for all the partials
    that repeat it, and every assignment comes after the symbols it reads."""
    x, y, a = sp.symbols("x y a", real=True)
    inner = sp.atan(a * x * y + x)
    exprs = [sp.sin(y * inner), sp.sqrt(1 + x**2) * a]  # inner occurs once: no node of its own
    prog, (vals, *grads) = codegen.reverse_gradient(exprs, [x, y, a])
    defined = {x, y, a}
    for s, e in prog.assignments:
        assert e.free_symbols <= defined, (s, e)
        defined.add(s)
    for g in grads:
        for e in [*vals, *g]:
            assert e.free_symbols <= defined
    everything = [e for _, e in prog.assignments] + list(vals) + [e for g in grads for e in g]
    # once in the value, once shared by its three partials (not once in each)
    assert sum(e.count(sp.atan) for e in everything) == 2
    sub = {x: 0.4, y: -1.3, a: 0.8}
    env = dict(sub)
    for s, e in prog.assignments:
        env[s] = float(e.subs(env))
    for i, e in enumerate(exprs):
        for j, w in enumerate((x, y, a)):
            assert np.isclose(float(grads[i][j].subs(env)), float(sp.diff(e, w).subs(sub)))


def test_cache_builds_once_and_reloads(tmp_path, monkeypatch):
    monkeypatch.setenv("SHIMMYLIB_CACHE", str(tmp_path))
    calls = []

    def build():
        calls.append(1)
        return "def answer():\n    return 42\n"

    codegen._LOADED.clear()
    mod, generated = codegen.load_module("demo", "k" * 64, build)
    assert generated and mod.answer() == 42
    codegen._LOADED.clear()
    mod2, generated2 = codegen.load_module("demo", "k" * 64, build)
    assert not generated2 and mod2.answer() == 42 and len(calls) == 1
    files = list((tmp_path).rglob("*.py"))
    assert len(files) == 1 and not list(tmp_path.rglob("*.tmp"))


def test_damaged_cache_file_is_regenerated(tmp_path, monkeypatch):
    monkeypatch.setenv("SHIMMYLIB_CACHE", str(tmp_path))
    codegen._LOADED.clear()
    codegen.load_module("demo", "d" * 64, lambda: "X = 1\n")
    (path,) = list(tmp_path.rglob("demo_*.py"))
    path.write_text("def broken(:\n")
    codegen._LOADED.clear()
    mod, generated = codegen.load_module("demo", "d" * 64, lambda: "X = 2\n")
    assert generated and mod.X == 2


_WORKER = """
import os, sys
os.environ["SHIMMYLIB_CACHE"] = sys.argv[1]
import importlib.util, time
spec = importlib.util.spec_from_file_location("cg", sys.argv[2])
codegen = importlib.util.module_from_spec(spec)
sys.modules["cg"] = codegen
spec.loader.exec_module(codegen)
def build():
    time.sleep(0.3)
    return "VALUE = " + repr("x" * 100000) + "\\n"
mod, gen = codegen.load_module("race", "r" * 64, build)
assert len(mod.VALUE) == 100000
print(gen)
"""


def test_two_processes_filling_the_cache_at_once(tmp_path):
    def run():
        return subprocess.run(
            [sys.executable, "-c", _WORKER, str(tmp_path), codegen.__file__],
            capture_output=True,
            text=True,
        )

    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda _: run(), range(2)))
    for r in results:
        assert r.returncode == 0, r.stderr
    assert len(list(tmp_path.rglob("race_*.py"))) == 1
    assert not list(tmp_path.rglob("*.tmp"))


def test_cache_key_changes_with_the_model_options():
    from shimmylib.symbolic.numeric import model_key

    keys = {
        model_key("trailing", "mc", False, "atan"),
        model_key("trailing", "mc", True, "atan"),
        model_key("trailing", "mc", False, "acos"),
        model_key("tyre", "mc", False, "atan"),
    }
    assert len(keys) == 4
