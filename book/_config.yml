# Jupyter Book 1 configuration. Build with `nox -s book` (see README.md).
title: "shimmylib: tyre models for shimmy analysis"
author: "the shimmylib developers, after S. Ran (2016)"
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [_build, node_modules, _vendor, _checks, "**.ipynb_checkpoints"]

execute:
  # Notebooks are executed beforehand, once, by `nox -s notebooks`
  # (booktools.execute, which also stores widget state). The build itself
  # never executes; a stale or unexecuted copy is refused by the nox session.
  execute_notebooks: "off"
  timeout: 600
  allow_errors: false

parse:
  myst_enable_extensions: [dollarmath, amsmath, colon_fence, deflist, substitution]

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true

launch_buttons:
  notebook_interface: "jupyterlab"
  binderhub_url: ""
  colab_url: ""
  thebe: false

latex:
  latex_documents:
    targetname: shimmylib.tex

sphinx:
  # the API reference (api/*.md) is generated from the docstrings (NumPy style)
  extra_extensions:
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
  local_extensions:
    offline_assets: _ext/
    reader_view: _ext/
  config:
    # Everything the page needs in a browser is served from _static (no CDN):
    # the staged _vendor folder holds MathJax, require.js and the widget manager
    # taken from npm (book/package.json).
    html_static_path: ["_vendor"]
    mathjax_path: "mathjax/tex-mml-chtml.js"
    nb_ipywidgets_js:
      "require.js": {}
      # fonts and label math of the widget manager (see _ext/reader_view.py)
      "widgets-setup.js": {}
      "html-manager/embed-amd.js":
        # widgets outside the bundled controls would be looked up here (locally)
        data-jupyter-widgets-cdn: "_static/html-manager/"
    nb_execution_raise_on_error: true
    nb_merge_streams: true
    # text/markdown outputs (the scorecard's table) are parsed as MyST, which has
    # tables; the default, CommonMark, would print the table as one paragraph
    nb_render_markdown_format: myst
    numfig: true
    # figure headings (###) sit directly under a page title in some chapters
    suppress_warnings: ["mystnb.unknown_mime_type", "myst.header"]
    # API reference: types go into the parameter descriptions, not the signatures
    # types are in the NumPy docstrings; annotations in signatures and fields would
    # spell out numpy.typing aliases (with | runs) and widen the page on a phone
    autodoc_typehints: "none"
    autodoc_member_order: "bysource"
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
