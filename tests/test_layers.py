"""The shape of the package (shared/notes/ARCHITECTURE.md), checked on its source.

* nothing in the toolkit imports the thesis layer ``shimmylib.thesis``;
* no module reads the underscore names of another package;
* no module outside ``thesis/`` is named after a chapter;
* no import circle among the modules' top-level imports;
* the book's notebooks import public modules only.
"""

from __future__ import annotations

import ast
import functools
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "shimmylib"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {_module_name(p): p for p in sorted(PKG.rglob("*.py"))}


def _package_of(module: str) -> str:
    """The unit of privacy: ``shimmylib.<sub>`` for a subpackage, the module itself otherwise."""
    parts = module.split(".")
    if len(parts) >= 2 and (PKG / parts[1]).is_dir():
        return ".".join(parts[:2])
    return module


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    is_pkg = MODULES[module].name == "__init__.py"
    base = module.split(".")
    base = base if is_pkg else base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(module: str, top_level_only: bool) -> list[tuple[str, ast.AST]]:
    """(imported module, node) for every shimmylib import of a module."""
    tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    out = []
    for node in nodes:
        if isinstance(node, ast.Import):
            out += [(a.name, node) for a in node.names if a.name.startswith("shimmylib")]
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, node)
            if not target.startswith("shimmylib"):
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                out.append((sub if sub in MODULES else target, node))
    return out


def test_the_toolkit_never_imports_the_thesis_layer():
    bad = [
        f"{m} imports {t}"
        for m in MODULES
        if not m.startswith("shimmylib.thesis")
        for t, _ in _imports(m, top_level_only=False)
        if t.startswith("shimmylib.thesis")
    ]
    assert not bad, bad


@functools.cache  # asked once per module of the package: parse the package once
def _defined_names(package: str) -> frozenset[str]:
    """Every name a package defines: functions, classes, module and attribute assignments."""
    names: set[str] = set()
    for m, path in MODULES.items():
        if _package_of(m) != package:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                names.add(node.name)
            elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                names.add(node.id)
            elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
                names.add(node.attr)
            elif isinstance(node, ast.arg):
                names.add(node.arg)
    return frozenset(names)


def test_no_module_reads_the_underscore_names_of_another_package():
    bad = []
    for m, path in MODULES.items():
        package = _package_of(m)
        own = _defined_names(package)
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                target = _resolve(m, node)
                if target.startswith("shimmylib") and _package_of(target) != package:
                    bad += [
                        f"{m}:{node.lineno} imports {a.name} from {target}"
                        for a in node.names
                        if a.name.startswith("_") and not a.name.startswith("__")
                    ]
            elif (
                isinstance(node, ast.Attribute)
                and node.attr.startswith("_")
                and not node.attr.startswith("__")
                and node.attr not in own
                and not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"))
            ):
                # an underscore name this package never defines: another package's private
                text = ast.unparse(node)
                if not text.startswith(("me.dynamicsymbols.", "sp.", "np.")):  # third party
                    bad.append(f"{m}:{node.lineno} reads {text}")
    assert not bad, "\n".join(bad)


def test_no_module_outside_the_thesis_layer_is_named_after_a_chapter():
    chapter = re.compile(r"(^|_)(ch|chapter)\d")
    bad = [
        m
        for m in MODULES
        if not m.startswith("shimmylib.thesis") and chapter.search(m.split(".")[-1])
    ]
    assert not bad, bad


def test_no_import_circle():
    graph = {m: {t for t, _ in _imports(m, top_level_only=True) if t in MODULES} for m in MODULES}
    # a package's __init__ importing its own submodules is how packages work; skip those edges
    graph = {
        m: {t for t in ts if not (MODULES[m].name == "__init__.py" and t.startswith(m + "."))}
        for m, ts in graph.items()
    }
    state: dict[str, int] = {}
    stack: list[str] = []
    cycles = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for t in sorted(graph[m]):
            if state.get(t) == 1:
                cycles.append(stack[stack.index(t) :] + [t])
            elif t not in state:
                visit(t)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)
    assert not cycles, "\n".join(" -> ".join(c) for c in cycles)


NOTEBOOKS = sorted((ROOT / "book").rglob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: str(p.relative_to(ROOT / "book")))
def test_notebooks_import_public_modules_and_names_only(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    src = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")
    tree = ast.parse(re.sub(r"^\s*[%!].*$", "", src, flags=re.M))
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("shimmylib"):
            if any(p.startswith("_") for p in node.module.split(".")):
                bad.append(f"from {node.module}")
            bad += [f"{node.module}.{a.name}" for a in node.names if a.name.startswith("_")]
        elif isinstance(node, ast.Attribute) and node.attr.startswith("_"):
            if not node.attr.startswith("__"):
                bad.append(ast.unparse(node))
    assert not bad, bad


def test_one_registry_of_tyre_names():
    from shimmylib.energy import NONLINEAR_MODELS, STRING_MODELS
    from shimmylib.models import TYRE_MODELS
    from shimmylib.symbolic.tyre import TYRE_MODELS as LINEAR
    from shimmylib.tyres import registry
    from shimmylib.tyres.string import MODELS

    assert set(TYRE_MODELS) == set(registry.ODE_MODELS)
    assert set(LINEAR) == set(registry.ODE_MODELS) & set(registry.STRING_MODELS)
    assert MODELS == STRING_MODELS == registry.STRING_MODELS
    assert NONLINEAR_MODELS == registry.MF_MODELS
    assert set(registry.DELAYED_MODELS) == {"segel", "von_schlippe"}
