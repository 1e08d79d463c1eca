"""From sympy expressions to plain numpy code, cached on disk.

Three pieces:

* :func:`reverse_gradient` differentiates a set of expressions through their
  common-subexpression graph (reverse-mode automatic differentiation on the
  ``sympy.cse`` form). The Magic Formula with turn slip has hundreds of shared
  intermediates; differentiating the expanded tree with ``sympy.diff`` takes
  tens of seconds, the graph takes well under one.
* :func:`render_function` prints a :class:`Program` (assignments, then output
  arrays) as the source of one numpy function ``name(X, P)``. ``X`` holds
  states (first axis) and may carry any trailing batch shape; ``P`` is a 1-D
  vector of parameter values. Outputs are arrays of shape ``out_shape + batch``.
* :func:`load_module` keeps generated modules in a cache folder under a hash
  key. The folder is ``$SHIMMYLIB_CACHE`` if set, else ``~/.cache/shimmylib``;
  a fresh environment regenerates on first use.

The cache checks itself. Each file records its key in the first line and ends
with a trailer line, written last, holding the SHA-256 of everything above it.
A file that is empty, truncated, edited, generated for another key, or fails to
import is regenerated with one :class:`CacheWarning` naming the file and the
reason; the bytes that were checked are the bytes that run. Writes are atomic
(a temporary file in the same folder, then :func:`os.replace`): a process
killed while generating leaves no file under the final name, and two processes
filling the cache at once each end up with a complete file. Files are written
with mode 0644 whatever the umask, so a cache can be shared by a team. When the
folder cannot be created or written, the code is generated anyway and used from
memory, with one :class:`CacheWarning` per folder and process.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import linecache
import os
import re
import sys
import tempfile
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import CodeType, ModuleType

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

__all__ = [
    "CODEGEN_VERSION",
    "CacheWarning",
    "Program",
    "cache_dir",
    "load_module",
    "render_function",
    "reverse_gradient",
    "source_hash",
]

#: bump when the printed code changes meaning; part of every cache key
CODEGEN_VERSION = "1"


class RSqrt0(sp.Function):
    """``1/sqrt(x)`` for ``x > 0`` and 0 at ``x = 0``.

    Stands for the derivative factor of ``sqrt`` inside generated gradients:
    the derivative of ``c * sqrt(|phi|)`` at ``phi = 0`` is ``0 * inf`` when
    ``c = 0`` (the thesis tyre has p_Dyphi4 = 0); it is taken as 0.
    """

    nargs = 1


class _Printer(NumPyPrinter):
    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": True, "allow_unknown_functions": False})

    def _print_RSqrt0(self, expr: sp.Expr) -> str:
        a = self._print(expr.args[0])
        return f"_rsqrt0({a})"

    def _print_Abs(self, expr: sp.Expr) -> str:
        return f"numpy.abs({self._print(expr.args[0])})"

    def _print_sign(self, expr: sp.Expr) -> str:
        return f"numpy.sign({self._print(expr.args[0])})"


_PRINTER = _Printer()


def _print(expr: sp.Expr) -> str:
    return _PRINTER.doprint(expr)


@dataclass
class Program:
    """Straight-line code: ``assignments`` then ``outputs``.

    Attributes
    ----------
    assignments : list of (Symbol, Expr)
        Intermediates in evaluation order.
    outputs : dict name -> (shape, {index: Expr})
        Arrays to return, sparse: entries not given are zero.
    """

    assignments: list[tuple[sp.Symbol, sp.Expr]] = field(default_factory=list)
    outputs: dict[str, tuple[tuple[int, ...], dict[tuple[int, ...], sp.Expr]]] = field(
        default_factory=dict
    )


def dense_program(arrays: Mapping[str, sp.Matrix | Sequence], prefix: str = "c") -> Program:
    """A :class:`Program` for several arrays with their shared subexpressions.

    ``arrays`` maps an output name to a sympy Matrix (2-D) or a flat sequence
    of expressions (1-D).
    """
    flat: list[sp.Expr] = []
    layout: list[tuple[str, tuple[int, ...], tuple[int, ...]]] = []
    shapes: dict[str, tuple[int, ...]] = {}
    for name, arr in arrays.items():
        if isinstance(arr, sp.MatrixBase):
            shape = (arr.rows, arr.cols)
            items = [((i, j), arr[i, j]) for i in range(arr.rows) for j in range(arr.cols)]
        else:
            arr = list(arr)
            shape = (len(arr),)
            items = [((i,), e) for i, e in enumerate(arr)]
        shapes[name] = shape
        for idx, e in items:
            e = sp.sympify(e)
            if e != 0:
                flat.append(e)
                layout.append((name, shape, idx))
    reps, reds = sp.cse(flat, symbols=sp.numbered_symbols(f"_{prefix}", real=True), order="none")
    prog = Program(assignments=list(reps))
    prog.outputs = {name: (shape, {}) for name, shape in shapes.items()}
    for (name, _shape, idx), e in zip(layout, reds, strict=True):
        prog.outputs[name][1][idx] = e
    return prog


def reverse_gradient(
    exprs: Sequence[sp.Expr], wrt: Sequence[sp.Symbol], prefix: str = "g"
) -> tuple[Program, list[list[sp.Expr]]]:
    """Values and exact gradients of ``exprs`` with respect to ``wrt``.

    The expressions are first reduced to their common-subexpression graph;
    each gradient is then accumulated backwards through the graph (reverse
    mode), one small ``diff`` per edge.

    Returns
    -------
    program : Program
        Assignments that compute every intermediate and adjoint.
    (values, grads) : the value expressions (``len(exprs)``) and a nested list
        ``grads[k][j] = d exprs[k] / d wrt[j]`` in terms of the assignments.
    """
    reps, reds = sp.cse(
        list(exprs), symbols=sp.numbered_symbols(f"_{prefix}v", real=True), order="none"
    )
    rep_syms = [s for s, _ in reps]
    rep_set = set(rep_syms)
    wrt = list(wrt)
    wrt_set = set(wrt)
    assignments: list[tuple[sp.Symbol, sp.Expr]] = list(reps)
    grads: list[list[sp.Expr]] = []
    adj_names = sp.numbered_symbols(f"_{prefix}a", real=True)

    def parts(e: sp.Expr) -> dict[sp.Symbol, sp.Expr]:
        out = {}
        for s in e.free_symbols:
            if s in rep_set or s in wrt_set:
                d = _safe_diff(e, s)
                if d != 0:
                    out[s] = d
        return out

    node_parts = {s: parts(e) for s, e in reps}
    for red in reds:
        contrib: dict[sp.Symbol, list[sp.Expr]] = {}
        for s, d in parts(red).items():
            contrib.setdefault(s, []).append(d)
        for s in reversed(rep_syms):
            terms = contrib.pop(s, None)
            if not terms:
                continue
            a = next(adj_names)
            assignments.append((a, sp.Add(*terms)))
            for u, d in node_parts[s].items():
                contrib.setdefault(u, []).append(a * d)
        grads.append([sp.Add(*contrib.get(v, [])) for v in wrt])
    return Program(assignments=assignments), [list(reds), *grads]


def _safe_diff(e: sp.Expr, s: sp.Symbol) -> sp.Expr:
    d = sp.diff(e, s)
    # 1/sqrt(u) from d sqrt(u): 0 where u = 0 (see RSqrt0)
    return d.replace(
        lambda x: isinstance(x, sp.Pow) and x.exp == sp.Rational(-1, 2) and not x.base.is_positive,
        lambda x: RSqrt0(x.base),
    )


def render_function(
    name: str,
    states: Sequence[sp.Symbol],
    params: Sequence[sp.Symbol],
    program: Program,
    doc: str = "",
    batch_from: str = "X",
) -> str:
    """Source text of ``def name(X, P)`` that evaluates ``program``.

    ``X[i]`` is bound to ``states[i]`` and ``P[j]`` to ``params[j]``. Returns
    a tuple of the program's outputs in their insertion order (a single array
    when there is one). Output arrays have shape ``out_shape + X.shape[1:]``.
    """
    used: set[sp.Symbol] = set()
    for _, e in program.assignments:
        used |= e.free_symbols
    for _shape, entries in program.outputs.values():
        for e in entries.values():
            used |= sp.sympify(e).free_symbols
    lines = [f"def {name}(X, P):"]
    if doc:
        lines.append(f'    """{doc}"""')
    for i, s in enumerate(states):
        if s in used:
            lines.append(f"    {_print(s)} = X[{i}]")
    for j, s in enumerate(params):
        if s in used:
            lines.append(f"    {_print(s)} = P[{j}]")
    lines.append(f"    _shape = numpy.shape({batch_from})[1:]" if batch_from else "    _shape = ()")
    for s, e in program.assignments:
        lines.append(f"    {_print(s)} = {_print(e)}")
    names = []
    for oname, (shape, entries) in program.outputs.items():
        var = f"_out_{oname}"
        names.append(var)
        lines.append(f"    {var} = numpy.zeros({tuple(shape)!r} + _shape)")
        for idx, e in sorted(entries.items()):
            ix = ", ".join(str(i) for i in idx)
            lines.append(f"    {var}[{ix}] = {_print(e)}")
    lines.append(f"    return {', '.join(names)}" + ("," if len(names) == 1 else ""))
    return "\n".join(lines) + "\n"


MODULE_HEADER = '''"""Generated by shimmylib.symbolic.codegen; do not edit (key {key})."""

import math

import numpy


def _rsqrt0(x):
    if numpy.ndim(x) == 0:
        return 1.0 / math.sqrt(x) if x > 0 else 0.0
    x = numpy.asarray(x, dtype=float)
    return numpy.where(x > 0, 1.0 / numpy.sqrt(numpy.where(x > 0, x, 1.0)), 0.0)

'''


def cache_dir() -> Path:
    """The folder of generated code: ``$SHIMMYLIB_CACHE`` or ``~/.cache/shimmylib``."""
    env = os.environ.get("SHIMMYLIB_CACHE")
    base = Path(env) if env else Path.home() / ".cache" / "shimmylib"
    return base / f"codegen-v{CODEGEN_VERSION}"


def source_hash(parts: Iterable[str | bytes]) -> str:
    """SHA-256 hex digest of the given strings (model spec, module sources, versions)."""
    h = hashlib.sha256()
    h.update(CODEGEN_VERSION.encode())
    h.update(sp.__version__.encode())
    for part in parts:
        h.update(part.encode() if isinstance(part, str) else part)
        h.update(b"\0")
    return h.hexdigest()


class CacheWarning(UserWarning):
    """The code cache could not be used as it was.

    Emitted once for each cache file that is regenerated because it is empty,
    truncated, edited, generated for another model (key), unreadable or fails
    to import, naming the file and the reason; and once per process for a cache
    folder that cannot be created or written, in which case the generated code
    is used from memory (set ``$SHIMMYLIB_CACHE`` to a writable folder). The
    results are correct either way; silence it with
    ``warnings.simplefilter("ignore", CacheWarning)``.
    """


# first line of MODULE_HEADER; the key is hex in practice, any text without ")" is accepted
_KEY_LINE = re.compile(
    r'"""Generated by shimmylib\.symbolic\.codegen; do not edit \(key ([^)\n]*)\)\."""\n'
)
_TRAILER = "# shimmylib codegen: end of file, sha256 {digest}\n"
_TRAILER_LINE = re.compile(rb"# shimmylib codegen: end of file, sha256 ([0-9a-f]{64})\n")

_LOADED: dict[str, ModuleType] = {}
#: cache folders already reported as not writable (one warning per folder and process)
_UNWRITABLE: set[Path] = set()


def _seal(text: str) -> bytes:
    """``text`` as stored in the cache: UTF-8, then a last line with the SHA-256 of the rest."""
    body = text.encode("utf-8")
    if not body.endswith(b"\n"):
        body += b"\n"
    return body + _TRAILER.format(digest=hashlib.sha256(body).hexdigest()).encode("ascii")


def _unseal(data: bytes, key: str) -> tuple[str | None, str]:
    """The source in a cache file's bytes if they are sound and made for ``key``.

    Returns
    -------
    (source, reason) : ``(text, "")`` for a sound file, else ``(None, why)``
        with ``why`` completing the sentence "<file> ...".
    """
    if not data:
        return None, "is empty"
    # the trailer is written last, so a file cut short anywhere has none
    cut = data.rfind(b"\n", 0, len(data) - 1) + 1
    body, last = data[:cut], data[cut:]
    sealed = _TRAILER_LINE.fullmatch(last)
    if sealed is None:
        return None, "is truncated or incomplete (no end-of-file line)"
    if hashlib.sha256(body).hexdigest() != sealed.group(1).decode("ascii"):
        return None, "was edited or damaged (its content does not match the hash in its last line)"
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError:  # only a hand-made file with a matching hash gets here
        return None, "is not UTF-8 text"
    head = _KEY_LINE.match(text)
    if head is None:
        return None, "has no cache key in its first line"
    if head.group(1) != key:
        return None, (
            f"was generated for another model (key {head.group(1)[:16]}, expected {key[:16]})"
        )
    return text, ""


def _execute(modname: str, code: CodeType, filename: str | None) -> ModuleType:
    """A new module ``modname`` holding the result of running ``code``."""
    spec = importlib.util.spec_from_loader(modname, loader=None, origin=filename)
    assert spec is not None
    module = importlib.util.module_from_spec(spec)
    if filename is not None:
        module.__file__ = filename
    exec(code, module.__dict__)
    return module


def _write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder.

    :func:`os.replace` is atomic: readers, and a process killed meanwhile, see
    the old file or the complete new one, never part of it. There is no fsync:
    a file cut short by a power failure fails :func:`_unseal` and is regenerated.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}_", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        # mkstemp makes 0600, which breaks a cache shared by a team; 0644 whatever the umask.
        # Some file systems (SMB, FAT) refuse chmod: the file is good all the same.
        with contextlib.suppress(OSError):
            os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def load_module(stem: str, key: str, build: Callable[[], str]) -> tuple[ModuleType, bool]:
    """The generated module ``stem`` for ``key``, building and caching it when missing.

    A cache file is used only if it is complete, unedited and recorded for
    ``key`` (see the module docstring); otherwise it is regenerated.

    Parameters
    ----------
    stem : str
        Readable file name prefix (model name).
    key : str
        Hash of everything the generated code depends on.
    build : callable
        Returns the module body (functions) when the cache has no usable file for key.

    Returns
    -------
    (module, generated) : the imported module and whether it was generated now.

    Warns
    -----
    CacheWarning
        When the cache file is regenerated because it was unusable (with the
        file and the reason), or when the cache folder cannot be written and
        the module is kept in memory only (once per folder and process).
    """
    modname = f"_shimmylib_gen_{stem}_{key[:16]}"
    if modname in _LOADED:
        return _LOADED[modname], False
    folder = cache_dir()
    path = folder / f"{stem}_{key[:16]}.py"
    reason = ""
    try:
        data = path.read_bytes()
    except (FileNotFoundError, NotADirectoryError):  # first run, or no folder: not news
        pass
    except OSError as exc:
        reason = f"cannot be read ({exc})"
    else:
        text, reason = _unseal(data, key)
        if text is not None:
            # run the bytes that were checked, not a second read of the file
            try:
                module = _execute(modname, compile(text, str(path), "exec"), str(path))
            except Exception as exc:
                reason = f"fails to import ({type(exc).__name__}: {exc})"
            else:
                return _register(modname, module), False
    if reason:
        warnings.warn(
            f"shimmylib code cache: {path} {reason}; regenerating it", CacheWarning, stacklevel=2
        )
    text = MODULE_HEADER.format(key=key) + build()
    # compiled before writing, so that a broken build raises here and never reaches the cache
    code = compile(text, str(path), "exec")
    filename: str | None = str(path)
    try:
        _write_atomic(path, _seal(text))
    except OSError as exc:
        if folder not in _UNWRITABLE:
            _UNWRITABLE.add(folder)
            warnings.warn(
                f"shimmylib code cache: cannot write to {folder} ({exc}); the generated code "
                "is used from memory and generated again in every run. Set SHIMMYLIB_CACHE "
                "to a writable folder to keep it.",
                CacheWarning,
                stacklevel=2,
            )
        # a name linecache can serve, so tracebacks and inspect still show the source
        filename = None
        name = f"<shimmylib generated {path.name}>"
        linecache.cache[name] = (len(text), None, text.splitlines(keepends=True), name)
        code = compile(text, name, "exec")
    return _register(modname, _execute(modname, code, filename)), True


def _register(modname: str, module: ModuleType) -> ModuleType:
    sys.modules[modname] = module
    _LOADED[modname] = module
    return module
