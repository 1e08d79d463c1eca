"""Options for the book's own tests (notebook execution, built HTML)."""

from pathlib import Path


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


def pytest_generate_tests(metafunc):
    if "notebook" in metafunc.fixturenames:
        from booktools.stage import STAGE, notebooks

        folder = Path(metafunc.config.getoption("--book-dir") or STAGE)
        nbs = notebooks(folder)
        if not nbs:
            raise RuntimeError(f"no notebooks found in {folder}: stage the book first")
        metafunc.parametrize("notebook", nbs, ids=[str(p.relative_to(folder)) for p in nbs])
