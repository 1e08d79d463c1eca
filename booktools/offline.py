"""Find anything in built HTML that would be fetched from outside."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path

__all__ = ["external_loads", "external_loads_in_tree"]

_EXTERNAL = re.compile(r"^\s*(https?:)?//", re.I)
_CSS_URL = re.compile(r"""url\(\s*['"]?\s*((?:https?:)?//[^'")\s]+)""", re.I)
_SCRIPT_ASSET = re.compile(
    r"""['"]((?:https?:)?//[^'"\s]+\.(?:js|mjs|css|woff2?|ttf|otf|eot))(?:\?[^'"]*)?['"]""", re.I
)
_CSS_IMPORT = re.compile(r"""@import\s+['"]((?:https?:)?//[^'"]+)""", re.I)


class _Loads(HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.found: list[str] = []
        self._in_style = False
        self._in_script = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag in ("script", "img", "iframe", "audio", "video", "source", "embed") and a.get("src"):
            self._check(tag, a["src"])
        if tag == "link" and a.get("href"):
            rel = (a.get("rel") or "").lower()
            if any(r in rel for r in ("stylesheet", "preload", "icon", "modulepreload", "font")):
                self._check(f"link rel={rel}", a["href"])
        for key in ("data-jupyter-widgets-cdn", "data-require"):
            if a.get(key):
                self._check(f"{tag} {key}", a[key])
        if a.get("style"):
            self._css(tag, a["style"])
        self._in_style = tag == "style"
        self._in_script = tag == "script"

    def handle_endtag(self, tag):
        if tag == "style":
            self._in_style = False
        if tag == "script":
            self._in_script = False

    def handle_data(self, data):
        if self._in_style:
            self._css("style", data)
        elif self._in_script:
            # an inline script that names an asset on a CDN will fetch it
            for m in _SCRIPT_ASSET.finditer(data):
                self.found.append(f"inline script: {m.group(1)}")

    def _css(self, where, text):
        for m in _CSS_URL.finditer(text):
            self.found.append(f"{where}: url({m.group(1)})")
        for m in _CSS_IMPORT.finditer(text):
            self.found.append(f"{where}: @import {m.group(1)}")

    def _check(self, what, url):
        if _EXTERNAL.match(url):
            self.found.append(f"{what}: {url}")


def external_loads(html: str) -> list[str]:
    """Scripts, stylesheets, fonts and media in ``html`` that load from http(s)."""
    p = _Loads()
    p.feed(html)
    return p.found


def external_loads_in_tree(root: str | Path) -> dict[str, list[str]]:
    """Every .html and .css file below ``root`` with external loads."""
    root = Path(root)
    bad: dict[str, list[str]] = {}
    for f in sorted(root.rglob("*")):
        if f.suffix == ".html":
            found = external_loads(f.read_text(encoding="utf-8", errors="replace"))
        elif f.suffix == ".css":
            text = f.read_text(encoding="utf-8", errors="replace")
            found = [m.group(1) for m in _CSS_URL.finditer(text)]
            found += [m.group(1) for m in _CSS_IMPORT.finditer(text)]
        else:
            continue
        if found:
            bad[str(f.relative_to(root))] = found
    return bad
