"""The built book in a real browser (headless Chromium), page by page, as a reader sees it.

``test_every_page`` opens every page of the built book served from 127.0.0.1
and fails on what booktools.browser finds (console errors, failed or outside
requests, broken images, TeX left as text, markdown tables left as text,
widget views that did not render, content wider than a phone screen, figure
labels missing from the page the scorecard names). The other tests show that
the check bites: a tiny copy of a few built pages with one defect each.

Run after the book build (``nox -s book`` does)::

    pytest -s book_tests/test_browser.py --html-dir build/book/_build/html
"""

from __future__ import annotations

import re
import shutil
import time
from pathlib import Path

import pytest

from booktools import browser


@pytest.fixture(scope="module")
def out_dir(request, html_dir) -> Path:
    d = request.config.getoption("--browser-out")
    return Path(d) if d else html_dir.parent.parent / "browser-check"


def test_every_page(html_dir, out_dir):
    t0 = time.perf_counter()
    lines: list[str] = []
    reports = browser.check_book(html_dir, out_dir, log=lines.append)
    seconds = time.perf_counter() - t0
    lines.append(f"{len(reports)} pages checked in {seconds:.0f} s; screenshots in {out_dir}")
    (out_dir / "summary.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n" + "\n".join(lines))
    pages = {r.page for r in reports}
    assert "scorecard.html" in pages and len(pages) >= 20, sorted(pages)
    assert (out_dir / "pdf").is_dir() and any((out_dir / "pdf").glob("*.pdf"))
    bad = [r for r in reports if r.problems]
    assert not bad, "\n".join(f"{r.page}:\n  " + "\n  ".join(r.problems) for r in bad)


# ---------------------------------------------------------------- the check bites

CLEAN = "ch5/turn-slip-lateral.html"  # a small page: a table, a figure, formulas, a label
WIDGETS = "ch5/hopf-and-pitchfork.html"


def _first_label(text: str) -> str:
    m = re.search(r'id="(ran-fig-\d+-\d+)"', text)
    assert m, "the clean page carries no figure label"
    return m.group(1)


def _old_markdown_table(scorecard_html: str) -> str:
    """The scorecard as myst-nb rendered it with its default, CommonMark (no tables)."""
    from bs4 import BeautifulSoup
    from markdown_it import MarkdownIt

    soup = BeautifulSoup(scorecard_html, "html.parser")
    table = soup.find("table")
    rows = [[c.get_text(strip=True) for c in tr.find_all(["th", "td"])] for tr in table("tr")]
    md = "| " + " | ".join(rows[0]) + " |\n|" + "---|" * len(rows[0]) + "\n"
    md += "".join("| " + " | ".join(r) + " |\n" for r in rows[1:])
    table.replace_with(BeautifulSoup(MarkdownIt("commonmark").render(md), "html.parser"))
    return str(soup)


def _inject_in_text(text: str, snippet: str) -> str:
    """Put ``snippet`` after the first paragraph of the page's article."""
    i = text.index("</p>", text.index('<article class="bd-article"')) + len("</p>")
    return text[:i] + snippet + text[i:]


@pytest.fixture(scope="module")
def tiny(html_dir, tmp_path_factory) -> dict[str, Path]:
    """A few built pages, each with one defect, beside links to the real assets."""
    root = tmp_path_factory.mktemp("tiny-book")
    for d in ("_static", "_images"):
        (root / d).symlink_to((html_dir / d).resolve(), target_is_directory=True)
    shutil.copy2(html_dir / "searchindex.js", root / "searchindex.js")
    (root / "ch5").mkdir()
    clean = (html_dir / CLEAN).read_text(encoding="utf-8")
    label = _first_label(clean)
    img = re.search(r'<img [^>]*src="[^"]+"', clean).group(0)
    src = re.search(r'src="([^"]+)"', img).group(1)
    score = (html_dir / "scorecard.html").read_text(encoding="utf-8")
    wide = '<div style="width: 900px">a block wider than a phone</div>'
    pages = {
        "ch5/clean.html": clean,
        "ch5/broken-image.html": clean.replace(
            img, img.replace(src, "../_images/no-such-figure.png"), 1
        ),
        "md-table.html": _old_markdown_table(score),
        "ch5/raw-tex.html": _inject_in_text(clean, r"<p>the yaw stiffness \(k_\psi\) as text</p>"),
        "ch5/tex-error.html": _inject_in_text(
            clean, r'<p><span class="math notranslate nohighlight">\(\frac{1}\)</span></p>'
        ),
        "ch5/tex-macro.html": _inject_in_text(
            clean, r'<p><span class="math notranslate nohighlight">\(x^2 \nosuchmacro\)</span></p>'
        ),
        "ch5/outside.html": _inject_in_text(clean, '<p><img src="http://example.org/f.png"></p>'),
        "ch5/too-wide.html": _inject_in_text(clean, wide),
        # the scorecard places `label` on CLEAN: a copy of CLEAN without it
        "scorecard.html": score,
        CLEAN: clean.replace(f'id="{label}"', 'id="renamed"'),
        "ch5/widget.html": re.sub(
            r'<script type="application/vnd.jupyter.widget-state\+json">.*?</script>',
            "",
            (html_dir / WIDGETS).read_text(encoding="utf-8"),
            flags=re.S,
        ),
    }
    for name, text in pages.items():
        (root / name).write_text(text, encoding="utf-8")
    # the 390-pixel pass only where it is tested: the copy stays quick
    reports = browser.check_book(
        root, None, pages=sorted(pages), narrow={"ch5/too-wide.html"}, log=lambda s: None
    )
    return {r.page: r for r in reports} | {"_label": label}


@pytest.mark.parametrize(
    ("page", "finding"),
    [
        ("ch5/broken-image.html", "image did not load: ../_images/no-such-figure.png"),
        ("ch5/broken-image.html", "HTTP 404"),
        ("md-table.html", "markdown table left as text"),
        ("ch5/raw-tex.html", "TeX left as text"),
        ("ch5/tex-error.html", "MathJax error: 'Missing argument for \\\\frac'"),
        ("ch5/tex-macro.html", "MathJax error: 'undefined macro \\\\nosuchmacro'"),
        ("ch5/outside.html", "request off the local server: http://example.org/f.png"),
        ("ch5/too-wide.html", "at 390 px: the page scrolls sideways"),
        (CLEAN, "the scorecard places ran-fig-"),
        ("ch5/widget.html", "widget view did not render"),
    ],
)
def test_check_finds(tiny, page, finding):
    problems = tiny[page].problems
    assert any(finding in p for p in problems), problems


def test_check_passes_the_clean_copy(tiny):
    rep = tiny["ch5/clean.html"]
    assert not rep.problems, rep.problems
    assert rep.tables >= 1 and rep.figures >= 1 and rep.formulas >= 1
    assert tiny["_label"] in rep.labels
    assert not tiny["scorecard.html"].problems
