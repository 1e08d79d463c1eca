"""Stage the book for building: a copy of book/ with vendored browser assets.

``nox -s notebooks`` executes the staged notebooks in place; ``nox -s book``
builds the HTML from the staged copy. A stamp (a hash of the book sources, the
library and the data) records which sources the executed copies come from, so
the book build reuses them only when nothing has changed since.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BOOK = ROOT / "book"
STAGE = ROOT / "build" / "book-src"
STAMP = ".executed-stamp"
STAGED = ".staged-hash"
# _checks: what executed pages recorded (shimmylib.thesis.compare), never a source
_SKIP = {"_build", "node_modules", ".ipynb_checkpoints", "__pycache__", "_vendor", "_checks"}

# npm package file -> path below the staged _vendor folder (served as _static/...)
VENDOR = {
    "mathjax/es5": "mathjax",
    "requirejs/require.js": "require.js",
    "@jupyter-widgets/html-manager/dist": "html-manager",
}


def _files(folder: Path):
    """The files below ``folder``, sorted, without descending into _SKIP folders
    (node_modules holds thousands of files, and ``npm ci`` may be rewriting it)."""
    found = []
    for top, dirs, files in os.walk(folder):
        dirs[:] = [d for d in dirs if d not in _SKIP]
        found += [Path(top, f) for f in files]
    yield from (f for f in sorted(found) if f.is_file())  # no broken links or sockets


def source_hash() -> str:
    """Hash of everything an executed notebook depends on."""
    h = hashlib.sha256()
    for folder in (BOOK, ROOT / "shimmylib", ROOT / "data"):
        for f in _files(folder):
            if f.suffix in (".pyc",):
                continue
            h.update(str(f.relative_to(ROOT)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def stage(dst: Path = STAGE) -> Path:
    """Copy book/ to ``dst`` (fresh), remembering the hash of the sources."""
    digest = source_hash()
    if dst.exists():
        shutil.rmtree(dst)
    for f in _files(BOOK):
        target = dst / f.relative_to(BOOK)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(f, target)
    (dst / STAGED).write_text(digest)
    return dst


def vendor(dst: Path = STAGE) -> Path:
    """Copy the npm browser assets into the staged book's _vendor folder."""
    modules = BOOK / "node_modules"
    if not modules.is_dir():
        raise SystemExit(f"{modules} is missing: run `npm ci` in {BOOK} first")
    vendor = dst / "_vendor"
    if vendor.exists():
        shutil.rmtree(vendor)
    for src, name in VENDOR.items():
        s = modules / src
        if s.is_dir():
            shutil.copytree(s, vendor / name, ignore=shutil.ignore_patterns("*.map"))
        else:
            vendor.mkdir(parents=True, exist_ok=True)
            shutil.copy2(s, vendor / name)
    return vendor


def notebooks(dst: Path = STAGE) -> list[Path]:
    """The notebooks of a staged book."""
    return sorted(p for p in dst.rglob("*.ipynb") if not (_SKIP & set(p.parts)))


def write_stamp(dst: Path = STAGE) -> None:
    """Mark the staged notebooks as executed from the sources they were staged from."""
    (dst / STAMP).write_text((dst / STAGED).read_text())


def is_fresh(dst: Path = STAGE) -> bool:
    """True if ``dst`` holds executed notebooks of the current sources."""
    stamp = dst / STAMP
    return stamp.is_file() and stamp.read_text() == source_hash()


if __name__ == "__main__":
    import sys

    cmd = sys.argv[1] if len(sys.argv) > 1 else ""
    if cmd == "stage":
        print(stage())
    elif cmd == "vendor":
        print(vendor())
    elif cmd == "stamp":
        write_stamp()
    elif cmd == "fresh":
        raise SystemExit(0 if is_fresh() else 1)
    else:
        raise SystemExit("usage: python -m booktools.stage stage|vendor|stamp|fresh")
