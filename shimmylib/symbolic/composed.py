"""The trailing wheel's right-hand side and Jacobians as one C function each.

A trailing-wheel model is generated in three parts (:mod:`.codegen`): the slips
``S(x)``, the Magic Formula ``T(S)`` and the equations of motion
``M(q) q'' = F(x, T)`` with the tyre-state equations. :class:`shimmylib.models.TrailingWheel`
composes them with the chain rule in numpy; at one state that glue (einsum,
small solves, array allocation) costs more than the three generated functions
together. This module writes the same composition in C, beside the translated
parts in one translation unit (:mod:`.compiled`):

* ``composed_f``: ``f`` (n,);
* ``composed_jac_x``: ``f`` and ``J = df/dx`` (n, n);
* ``composed_jac``: ``f``, ``J`` and ``J_p = df/dp`` (n, n_params).

Per point it evaluates the parts in place, then

    T_x = G_S S_x,                T_p = G_p + G_S S_p
    F_x = F_x|T + F_T T_x,        F_p = F_p|T + F_T T_p
    q'' = M^-1 F_q,               J_q'' = M^-1 (F_q,x - (dM/dx) q'')

with ``M`` factored once by LU with partial pivoting, the method of the LAPACK
routine numpy calls. Sums may be taken in another order than numpy's, so the
results agree to rounding, not bit for bit (``tests/test_composed.py``: 1e-15
relative for every model). A singular ``M`` gives inf or nan; the caller then
takes the numpy route, which reports it as before. The buffers live on the C
stack (about 67 KB a point for mctr with lateral flexibility).
"""

from __future__ import annotations

import math
from types import ModuleType
from typing import Any

__all__ = ["COMPOSED", "composed_source"]

#: the composed functions and the outputs each returns
COMPOSED = {
    "composed_f": ("f",),
    "composed_jac_x": ("f", "J"),
    "composed_jac": ("f", "J", "J_p"),
}
# the generated parts the composition calls, each with the outputs it must have
_PARTS = {
    "slips_val": ("_out_S",),
    "slips_jac": ("_out_S", "_out_S_X", "_out_S_P"),
    "mf_val": ("_out_T",),
    "mf_grad": ("_out_T", "_out_G"),
    "mf_grad_s": ("_out_T", "_out_G"),
    "dyn_val": ("_out_M", "_out_F"),
    "dyn_jac": ("_out_M", "_out_F", "_out_M_X", "_out_M_P", "_out_F_XT", "_out_F_P"),
    "dyn_jac_x": ("_out_M", "_out_F", "_out_M_X", "_out_F_XT"),
}

_HELPERS = r"""
/* ---- composition of the parts (shimmylib.symbolic.composed) ---- */
#include <string.h>

/* A (n x n, row-major) := its LU factors with partial pivoting; piv the row swaps */
static void sl_lu(int n, double *A, int *piv) {
    for (int k = 0; k < n; ++k) {
        int p = k;
        for (int i = k + 1; i < n; ++i)
            if (fabs(A[i * n + k]) > fabs(A[p * n + k])) p = i;
        piv[k] = p;
        if (p != k)
            for (int j = 0; j < n; ++j) {
                double t = A[k * n + j]; A[k * n + j] = A[p * n + j]; A[p * n + j] = t;
            }
        for (int i = k + 1; i < n; ++i) {
            A[i * n + k] = A[i * n + k] / A[k * n + k];
            for (int j = k + 1; j < n; ++j) A[i * n + j] -= A[i * n + k] * A[k * n + j];
        }
    }
}

/* B (n x r, row-major) := A^-1 B with the factors of sl_lu */
static void sl_lu_solve(int n, const double *A, const int *piv, double *B, int r) {
    for (int k = 0; k < n; ++k)
        if (piv[k] != k)
            for (int j = 0; j < r; ++j) {
                double t = B[k * r + j]; B[k * r + j] = B[piv[k] * r + j]; B[piv[k] * r + j] = t;
            }
    for (int k = 0; k < n; ++k)
        for (int i = k + 1; i < n; ++i)
            for (int j = 0; j < r; ++j) B[i * r + j] -= A[i * n + k] * B[k * r + j];
    for (int k = n - 1; k >= 0; --k)
        for (int j = 0; j < r; ++j) {
            double s = B[k * r + j];
            for (int i = k + 1; i < n; ++i) s -= A[k * n + i] * B[i * r + j];
            B[k * r + j] = s / A[k * n + k];
        }
}
"""


