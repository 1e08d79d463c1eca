"""A model built from cached code imports no heavy module it does not use (issue 16).

With the generated code in the cache, ``trailing_wheel`` needs numpy and the cached
module only: sympy is for generating code, pandas for making DataFrames. Each check
runs in a fresh interpreter, since this test process has imported both long ago.
This is a test of laziness, not of time (see benchmarks/import_time.py for that).
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

_BUILD = """
import json, sys
import shimmylib as sl
model = sl.trailing_wheel("mct")
heavy = ("sympy", "pandas", "scipy.sparse", "matplotlib")
print(json.dumps({
    "generated": model.generated,
    "loaded": [m for m in heavy if m in sys.modules],
    "symbolic": sorted(m for m in sys.modules if m.startswith("shimmylib.symbolic.")),
}))
"""


def _build_in_new_process(cache: Path) -> dict:
    env = {**os.environ, "SHIMMYLIB_CACHE": str(cache)}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    proc = subprocess.run(
        [sys.executable, "-c", _BUILD], capture_output=True, text=True, env=env, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.splitlines()[-1])


@pytest.fixture(scope="module")
def builds(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, dict]:
    """What two builds loaded: the first generates the code, the second reads it."""
    cache = tmp_path_factory.mktemp("cache")
    return _build_in_new_process(cache), _build_in_new_process(cache)


@pytest.fixture
def warm_build(builds) -> dict:
    return builds[1]


def test_the_second_build_reads_the_cache(builds):
    assert [b["generated"] for b in builds] == [True, False]


def test_the_cache_key_covers_every_module_that_generates(builds):
    # the key hashes module files instead of importing them: a module the generation
    # imports but the key does not read would let stale code pass the key check
    from shimmylib.symbolic import numeric

    hashed = {importlib.util.resolve_name(n, "shimmylib.symbolic") for n in numeric._SOURCES}
    # pointwise runs the generated code (on floats) and never writes any of it; compiled
    # translates it to C and composed adds the chain rule to that C, in a library named
    # by the hash of the C, compiler and flags
    runs_only = {
        "shimmylib.symbolic.pointwise",
        "shimmylib.symbolic.compiled",
        "shimmylib.symbolic.composed",
    }
    assert set(builds[0]["symbolic"]) - runs_only <= hashed


def test_no_sympy_with_a_warm_cache(warm_build):
    assert "sympy" not in warm_build["loaded"]


def test_no_pandas_or_sparse_with_a_warm_cache(warm_build):
    # the model needs ODE alone; branches (pandas) and collocation (scipy.sparse) wait
    for name in ("pandas", "scipy.sparse"):
        assert name not in warm_build["loaded"], name
