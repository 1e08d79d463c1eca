"""The built HTML loads nothing from outside (no CDN scripts, styles or fonts)."""

from booktools.offline import external_loads_in_tree


def test_no_external_loads(html_dir):
    bad = external_loads_in_tree(html_dir)
    assert not bad, "external loads in the built book:\n" + "\n".join(
        f"{f}: {u}" for f, urls in bad.items() for u in urls
    )


def test_local_assets_present(html_dir):
    static = html_dir / "_static"
    for rel in ("mathjax/tex-mml-chtml.js", "require.js", "html-manager/embed-amd.js"):
        assert (static / rel).is_file(), rel
    page = (html_dir / "intro.html").read_text()
    assert "_static/mathjax/tex-mml-chtml.js" in page


def test_every_page_with_math_uses_local_mathjax(html_dir):
    for page in html_dir.rglob("*.html"):
        text = page.read_text(encoding="utf-8", errors="replace")
        if "tex-chtml" in text:
            assert "cdn.jsdelivr" not in text, page
