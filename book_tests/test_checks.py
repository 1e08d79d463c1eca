"""The scorecard accounts for every check the pages recorded.

Runs after the notebooks of the staged book were executed (``nox -s notebooks``);
that a perturbed parameter fails its page is tested in test_checks_bite.py.
"""

from pathlib import Path

import nbformat
import pytest

from booktools.stage import STAGE
from shimmylib.thesis import compare


def _glued(nb_path: Path, name: str):
    nb = nbformat.read(nb_path, as_version=4)
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            if out.get("metadata", {}).get("scrapbook", {}).get("name") == name:
                return out["data"]["application/papermill.record/text/plain"]
    raise AssertionError(f"{nb_path.name} glues no {name!r}")


def test_the_scorecard_counts_every_recorded_check():
    card = STAGE / "scorecard.ipynb"
    if not (STAGE / "_checks").is_dir():
        pytest.fail(f"no checks recorded under {STAGE}: execute the staged notebooks first")
    records = compare.read_records(STAGE / "_checks")
    assert len(records) >= 40  # every comparison of the book is a check
    assert all(r.holds for r in records)
    assert int(_glued(card, "n_checks")) == len(records)
    pages = {r.page for r in records}
    staged = {str(p.relative_to(STAGE).with_suffix("")) for p in STAGE.rglob("*.ipynb")}
    assert pages <= staged, pages - staged
