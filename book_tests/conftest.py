"""Options for the book's own tests (notebook execution, built HTML)."""

from pathlib import Path

import pytest


def pytest_addoption(parser):
    parser.addoption(
        "--book-dir",
        default=None,
        help="staged book folder whose notebooks are executed in place (default build/book-src)",
    )
    parser.addoption("--html-dir", default=None, help="built HTML folder to check")
    parser.addoption(
        "--browser-out",
        default=None,
        help="folder for the browser check's screenshots and PDF "
        "(default: browser-check/ beside the HTML's _build folder)",
    )


@pytest.fixture(scope="session")
def html_dir(request) -> Path:
    """The built book given by ``--html-dir`` (checked to hold one)."""
    d = request.config.getoption("--html-dir")
    if d is None:
        raise RuntimeError("give --html-dir: the folder of the built book")
    d = Path(d)
    if not (d / "index.html").is_file():
        raise RuntimeError(f"{d} holds no built book (no index.html)")
    return d


# The slowest pages first, so that neither of the two workers is left with a long
# one at the end (measured in the suite, two at a time, cold, 2026-12-18, with the
# composed C model code and CVODE; the rest follow in name order).
SLOWEST = (
    "ch6/energy",
    "ch5/bistability",
    "ch6/limit-cycle",
    "ch5/hopf-and-pitchfork",
    "ch6/stability",
    "ch5/turn-slip",
    "gear/your-own-gear",
    "ch5/turn-slip-lateral",
    "ch6/beyond-one-frequency",
    "ch5/contact-patch",
    "appendices/numerical-bifurcation",
    "ch2/stability",
    "ch4/nonlinear-models",
    "beyond/tolerance-atlas",
)


def _slowest_first(folder: Path, nbs: list[Path]) -> list[Path]:
    rank = {name: i for i, name in enumerate(SLOWEST)}

    def order(p: Path) -> tuple[int, Path]:
        return rank.get(str(p.relative_to(folder).with_suffix("")), len(SLOWEST)), p

    return sorted(nbs, key=order)


def pytest_generate_tests(metafunc):
    if "notebook" in metafunc.fixturenames:
        from booktools.stage import STAGE, notebooks

        folder = Path(metafunc.config.getoption("--book-dir") or STAGE)
        nbs = _slowest_first(folder, notebooks(folder))
        if not nbs:
            raise RuntimeError(f"no notebooks found in {folder}: stage the book first")
        metafunc.parametrize("notebook", nbs, ids=[str(p.relative_to(folder)) for p in nbs])


# The perturbed-data check runs a slow page up to its failing check (15-25 s in the
# suite): it goes among the slowest pages, after this one, so that it neither starts
# beside the two slowest (and their process pools) nor is left for one worker at the end.
BITE_AFTER = "ch5/hopf-and-pitchfork"


def pytest_collection_modifyitems(config, items):
    bite = [it for it in items if it.nodeid.startswith("book_tests/test_checks_bite.py")]
    if not bite or len(bite) == len(items):
        return
    rest = [it for it in items if it not in bite]
    at = next((i + 1 for i, it in enumerate(rest) if f"[{BITE_AFTER}.ipynb]" in it.nodeid), 0)
    items[:] = rest[:at] + bite + rest[at:]
