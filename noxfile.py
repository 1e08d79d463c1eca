"""Sessions for the shimmylib suite. See README.md for the two commands.

Every session installs what it needs into a fresh virtual environment, with
the exact versions of environment/requirements.txt as constraints.

Within one run of the whole suite each notebook executes once: ``notebooks``
executes the staged copies in place (and stamps them with a hash of the
sources), and ``book`` builds the HTML from those copies when the stamp still
matches, executing them itself otherwise.
"""

from __future__ import annotations

import atexit
import os
import shutil
import subprocess
from pathlib import Path

import nox

ROOT = Path(__file__).parent
PINS = ("-c", "environment/requirements.txt")
HTML = ROOT / "build" / "book" / "_build" / "html"
NPM_CI = ("npm", "ci", "--no-audit", "--no-fund", "--ignore-scripts")
NPM_LOG = ROOT / "build" / "npm-ci.log"
# `npm ci` run in the background while the notebooks execute, for the book build (see _npm_ci_start)
_npm: subprocess.Popen | None = None

nox.options.default_venv_backend = "uv|virtualenv"
nox.options.sessions = ["lint", "tests", "notebooks", "book"]
nox.options.error_on_missing_interpreters = True


def _start(session: nox.Session) -> None:
    """Session environment: Python keeps the compiled form of what it imports.

    uv installs without compiling bytecode, and this machine's environment sets
    PYTHONDONTWRITEBYTECODE, so every kernel, worker and subprocess would compile
    numpy, scipy, pandas, sympy and matplotlib from source again (about 4 s each,
    measured: ``import shimmylib.thesis.ch6_stability`` 4.9 s without, 1.0 s with).
    None removes the variable for the session's commands.
    """
    session.env["PYTHONDONTWRITEBYTECODE"] = None


@nox.session(python="3.11")
def lint(session: nox.Session) -> None:
    """ruff check and ruff format --check over the project (notebooks included)."""
    session.install(*PINS, "ruff")
    session.run("ruff", "check", ".")
    session.run("ruff", "format", "--check", ".")


@nox.session(python="3.11")
def tests(session: nox.Session) -> None:
    """The library's test suite (pytest, three workers on the two cores)."""
    _start(session)
    session.install(*PINS, ".[test,notebooks]")
    # the installed wheel (not the checkout) carries its data files
    with session.chdir(session.create_tmp()):
        session.run("python", str(ROOT / "tools" / "check_install.py"))
    # the model code, once on both cores, before the tests that build models run
    # (cold: about 16 s; two workers would otherwise generate the same model side by side)
    session.run("python", "-m", "booktools.warm")
    # three workers on the two cores: some tests wait on kernels and subprocesses (about
    # 20 s of the run), and a third worker keeps both cores busy meanwhile (89.6 -> 80.1 s)
    session.run("pytest", "-n", "3", "--durations=15", "-o", "faulthandler_timeout=30",
                *(session.posargs or ["tests"]))  # fmt: skip


SCORECARD = "book_tests/test_notebooks.py::test_notebook_executes[scorecard.ipynb]"


def _execute_notebooks(session: nox.Session) -> None:
    session.run("python", "-m", "booktools.stage", "stage")
    session.run("python", "-m", "booktools.warm")  # model code, before any cell's timeout runs
    # every page but the scorecard, which derives from the checks the pages record
    # (build/book-src/_checks/), so it runs after them, then the test of its count;
    # among the pages (book_tests/conftest.py places it), the test that a perturbed
    # parameter fails its page
    pytest = ("pytest", "-p", "no:cacheprovider")
    session.run(*pytest, "-n", "2", "-rP", "book_tests/test_notebooks.py", "--deselect", SCORECARD,
                "book_tests/test_checks_bite.py", "--durations=0")  # fmt: skip
    session.run(*pytest, SCORECARD, "book_tests/test_checks.py")  # in this order
    session.run("python", "-m", "booktools.stage", "stamp")


def _npm_ci_start(session: nox.Session) -> None:
    """Start the book's ``npm ci`` in the background.

    It waits on the registry for about 11 s with both cores idle; started before the
    notebooks execute (by the notebooks session, or by the book session when it
    executes them itself), it is done when the book build needs its files.  Its output
    goes to build/npm-ci.log; the book session waits for it and checks how it ended.
    Staging never reads node_modules, so the two do not meet.
    """
    global _npm
    if _npm is not None or shutil.which("npm") is None or not _book_will_run(session):
        return
    NPM_LOG.parent.mkdir(parents=True, exist_ok=True)
    with NPM_LOG.open("wb") as log:
        _npm = subprocess.Popen(
            NPM_CI, cwd=ROOT / "book", stdin=subprocess.DEVNULL, stdout=log, stderr=log
        )
    atexit.register(_npm_stop)


