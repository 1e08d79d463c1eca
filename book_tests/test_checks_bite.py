"""The book's comparisons bite: a perturbed parameter fails a page.

Independent of the staged book (a copy of one page runs on a copy of the data), so
it runs beside the notebooks, on whichever worker is free (``nox -s notebooks``).
"""

import shutil
from pathlib import Path

import pytest

from booktools.execute import NotebookFailed, execute_notebook
from shimmylib.parameters import data_dir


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
