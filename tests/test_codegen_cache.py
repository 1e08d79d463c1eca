"""The code cache checks itself: bad files are regenerated with a warning, writes are atomic.

Most cases use a tiny synthetic ``build`` so they run in milliseconds; one goes through
:func:`shimmylib.symbolic.numeric.load_numeric` with the smallest model ("m").

The tests run as root here, where ``chmod 0o500`` does not stop writes; the unwritable
folder is therefore also made by pointing ``$SHIMMYLIB_CACHE`` below a regular file (mkdir
fails) and by making the temporary file's creation raise ``PermissionError``.
"""

from __future__ import annotations

import multiprocessing
import os
import stat
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from shimmylib.symbolic import codegen
from shimmylib.symbolic.codegen import CacheWarning

KEY_A = "a" * 64
KEY_B = "b" * 64


def build_for(value: str):
    """A synthetic build whose module answers ``value``."""

    def build() -> str:
        return f"def answer():\n    return {value!r}\n"

    return build


def must_not_build() -> str:
    raise AssertionError("a sound cache file was regenerated")


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty cache folder in ``tmp_path``, with no module loaded in this process yet."""
    monkeypatch.setenv("SHIMMYLIB_CACHE", str(tmp_path))
    monkeypatch.setattr(codegen, "_LOADED", {})
    monkeypatch.setattr(codegen, "_UNWRITABLE", set())
    return tmp_path


def new_process() -> None:
    """Forget loaded modules, as a new Python process would."""
    codegen._LOADED.clear()


def path_of(stem: str, key: str) -> Path:
    return codegen.cache_dir() / f"{stem}_{key[:16]}.py"


def cache_warnings(record) -> list[str]:
    return [str(w.message) for w in record if issubclass(w.category, CacheWarning)]


def load_quietly(stem: str, key: str, build):
    """``load_module`` that fails on any CacheWarning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)
        return codegen.load_module(stem, key, build)


def load_with_one_warning(stem: str, key: str, build, reason: str):
    """``load_module`` that must regenerate with exactly one warning naming file and reason."""
    path = path_of(stem, key)
    with pytest.warns(CacheWarning, match=reason) as record:
        mod, generated = codegen.load_module(stem, key, build)
    (message,) = cache_warnings(record)
    assert str(path) in message and "regenerating" in message
    assert generated
    return mod


def seeded(stem: str, key: str, value: str) -> Path:
    """A sound cache file for ``key``, written by a first run."""
    mod, generated = load_quietly(stem, key, build_for(value))
    assert generated and mod.answer() == value
    new_process()
    return path_of(stem, key)


def test_sound_file_is_used_without_warning_or_build(cache):
    path = seeded("demo", KEY_A, "a")
    assert path.read_text().splitlines()[-1].startswith("# shimmylib codegen: end of file")
    mod, generated = load_quietly("demo", KEY_A, must_not_build)
    assert not generated and mod.answer() == "a" and mod.__file__ == str(path)


def test_another_models_file_under_the_right_name(cache):
    other = seeded("demo", KEY_A, "a")
    path = path_of("demo", KEY_B)
    path.write_bytes(other.read_bytes())
    mod = load_with_one_warning("demo", KEY_B, build_for("b"), "another model")
    assert mod.answer() == "b"
    new_process()
    mod, generated = load_quietly("demo", KEY_B, must_not_build)
    assert not generated and mod.answer() == "b"


def test_edited_file(cache):
    path = seeded("demo", KEY_A, "a")
    path.write_text(path.read_text().replace("return 'a'", "return 'x'"))
    mod = load_with_one_warning("demo", KEY_A, build_for("a"), "edited")
    assert mod.answer() == "a"


@pytest.mark.parametrize("keep", [0.5, 0.99, -1], ids=["half", "most", "last-newline"])
def test_truncated_file(cache, keep):
    path = seeded("demo", KEY_A, "a")
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * keep)] if keep > 0 else data[:-1])
    mod = load_with_one_warning("demo", KEY_A, build_for("a"), "truncated")
    assert mod.answer() == "a"


def test_empty_file(cache):
    path = seeded("demo", KEY_A, "a")
    path.write_bytes(b"")
    mod = load_with_one_warning("demo", KEY_A, build_for("a"), "empty")
    assert mod.answer() == "a"


@pytest.mark.parametrize(
    ("body", "error"),
    [("def broken(:\n", "SyntaxError"), ("import no_such_module_xyz\n", "ModuleNotFoundError")],
    ids=["syntax", "import"],
)
def test_file_that_fails_to_import(cache, body, error):
    # a complete, unedited file for the right key whose code does not run
    path = path_of("demo", KEY_A)
    path.parent.mkdir(parents=True)
    path.write_bytes(codegen._seal(codegen.MODULE_HEADER.format(key=KEY_A) + body))
    mod = load_with_one_warning("demo", KEY_A, build_for("a"), f"fails to import \\({error}")
    assert mod.answer() == "a"
    new_process()
    assert load_quietly("demo", KEY_A, must_not_build)[0].answer() == "a"


def test_broken_build_never_reaches_the_cache(cache):
    with pytest.raises(SyntaxError):
        codegen.load_module("demo", KEY_A, lambda: "def broken(:\n")
    assert not list(cache.rglob("*.py")) and not list(cache.rglob("*.tmp"))


def _no_mkstemp(*args, **kwargs):
    raise PermissionError(13, "Permission denied", kwargs.get("dir"))


