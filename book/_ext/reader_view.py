"""Sphinx extension: what a reader's browser needs beyond the theme's defaults.

* ``static/widgets-setup.js`` (listed in ``nb_ipywidgets_js`` of _config.yml,
  between require.js and the widget manager): the widget manager finds its
  fonts in ``_static/html-manager/``, and the math in widget labels is
  typeset by the book's MathJax 3 (ipywidgets calls the MathJax 2 API).
* ``static/reader-view.css``: displayed formulas wider than a phone screen
  scroll on their own instead of widening the page.
* The theme's colour mode defaults to ``auto``: without a default the theme
  logs a console error on a reader's first visit ("Got invalid theme mode").

The browser check (booktools/browser.py) fails on the console errors these
would otherwise cause.
"""

from pathlib import Path

STATIC = Path(__file__).parent / "static"


def _configure(app, config):
    config.html_static_path = [*config.html_static_path, str(STATIC)]
    config.html_context = {"default_mode": "auto", **(config.html_context or {})}


def setup(app):
    app.connect("config-inited", _configure)
    app.add_css_file("reader-view.css")
    return {"parallel_read_safe": True, "parallel_write_safe": True}
