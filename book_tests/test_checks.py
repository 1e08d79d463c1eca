"""The book's comparisons bite: a perturbed parameter fails a page, and the
scorecard accounts for every check the pages recorded.

Runs after the notebooks of the staged book were executed (``nox -s notebooks``).
"""

import shutil
from pathlib import Path

import nbformat
import pytest

from booktools.execute import NotebookFailed, execute_notebook
from booktools.stage import STAGE
from shimmylib.parameters import data_dir
from shimmylib.thesis import compare


def test_a_perturbed_relaxation_length_fails_its_page(tmp_path, monkeypatch):
    # the Magic Formula relaxation length (Table II.3: 0.483 m) up by 5 %, in a
    # copy of the data; the chapter 4 page must fail on a check, not run through
    data = tmp_path / "data"
    shutil.copytree(data_dir(), data)
    table = data / "parameters" / "table_II_3.csv"
    text = table.read_text(encoding="utf-8")
    assert "\nsigma_mf,0.483," in text
    table.write_text(text.replace("\nsigma_mf,0.483,", f"\nsigma_mf,{0.483 * 1.05:.5f},"))
    page = tmp_path / "book" / "ch4" / "nonlinear-models.ipynb"
    page.parent.mkdir(parents=True)
    shutil.copy(Path(__file__).parents[1] / "book" / "ch4" / "nonlinear-models.ipynb", page)
    monkeypatch.setenv("SHIMMYLIB_DATA", str(data))
    monkeypatch.setenv("SHIMMYLIB_CHECKS", str(tmp_path / "checks"))
    with pytest.raises(NotebookFailed, match="ClaimFailed") as e:
        execute_notebook(page)
    assert "mf-sigma-4kN" in str(e.value)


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