@pytest.mark.parametrize("how", ["below-a-file", "permission-error", "chmod-0500"])
def test_unwritable_folder_falls_back_to_memory(tmp_path, monkeypatch, how):
    monkeypatch.setattr(codegen, "_LOADED", {})
    monkeypatch.setattr(codegen, "_UNWRITABLE", set())
    if how == "below-a-file":
        (tmp_path / "not-a-folder").write_text("")
        monkeypatch.setenv("SHIMMYLIB_CACHE", str(tmp_path / "not-a-folder"))
    else:
        monkeypatch.setenv("SHIMMYLIB_CACHE", str(tmp_path))
        codegen.cache_dir().mkdir(parents=True)
    if how == "permission-error":
        monkeypatch.setattr(codegen.tempfile, "mkstemp", _no_mkstemp)
    if how == "chmod-0500":
        codegen.cache_dir().chmod(0o500)
        if os.access(codegen.cache_dir(), os.W_OK):  # root ignores the mode
            codegen.cache_dir().chmod(0o700)
            pytest.skip("chmod does not make a folder read-only for this user (root)")
    try:
        folder = codegen.cache_dir()
        with pytest.warns(CacheWarning, match="cannot write to") as record:
            mod, generated = codegen.load_module("demo", KEY_A, build_for("a"))
        (message,) = cache_warnings(record)
        assert str(folder) in message and "SHIMMYLIB_CACHE" in message
        assert generated and mod.answer() == "a"
        # the source stays visible to tracebacks and inspect
        import inspect

        assert "return 'a'" in inspect.getsource(mod.answer)
        # one warning per folder: a second model is kept in memory silently
        mod_b, generated_b = load_quietly("other", KEY_B, build_for("b"))
        assert generated_b and mod_b.answer() == "b"
        assert not list(tmp_path.rglob("*.py")) and not list(tmp_path.rglob("*.tmp"))
    finally:
        if how == "chmod-0500":
            codegen.cache_dir().chmod(0o700)


def test_written_files_are_0644_whatever_the_umask(cache):
    old = os.umask(0o077)
    try:
        path = seeded("demo", KEY_A, "a")
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644


RACE_VALUE = "x" * 200_000


def _race_worker(folder: str, barrier, results) -> None:
    os.environ["SHIMMYLIB_CACHE"] = folder

    def build() -> str:
        # neither writes before both are generating: the overlap is certain, not likely
        barrier.wait(timeout=120)
        time.sleep(0.2)
        return f"VALUE = {RACE_VALUE!r}\n"

    try:
        with warnings.catch_warnings(record=True) as record:
            warnings.simplefilter("always")
            mod, generated = codegen.load_module("race", KEY_A, build)
        results.put((generated, mod.VALUE == RACE_VALUE, cache_warnings(record)))
    except BaseException as exc:
        results.put((None, False, [repr(exc)]))


def test_two_processes_generate_the_same_model_at_once(cache):
    ctx = multiprocessing.get_context("spawn")
    barrier, results = ctx.Barrier(2), ctx.Queue()
    procs = [ctx.Process(target=_race_worker, args=(str(cache), barrier, results)) for _ in "12"]
    for p in procs:
        p.start()
    outcomes = [results.get(timeout=180) for _ in procs]
    for p in procs:
        p.join(timeout=60)
        assert p.exitcode == 0
    assert outcomes == [(True, True, []), (True, True, [])]
    assert len(list(cache.rglob("*.py"))) == 1 and not list(cache.rglob("*.tmp"))
    mod, generated = load_quietly("race", KEY_A, must_not_build)
    assert not generated and mod.VALUE == RACE_VALUE


_KILLED_WORKER = """
import sys, time
from shimmylib.symbolic import codegen

stage, key = sys.argv[1], sys.argv[2]
if stage == "rename":
    def held_replace(src, dst):
        print("written", flush=True)
        time.sleep(120)
    codegen.os.replace = held_replace

def build():
    if stage == "build":
        print("building", flush=True)
        time.sleep(120)
    return "def answer():\\n    return 'killed'\\n"

codegen.load_module("killed", key, build)
"""


@pytest.mark.parametrize("stage", ["build", "rename"])
def test_process_killed_during_generation(cache, stage):
    proc = subprocess.Popen(
        [sys.executable, "-c", _KILLED_WORKER, stage, KEY_A],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "SHIMMYLIB_CACHE": str(cache)},
    )
    try:
        line = proc.stdout.readline()
        assert line.strip() in ("building", "written"), proc.stderr.read()
    finally:
        proc.kill()
        proc.communicate()
    path = path_of("killed", KEY_A)
    assert not path.exists()
    # killed before the rename: the complete temporary file is left, under another name
    assert len(list(cache.rglob("*.tmp"))) == (stage == "rename")
    mod, generated = load_quietly("killed", KEY_A, build_for("a"))
    assert generated and mod.answer() == "a" and path.is_file()
    new_process()
    assert load_quietly("killed", KEY_A, must_not_build)[0].answer() == "a"


def test_real_model_regenerates_over_another_models_file(cache):
    from shimmylib.symbolic.numeric import load_numeric, model_key

    key = model_key("trailing", "m", False, "atan")
    other = model_key("trailing", "m", False, "acos")
    path = path_of("m_trailing_atan", key)
    path.parent.mkdir(parents=True)
    path.write_bytes(codegen._seal(codegen.MODULE_HEADER.format(key=other) + "NAME = 'x'\n"))
    with pytest.warns(CacheWarning, match="another model") as record:
        mod, generated = load_numeric("trailing", "m")
    (message,) = cache_warnings(record)
    assert str(path) in message
    assert generated and mod.NAME == "m/yaw" and mod.STATES == ["psi", "dpsi", "alpha"]
    new_process()
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)
        again, generated_again = load_numeric("trailing", "m")
    assert not generated_again and again is not mod
    P = np.random.default_rng(0).uniform(0.5, 2.0, len(mod.PARAMS))
    for a, b in zip(mod.struct_val(None, P), again.struct_val(None, P), strict=True):
        np.testing.assert_array_equal(a, b)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
