"""From sympy expressions to straight-line numpy code.

* :func:`reverse_gradient` differentiates a set of expressions through their
  common-subexpression graph (reverse-mode automatic differentiation on the
  ``sympy.cse`` form). The Magic Formula with turn slip has hundreds of shared
  intermediates; differentiating the expanded tree with ``sympy.diff`` takes
  tens of seconds, the graph takes well under one.
* :func:`render_function` prints a :class:`Program` (assignments, then output
  arrays) as the source of one numpy function ``name(X, P)``. ``X`` holds
  states (first axis) and may carry any trailing batch shape; ``P`` is a 1-D
  vector of parameter values. Outputs are arrays of shape ``out_shape + batch``.

The printed functions run below :data:`.codegen.MODULE_HEADER` (which imports
``numpy`` and ``math`` and defines ``_rsqrt0``) and are cached by
:mod:`.codegen`. This module is imported only when code is generated, so that
a model whose code is in the cache is built without sympy.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

__all__ = ["Program", "RSqrt0", "dense_program", "render_function", "reverse_gradient"]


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


# The forward graphs (_graph) and local derivatives (_safe_diff) of earlier calls are
# kept for the process (functools.cache): a model's value-and-gradient functions come in
# pairs over one graph (with and without the parameter columns), and a process's models
# share one Magic Formula (every variant the book uses, on two cores: 24.9 -> 15.6 s
# with the Lagrange route of lagrange.py); for the mctr and mct models together a few
# thousand entries, about 35 MB.


@functools.cache
def _graph(exprs: tuple, values_prefix: str) -> tuple[list, list]:
    """The common-subexpression graph of ``exprs``, its intermediates named ``values_prefix``."""
    return sp.cse(
        list(exprs), symbols=sp.numbered_symbols(f"_{values_prefix}", real=True), order="none"
    )


def reverse_gradient(
    exprs: Sequence[sp.Expr],
    wrt: Sequence[sp.Symbol],
    prefix: str = "g",
    values_prefix: str | None = None,
) -> tuple[Program, list[list[sp.Expr]]]:
    """Values and exact gradients of ``exprs`` with respect to ``wrt``.

    The expressions are first reduced to their common-subexpression graph;
    each gradient is then accumulated backwards through the graph (reverse
    mode), one small ``diff`` per edge.  The graph's intermediates are named
    ``values_prefix`` (default ``prefix + "v"``): calls over the same expressions
    with the same ``values_prefix`` reuse the graph and its derivatives.

    Returns
    -------
    program : Program
        Assignments that compute every intermediate and adjoint.
    (values, grads) : the value expressions (``len(exprs)``) and a nested list
        ``grads[k][j] = d exprs[k] / d wrt[j]`` in terms of the assignments.
    """
    reps, reds = _graph(tuple(exprs), values_prefix or f"{prefix}v")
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
    # The local derivatives repeat the nested calls of their nodes (the atan inside a
    # sin, differentiated, appears in every partial of that node): a second cse over
    # the adjoints and the gradients shares them (mctr: several times fewer operations).
    n_val = len(reps)
    adjoints = assignments[n_val:]
    flat = [e for _, e in adjoints] + [g for row in grads for g in row]
    reps2, reds2 = sp.cse(flat, symbols=sp.numbered_symbols(f"_{prefix}c", real=True), order="none")
    shared = _before_first_use(reps2, adjoints, reds2)
    k = len(adjoints)
    grads = [list(reds2[k + i * len(wrt) : k + (i + 1) * len(wrt)]) for i in range(len(grads))]
    return Program(assignments=assignments[:n_val] + shared), [list(reds), *grads]


def _before_first_use(
    reps: list[tuple[sp.Symbol, sp.Expr]],
    adjoints: list[tuple[sp.Symbol, sp.Expr]],
    reduced: list[sp.Expr],
) -> list[tuple[sp.Symbol, sp.Expr]]:
    """The adjoint assignments (with their ``reduced`` expressions) and the shared
    subexpressions ``reps``, each of these placed just before its first use.

    A shared subexpression holds only symbols of the expressions it was taken
    from, so it can be evaluated wherever its first user can.
    """
    rep_of = dict(reps)
    order = {s: i for i, (s, _) in enumerate(reps)}  # cse lists each after what it uses
    done: set[sp.Symbol] = set()
    out: list[tuple[sp.Symbol, sp.Expr]] = []

    def need(e: sp.Expr) -> None:
        for s in sorted((s for s in e.free_symbols if s in rep_of), key=order.__getitem__):
            if s not in done:
                need(rep_of[s])
                done.add(s)
                out.append((s, rep_of[s]))

    k = len(adjoints)
    for (a, _), e in zip(adjoints, reduced[:k], strict=True):
        need(e)
        out.append((a, e))
    for e in reduced[k:]:
        need(e)
    return out


@functools.cache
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