class ComposedSpec:
    """What :class:`.compiled.CompiledFunction` reads of a function: outputs and sizes."""

    def __init__(self, name: str, outputs: dict[str, tuple[int, ...]], nx: int, np_: int):
        self.name = name
        self.outputs = outputs
        self.order = list(outputs)
        self.max_index = {"X": nx - 1, "P": np_ - 1}
        self.lines: list[str] = []
        self.calls = self.operations = 0

    def offsets(self) -> list[int]:
        return offsets(self.outputs)


def offsets(outputs: dict[str, tuple[int, ...]]) -> list[int]:
    """Where each output starts in a function's output block, per point (in order)."""
    out, k = [], 0
    for dims in outputs.values():
        out.append(k)
        k += math.prod(dims)
    return out


def _block(spec: Any) -> tuple[int, dict[str, int]]:
    """Size of a part's output block and each output's offset in it."""
    offs = dict(zip(spec.outputs, spec.offsets(), strict=True))
    return sum(math.prod(d) for d in spec.outputs.values()), offs


def _part(lines: list[str], buf: str, part: str, specs: dict, inputs) -> tuple[int, dict]:
    """C lines that fill ``buf`` with a part's inputs and call the part; where its
    outputs begin in ``buf``, and each output's offset from there.

    ``inputs``: (source, count, strided) in order; a strided source is ``X[...]`` (an
    expression in ``k``) or ``P`` (read with the caller's strides), another a pointer.
    """
    size, offs = _block(specs[part])
    n_in = sum(n for _, n, _ in inputs[:-1])  # the parameters come last
    n_all = n_in + inputs[-1][1]
    lines.append(f"double {buf}[{n_all + size}];")
    lines.append(f"memset({buf}, 0, sizeof {buf});  /* the parts write only nonzero entries */")
    at = 0
    for src, n, strided in inputs:
        if src == "P":
            lines.append(f"for (int k = 0; k < {n}; ++k) {buf}[{at} + k] = P[k * ps + b * pb];")
        elif strided:
            lines.append(f"for (int k = 0; k < {n}; ++k) {buf}[{at} + k] = {src};")
        else:
            lines.append(f"memcpy({buf} + {at}, {src}, {n} * sizeof(double));")
        at += n
    lines.append(f"{part}({buf}, 1, 0, {n_in}, 1, 0, {n_all}, 1);")
    return n_all, offs


def composed_source(module: ModuleType, specs: dict[str, Any]) -> tuple[str, dict] | None:
    """C source of the composed functions of a trailing-wheel module, and their specs.

    None when the module is not a trailing wheel (the tyre-only models) or its parts
    lack an output the composition needs.
    """
    need_attrs = ("NQ", "NZ", "STATES", "PARAMS")
    if not all(hasattr(module, a) for a in need_attrs):
        return None
    for part, outs in _PARTS.items():
        if part not in specs or any(o not in specs[part].outputs for o in outs):
            return None
    nq, nz = int(module.NQ), int(module.NZ)
    nx, np_ = len(module.STATES), len(module.PARAMS)
    if nx != 2 * nq + nz or nq < 1:
        return None
    ns = specs["slips_val"].outputs["_out_S"][0]
    nt = specs["mf_val"].outputs["_out_T"][0]
    ng = specs["mf_grad"].outputs["_out_G"][1]
    ngs = specs["mf_grad_s"].outputs["_out_G"][1]
    nf = nq + nz
    expect = {
        ("slips_jac", "_out_S_X"): (ns, nx),
        ("slips_jac", "_out_S_P"): (ns, np_),
        ("mf_grad", "_out_G"): (nt, ns + np_),
        ("dyn_val", "_out_M"): (nq, nq),
        ("dyn_val", "_out_F"): (nf,),
        ("dyn_jac", "_out_M_X"): (nq * nq, nx),
        ("dyn_jac", "_out_M_P"): (nq * nq, np_),
        ("dyn_jac", "_out_F_XT"): (nf, nx + nt),
        ("dyn_jac", "_out_F_P"): (nf, np_),
        ("dyn_jac_x", "_out_F_XT"): (nf, nx + nt),
    }
    if ng != ns + np_ or ngs < ns:
        return None
    for (part, out), dims in expect.items():
        if tuple(specs[part].outputs[out]) != dims:
            return None
    dims = {"NX": nx, "NP": np_, "NQ": nq, "NF": nf, "NS": ns, "NT": nt, "NG": ng, "NGS": ngs}
    out_dims = {"f": (nx,), "J": (nx, nx), "J_p": (nx, np_)}
    source = [_HELPERS]
    out_specs = {}
    for name, outs in COMPOSED.items():
        source.append(_function(name, outs, specs, dims))
        out_specs[name] = ComposedSpec(name, {o: out_dims[o] for o in outs}, nx, np_)
    return "\n".join(source), out_specs


