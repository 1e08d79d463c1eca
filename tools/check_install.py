"""Check that the installed shimmylib (not a checkout) carries its data files.

Run from outside the source tree: ``python tools/check_install.py``.
"""

import shimmylib

folder = shimmylib.parameters.data_dir()
if "_data" not in str(folder):
    raise SystemExit(f"shimmylib reads its data from {folder}, not from the installed package")
p = shimmylib.load_parameters()
print(f"installed shimmylib {shimmylib.__version__} ({folder}): {len(p)} parameters")
