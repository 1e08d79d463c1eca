"""The book's prose quotes computed numbers through myst-nb glue, never typed.

A sentence that speaks of the book's own result ("we find", "ours", "computed",
...) and carries a number with a unit must take that number from the
computation (``{glue:text}``); typed numbers are allowed there only when they
are the thesis's printed values (data/thesis_values.csv) or inputs of the
computation (the parameter tables of data/parameters, and numbers typed in the
page's own code cells), in any of the units the book writes them in.
"""

import csv
import re
from pathlib import Path

import nbformat
import pytest

from shimmylib.parameters import data_dir
from shimmylib.thesis import compare

BOOK = Path(__file__).resolve().parents[1] / "book"
TRIGGER = re.compile(
    r"\b(we|ours?|computed?|computation|the solver|solved|found|finds?|gives?|obtained|"
    r"the book'?s?|this page|here)\b",
    re.IGNORECASE,
)
UNIT = r"(mm|cm|m|km/h|m/s|Hz|ms|s|kN|N|N m|Nm|kNm/rad|deg|°|%|J|rad/s|rad/m|rad)"
NUMBER = re.compile(r"(?<![\w.{`$])(-?\d+(?:[ ,]\d{3})*(?:\.\d+)?)\s?" + UNIT + r"(?![\w/])")
# spans that are not typed prose numbers: glue roles, inline code, math, links
STRIP = re.compile(r"\{glue:?\w*\}`[^`]*`|`[^`]*`|\$\$.*?\$\$|\$[^$]*\$|\]\([^)]*\)", re.S)
SCALES = (1.0, 1e3, 1e-3, 3.6, 1 / 3.6, 100.0, 180 / 3.141592653589793)


def _known_values() -> list[float]:
    vals = [v.value for v in compare.printed_values().values()]
    for f in (data_dir() / "parameters").glob("*.csv"):
        with f.open(newline="", encoding="utf-8") as fh:
            for row in csv.reader(ln for ln in fh if not ln.startswith("#")):
                for cell in row[1:2]:
                    try:
                        vals.append(float(cell))
                    except ValueError:
                        pass
    return vals


# definitions, not results: the 63.2 % (1 - 1/e) of a relaxation length
CONSTANTS = [1 - 2.718281828459045**-1]
KNOWN = _known_values() + CONSTANTS


def _is_known(text: str, inputs: tuple[float, ...] = ()) -> bool:
    x = float(text.replace(",", "").replace(" ", ""))
    digits = len(text.split(".")[1]) if "." in text else 0
    tol = 0.5 * 10.0**-digits
    return any(abs(x - s * v) <= tol * (1 + 1e-9) for v in (*KNOWN, *inputs) for s in SCALES)


def _code_literals(nb_path: Path) -> tuple[float, ...]:
    """Numbers typed in the page's code: settings of the computation, not results."""
    nb = nbformat.read(nb_path, as_version=4)
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    return tuple(float(m) for m in re.findall(r"(?<![\w.])\d+\.?\d*(?:e-?\d+)?", code))


def _sentences(nb_path: Path):
    nb = nbformat.read(nb_path, as_version=4)
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "markdown":
            continue
        text = STRIP.sub(" ", cell.source)
        for s in re.split(r"(?<=[.!?])\s+|\n\s*\n", text):
            yield i, " ".join(s.split())


PAGES = sorted(
    p for p in BOOK.rglob("*.ipynb") if not {"_build", "node_modules", "_checks"} & set(p.parts)
)


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(BOOK)) for p in PAGES])
def test_no_typed_computed_numbers(page):
    typed = []
    inputs = _code_literals(page)
    for i, s in _sentences(page):
        if not TRIGGER.search(s):
            continue
        for m in NUMBER.finditer(s):
            if not _is_known(m.group(1), inputs):
                typed.append(f"cell {i}: {m.group(0)!r} in: {s[:160]}")
    assert not typed, "typed numbers where the computation should speak:\n" + "\n".join(typed)


def test_the_scan_finds_a_typed_result_and_spares_glue_and_thesis_values():
    hits = lambda s: [m.group(0) for m in NUMBER.finditer(STRIP.sub(" ", s))]  # noqa: E731
    assert hits("we find the Hopf point at 37.62 mm") == ["37.62 mm"]
    assert hits("we find {glue:text}`e_h:.2f` mm") == []
    assert _is_known("483") and _is_known("0.483")  # sigma = 0.483 m, in mm or m
    assert not _is_known("37.63")