def _function(name: str, outs: tuple[str, ...], specs: dict, d: dict[str, int]) -> str:
    NX, NP, NQ, NF, NS, NT, NG = (d[k] for k in ("NX", "NP", "NQ", "NF", "NS", "NT", "NG"))
    W = NX + NT  # a row of F_XT: the state, then the tyre forces
    jac, jac_p = "J" in outs, "J_p" in outs
    slips = "slips_jac" if jac else "slips_val"
    mf = ("mf_grad" if jac_p else "mf_grad_s") if jac else "mf_val"
    dyn = ("dyn_jac" if jac_p else "dyn_jac_x") if jac else "dyn_val"
    L: list[str] = []
    add = L.append
    # each part on a buffer of its own: its inputs, the parameters, its outputs
    p_in = (f"b1 + {NX}", NP, False)  # the parameters as the first part read them
    o1, s_off = _part(L, "b1", slips, specs, [("X[k * xs + b * xb]", NX, True), ("P", NP, True)])
    o2, m_off = _part(L, "b2", mf, specs, [(f"b1 + {o1 + s_off['_out_S']}", NS, False), p_in])
    t_in = (f"b2 + {o2 + m_off['_out_T']}", NT, False)
    o3, d_off = _part(L, "b3", dyn, specs, [("b1", NX, False), t_in, p_in])
    add(f"const double *M = b3 + {o3 + d_off['_out_M']};")
    add(f"const double *F = b3 + {o3 + d_off['_out_F']};")
    # q'' = M^-1 F_q, with M factored once for every right-hand side
    add(f"double LU[{NQ * NQ}]; int piv[{NQ}];")
    add(f"memcpy(LU, M, {NQ * NQ} * sizeof(double));")
    add(f"sl_lu({NQ}, LU, piv);")
    add(f"double qdd[{NQ}];")
    add(f"for (int i = 0; i < {NQ}; ++i) qdd[i] = F[i];")
    add(f"sl_lu_solve({NQ}, LU, piv, qdd, 1);")
    # f = [q', q'', z']
    add(f"for (int i = 0; i < {NQ}; ++i) of[i * m + b] = b1[{NQ} + i];")
    add(f"for (int i = 0; i < {NQ}; ++i) of[({NQ} + i) * m + b] = qdd[i];")
    add(f"for (int i = {NQ}; i < {NF}; ++i) of[({NQ} + i) * m + b] = F[i];")
    if jac:
        S_X = o1 + s_off["_out_S_X"]
        G = o2 + m_off["_out_G"]
        ncol = NG if jac_p else d["NGS"]
        add(f"const double *S_X = b1 + {S_X};")
        add(f"const double *G = b2 + {G};")
        add(f"const double *M_X = b3 + {o3 + d_off['_out_M_X']};")
        add(f"const double *F_XT = b3 + {o3 + d_off['_out_F_XT']};")
        # T_x = G_S S_x
        add(f"double T_X[{NT * NX}];")
        add(f"for (int i = 0; i < {NT}; ++i) for (int k = 0; k < {NX}; ++k) {{")
        add("    double s = 0.0;")
        add(f"    for (int j = 0; j < {NS}; ++j) s += G[i * {ncol} + j] * S_X[j * {NX} + k];")
        add(f"    T_X[i * {NX} + k] = s; }}")
        # F_x = F_x|T + F_T T_x; rows of q'': F_q,x - (dM/dx) q''
        add(f"double FX[{NF * NX}];")
        add(f"for (int i = 0; i < {NF}; ++i) for (int k = 0; k < {NX}; ++k) {{")
        add(f"    double s = F_XT[i * {W} + k];")
        add(f"    for (int t = 0; t < {NT}; ++t)")
        add(f"        s += F_XT[i * {W} + {NX} + t] * T_X[t * {NX} + k];")
        add(f"    FX[i * {NX} + k] = s; }}")
        add(f"for (int i = 0; i < {NQ}; ++i) for (int k = 0; k < {NX}; ++k) {{")
        add("    double s = 0.0;")
        add(f"    for (int j = 0; j < {NQ}; ++j) s += M_X[(i * {NQ} + j) * {NX} + k] * qdd[j];")
        add(f"    FX[i * {NX} + k] -= s; }}")
        add(f"sl_lu_solve({NQ}, LU, piv, FX, {NX});")
        add(f"for (int i = 0; i < {NX}; ++i) for (int k = 0; k < {NX}; ++k) {{")
        add("    double v;")
        add(f"    if (i < {NQ}) v = (k == {NQ} + i) ? 1.0 : 0.0;")
        add(f"    else if (i < {2 * NQ}) v = FX[(i - {NQ}) * {NX} + k];")
        add(f"    else v = FX[(i - {NQ}) * {NX} + k];")
        add(f"    oJ[(i * {NX} + k) * m + b] = v; }}")
    if jac_p:
        add(f"const double *S_P = b1 + {o1 + s_off['_out_S_P']};")
        add(f"const double *M_P = b3 + {o3 + d_off['_out_M_P']};")
        add(f"const double *F_P = b3 + {o3 + d_off['_out_F_P']};")
        # T_p = G_p + G_S S_p
        add(f"double T_P[{NT * NP}];")
        add(f"for (int i = 0; i < {NT}; ++i) for (int k = 0; k < {NP}; ++k) {{")
        add(f"    double s = G[i * {NG} + {NS} + k];")
        add(f"    for (int j = 0; j < {NS}; ++j) s += G[i * {NG} + j] * S_P[j * {NP} + k];")
        add(f"    T_P[i * {NP} + k] = s; }}")
        add(f"double FP[{NF * NP}];")
        add(f"for (int i = 0; i < {NF}; ++i) for (int k = 0; k < {NP}; ++k) {{")
        add(f"    double s = F_P[i * {NP} + k];")
        add(f"    for (int t = 0; t < {NT}; ++t)")
        add(f"        s += F_XT[i * {W} + {NX} + t] * T_P[t * {NP} + k];")
        add(f"    FP[i * {NP} + k] = s; }}")
        add(f"for (int i = 0; i < {NQ}; ++i) for (int k = 0; k < {NP}; ++k) {{")
        add("    double s = 0.0;")
        add(f"    for (int j = 0; j < {NQ}; ++j) s += M_P[(i * {NQ} + j) * {NP} + k] * qdd[j];")
        add(f"    FP[i * {NP} + k] -= s; }}")
        add(f"sl_lu_solve({NQ}, LU, piv, FP, {NP});")
        add(f"for (int i = 0; i < {NX}; ++i) for (int k = 0; k < {NP}; ++k)")
        add(f"    oJ_p[(i * {NP} + k) * m + b] = i < {NQ} ? 0.0 : FP[(i - {NQ}) * {NP} + k];")
    body = "\n".join("        " + ln for ln in L)
    offs = {"f": 0, "J": NX, "J_p": NX + NX * NX}
    ptrs = "\n".join(f"    double *o{o} = buf + ooff + {offs[o]} * m;" for o in outs)
    return (
        f"void {name}(double *buf, long xs, long xb, long poff, long ps, long pb,\n"
        f"        long ooff, long m)\n{{\n    const double *X = buf;\n"
        f"    const double *P = buf + poff;\n{ptrs}\n"
        f"    for (long b = 0; b < m; ++b) {{\n{body}\n    }}\n}}\n"
    )
