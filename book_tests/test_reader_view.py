"""What a reader meets first, checked on the notebook sources (no build needed).

Long code cells are collapsed in the HTML (``hide-input``: the code stays one
click away), the scorecard shows no code before its table, and every widget
says under it how to move it.
"""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest

BOOK = Path(__file__).resolve().parent.parent / "book"
LONG = 6  # code cells of more lines than this are collapsed
COLLAPSED = {"hide-input", "hide-cell", "remove-input", "remove-cell"}
NOTEBOOKS = sorted(p for p in BOOK.rglob("*.ipynb") if "node_modules" not in p.parts)


def _code(nb):
    return [c for c in nb.cells if c.cell_type == "code"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[str(p.relative_to(BOOK)) for p in NOTEBOOKS])
def test_long_code_cells_are_collapsed(path):
    nb = nbformat.read(path, as_version=4)
    open_long = [
        i
        for i, c in enumerate(nb.cells)
        if c.cell_type == "code"
        and len(c.source.splitlines()) > LONG
        and not COLLAPSED & set(c.metadata.get("tags", []))
    ]
    assert not open_long, f"code cells of more than {LONG} lines without hide-input: {open_long}"


def test_scorecard_leads_with_its_table():
    nb = nbformat.read(BOOK / "scorecard.ipynb", as_version=4)
    first_md = nb.cells[0]
    assert first_md.cell_type == "markdown" and len(first_md.source.splitlines()) <= 8
    table_cell = next(i for i, c in enumerate(nb.cells) if "display(Markdown(" in c.source)
    for c in nb.cells[1 : table_cell + 1]:
        assert c.cell_type == "code", "only (collapsed) code before the table"
        assert "hide-input" in c.metadata.get("tags", [])
        assert "print(" not in c.source, "nothing printed above the table"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[str(p.relative_to(BOOK)) for p in NOTEBOOKS])
def test_widgets_say_how_to_move_them(path):
    nb = nbformat.read(path, as_version=4)
    for i, c in enumerate(nb.cells):
        if c.cell_type == "code" and ("widgets.interact" in c.source or ".observe(" in c.source):
            note = nb.cells[i + 1] if i + 1 < len(nb.cells) else None
            assert note is not None and note.cell_type == "markdown", f"cell {i}"
            assert "jupyter lab book/" in note.source and "download" in note.source, f"cell {i}"
