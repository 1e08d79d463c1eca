"""Write book/_toc.yml from the chapter order below, listing only committed pages.

A chapter's first existing page is the chapter; the rest are its sections.
Run after adding a notebook: ``python tools/make_toc.py``.
"""

import subprocess
from pathlib import Path

BOOK = Path(__file__).resolve().parent.parent / "book"

PARTS = {
    "The thesis, chapter by chapter": [
        ["ch2/string-models", "ch2/stability"],
        ["ch3/energy-flow"],
        ["ch4/nonlinear-models", "ch4/rigid-ring"],
        [
            "ch5/hopf-and-pitchfork",
            "ch5/contact-patch",
            "ch5/turn-slip",
            "ch5/turn-slip-lateral",
            "ch5/bistability",
        ],
        [
            "ch6/frequency-response",
            "ch6/energy",
            "ch6/modes",
            "ch6/stability",
            "ch6/limit-cycle",
            "ch6/beyond-one-frequency",
            "ch6/limit-cycles",
        ],
        ["conclusions"],
        ["scorecard"],
    ],
    "Your own gear": [
        ["gear/your-own-gear"],
    ],
    "Appendices": [
        ["appendices/magic-formula"],
        ["appendices/parameters"],
        ["appendices/numerical-bifurcation"],
    ],
    "Reference": [
        [
            "api/index",
            "api/parameters",
            "api/tyres",
            "api/models",
            "api/studies",
            "api/gear",
            "api/continuation",
        ],
    ],
}


def _tracked() -> set[str]:
    out = subprocess.run(["git", "ls-files"], cwd=BOOK, capture_output=True, text=True, check=True)
    return set(out.stdout.split())


TRACKED = _tracked()


def _exists(page: str) -> bool:
    """Only pages committed to git: the toc must not name a file a clean clone lacks."""
    return any(f"{page}{ext}" in TRACKED for ext in (".ipynb", ".md"))


def toc() -> str:
    lines = ["format: jb-book", "root: intro", "parts:"]
    for caption, chapters in PARTS.items():
        lines += [f"  - caption: {caption}", "    chapters:"]
        for pages in chapters:
            pages = [p for p in pages if _exists(p)]
            if not pages:
                continue
            lines.append(f"      - file: {pages[0]}")
            if pages[1:]:
                lines.append("        sections:")
                lines += [f"          - file: {p}" for p in pages[1:]]
    return "\n".join(lines) + "\n"


def unlisted() -> list[str]:
    """Committed pages that the chapter order above does not name."""
    listed = {p for chapters in PARTS.values() for pages in chapters for p in pages} | {"intro"}
    pages = {t.rsplit(".", 1)[0] for t in TRACKED if t.endswith((".ipynb", ".md"))}
    return sorted(pages - listed)


if __name__ == "__main__":
    (BOOK / "_toc.yml").write_text(toc())
    print(toc())
    if unlisted():
        raise SystemExit(f"pages not in the chapter order of tools/make_toc.py: {unlisted()}")
