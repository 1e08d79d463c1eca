"""Execute every notebook of the staged book; a cell that raises fails its test.

The executed copy (outputs and widget state) replaces the staged notebook, so
that the book build that follows uses it without executing anything again.
"""

from booktools.execute import execute_notebook


def test_notebook_executes(notebook):
    seconds = execute_notebook(notebook, out=notebook)
    print(f"{notebook.name}: {seconds:.1f} s")