def _book_will_run(session: nox.Session) -> bool:
    """Is the book session among those of this run?  (nox keeps the selection on
    its runner's configuration; when that is not to be found, assume it is.)"""
    config = getattr(getattr(session, "_runner", None), "global_config", None)
    chosen = getattr(config, "sessions", None)
    return chosen is None or "book" in chosen


def _npm_stop() -> None:
    """When nox ends before the book session waited for it: end npm, do not wait on it."""
    if _npm is not None and _npm.poll() is None:
        _npm.terminate()
        try:
            _npm.wait(timeout=10)
        except subprocess.TimeoutExpired:
            _npm.kill()


def _npm_ci(session: nox.Session) -> None:
    """The book's JavaScript packages: from the background run if one was started."""
    if _npm is None:
        with session.chdir(ROOT / "book"):
            session.run(*NPM_CI, external=True)
        return
    rc = _npm.wait()
    log = NPM_LOG.read_text(encoding="utf-8", errors="replace").strip()
    session.log(f"npm ci (run in the background) ended with code {rc}")
    if rc:
        session.error(f"npm ci failed; its output:\n{log}")
    print("\n".join(log.splitlines()[-5:]))  # its summary, as in a run in the foreground


@nox.session(python="3.11")
def notebooks(session: nox.Session) -> None:
    """Execute every notebook of the book as a test; any cell error fails."""
    _start(session)
    session.install(*PINS, ".[test,book]")
    _npm_ci_start(session)
    _execute_notebooks(session)


@nox.session(python="3.11")
def book(session: nox.Session) -> None:
    """Build the HTML book (every notebook executed), check it is offline, check it in a browser."""
    _start(session)
    session.install(*PINS, ".[test,book,browser]")
    if shutil.which("npm") is None:
        session.error("npm is needed to fetch MathJax, require.js and the widget manager")
    if not _is_fresh():
        session.log("executing the notebooks (no up-to-date executed copies)")
        _npm_ci_start(session)  # in the background meanwhile (it waits on the registry)
        _execute_notebooks(session)
    else:
        session.log("reusing the notebooks executed by the `notebooks` session")
    _npm_ci(session)
    session.run("python", "-m", "booktools.stage", "vendor")
    shutil.rmtree(ROOT / "build" / "book", ignore_errors=True)
    warm = _compile_beside_the_build(session)
    try:
        session.run("jupyter-book", "build", "build/book-src", "--path-output", "build/book",
                    "--builder", "html", "-W", "--keep-going")  # fmt: skip
    finally:
        if warm.wait() != 0:
            session.log("(the bytecode warm-up beside the build failed; the build did not need it)")
    session.run(
        "pytest",
        "-p",
        "no:cacheprovider",
        "book_tests/test_html_offline.py",
        "book_tests/test_reader_view.py",
        "--html-dir",
        str(HTML),
    )
    # every page in headless Chromium (Debian's chromium and chromium-driver, see .ci/run);
    # screenshots, the printed chapter and summary.txt land in build/book/browser-check
    session.run(
        "pytest",
        "-s",
        "-p",
        "no:cacheprovider",
        "book_tests/test_browser.py",
        "--html-dir",
        str(HTML),
        "--durations=3",
    )
    session.log(f"the book is at {HTML / 'index.html'}")


# what the API pages' autodoc imports, late in the build
_AUTODOC_IMPORTS = (
    "import shimmylib, shimmylib.continuation, shimmylib.atlases, shimmylib.symbolic, sympy, "
    "pandas, matplotlib.pyplot, scipy.sparse.linalg, scipy.integrate, sqlalchemy, IPython"
)


def _compile_beside_the_build(session: nox.Session) -> subprocess.Popen:
    """Import, on the other core, what the single-threaded build imports late.

    In the session's fresh environment every first import compiles its bytecode: 7 s
    of the build's 23 s. Imported beside it, that is done by the time autodoc gets
    there (23.1 -> 19.6 s). Nothing depends on it: the build imports what it needs.
    """
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return subprocess.Popen(
        [str(Path(session.bin) / "python"), "-P", "-c", _AUTODOC_IMPORTS],  # -P: the installed copy
        cwd=ROOT, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )  # fmt: skip


def _is_fresh() -> bool:
    """Staged notebooks executed from the current sources? (booktools.stage is stdlib only.)"""
    import sys

    sys.path.insert(0, str(ROOT))
    from booktools.stage import is_fresh

    return is_fresh()
