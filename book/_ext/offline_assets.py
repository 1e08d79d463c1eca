"""Sphinx extension: keep the built book free of CDN references.

sphinx-thebe (always loaded by Jupyter Book 1) writes the address of its
JavaScript bundle on a CDN into every page, to fetch it if a reader starts a
live kernel. This book has no live kernel (see the introduction), so sphinx-thebe's
event handlers are removed and nothing of it reaches the pages.
"""


def _drop_thebe_listeners(app):
    for event, listeners in app.events.listeners.items():
        app.events.listeners[event] = [
            listener
            for listener in listeners
            if getattr(listener.handler, "__module__", "") != "sphinx_thebe"
        ]


def setup(app):
    app.connect("builder-inited", _drop_thebe_listeners, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
