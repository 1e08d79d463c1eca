"""Compile a :class:`~.nonlinear.SymbolicModel` into generated numpy functions.

The generated module (cached on disk, see :mod:`.codegen`) holds, for states
``X`` (plus the prescribed inputs of a tyre-only model) and parameters ``P``:

``slips_val``/``slips_jac``
    Magic Formula inputs ``S(X, P)`` and their derivatives.
``mf_val``/``mf_grad``
    The force element ``T = (Fyc, Mzc)`` as a function of ``S`` and ``P``, and
    its gradient with respect to both, differentiated once through its own
    expression graph: the Magic Formula of :mod:`shimmylib.tyres.magic_formula`,
    or for the string tyres (``MF_VARIANT = "linear"``) the linear law
    ``(C_Fa S_0, C_Ma S_1)`` with the stiffnesses of eq. 2.15.
``dyn_val``/``dyn_jac``/``dyn_jac_x``
    Mass matrix ``M(X, P)`` and forcing ``F(X, T, P)`` (mechanical rows
    followed by the first-order tyre equations), with derivatives (``_x``:
    in the states and tyre loads only).
``axle_val``/``axle_jac`` (tyre-only models)
    ``A(X, P)`` and ``B(X, T, P)`` with the wheel load ``B - A q''``.
``struct_val``
    The linearised structure ``M_L, K_L`` (trailing wheel).

The chain rule is applied numerically in :mod:`shimmylib.models`.

With the code in the cache, loading a model needs no sympy: the cache key
hashes the source files of the modules that generate the code (without
importing them), and only the functions that generate import sympy,
:mod:`.nonlinear` and :mod:`.program`.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

from ..tyres import magic_formula as _mf
from . import codegen

if TYPE_CHECKING:
    import sympy as sp

    from .nonlinear import SymbolicModel

__all__ = ["load_numeric", "model_key", "mf_symbolic"]

#: the modules the generated code is made from; their files are read, not imported
_SOURCES = (
    ".nonlinear", ".lagrange", ".names", ".damping", ".codegen", ".program",
    "..tyres.magic_formula", ".numeric",
)  # fmt: skip


def _source(name: str) -> str:
    """The source text of module ``name`` (relative to this package), without importing it."""
    spec = importlib.util.find_spec(name, __package__)
    if spec is None or spec.origin is None:
        raise ImportError(f"no source file for {name!r} in {__package__}")
    return Path(spec.origin).read_text(encoding="utf-8")


def model_key(kind: str, tyre: str, lateral: bool, zeta7: str) -> str:
    """Hash of the model definition: its options and the source of every module it uses."""
    parts = [f"{kind}|{tyre}|{lateral}|{zeta7}"]
    parts += [_source(name) for name in _SOURCES]
    return codegen.source_hash(parts)


def mf_symbolic(variant: str, slips: list[sp.Symbol], zeta7: str = "atan") -> tuple:
    """``(Fy, Mz)`` of the force element as sympy expressions of the slip symbols.

    Parameters
    ----------
    variant : {"side", "turn", "linear"}
        ``"side"``: Magic Formula of slips ``(alpha_F, alpha_t)`` with zero turn
        slip; ``"turn"``: of ``(alpha_F, phi_F, alpha_t, phi_M)``; ``"linear"``:
        ``Fy = C_Fa alpha_F``, ``Mz = C_Ma alpha_M = -C_Fa t_p alpha_M`` of
        ``(alpha_F, alpha_M)``, with ``C_Fa``, ``C_Ma`` from the string
        parameters ``a``, ``sigma_string``, ``c_c`` (eq. 2.15, the values
        :func:`shimmylib.analysis.linear.symbol_values` uses).
    slips : list of Symbol
    zeta7 : {"atan", "acos"}
        Form of the Magic Formula's zeta_7 (not read by ``"linear"``).
    """
    import sympy as sp

    from .nonlinear import param, string_stiffnesses

    if variant == "linear":
        aF, aM = slips
        C_Fa, C_Ma = string_stiffnesses()
        return C_Fa * aF, C_Ma * aM
    P = {n: param(n) for n in _mf.MF_PARAMETER_NAMES}
    F_z = param("F_z")
    if variant == "side":
        aF, at = slips
        pF = pM = sp.Integer(0)
    else:
        aF, pF, at, pM = slips
    # the zero turn slip branch where the slip is the literal 0, as the numeric backend does
    out = _mf.mf_expressions(aF, pF, at, pM, F_z, P, zeta7=zeta7, literal_zero_turn_slip=True)
    return out["Fy"], out["Mz"]


def _jacobian(vec: sp.Matrix, wrt: list[sp.Symbol]) -> sp.Matrix:
    return vec.jacobian(wrt) if wrt else vec.zeros(vec.rows, 0)


def _dense(name: str, X, P, arrays: dict, doc: str, prefix: str) -> str:
    from .program import dense_program, render_function

    prog = dense_program(arrays, prefix=prefix)
    return render_function(name, X, P, prog, doc=doc)


def build_source(model: SymbolicModel, zeta7: str) -> str:
    """Source text of the generated functions of ``model``."""
    import sympy as sp

    from .nonlinear import T_FY, T_MZ, param
    from .program import dense_program, render_function, reverse_gradient

    params = model.parameters()
    X = model.states + list(model.inputs)
    T = [T_FY, T_MZ]
    XT = X + T
    nq = len(model.q)
    src: list[str] = []
    meta = {
        "NAME": model.name,
        "TYRE": model.tyre,
        "STATES": [s.name for s in model.states],
        "INPUTS": [s.name for s in model.inputs],
        "PARAMS": [s.name for s in params],
        "NQ": nq,
        "NZ": len(model.z),
        "NS": model.slips.rows,
        "MF_VARIANT": model.mf_variant,
        "STRUCTURE": list(model.structure),
        "ZETA7": zeta7,
        # the linear force element does not read F_z
        "FZ_INDEX": next((i for i, s in enumerate(params) if s.name == "F_z"), None),
    }
    src.append("\n".join(f"{k} = {v!r}" for k, v in meta.items()) + "\n\n")

    # slips
    S = model.slips
    src.append(_dense("slips_val", X, params, {"S": list(S)}, "slip inputs S(X, P)", "s"))
    src.append(
        _dense(
            "slips_jac", X, params,
            {"S": list(S), "S_X": _jacobian(S, X), "S_P": _jacobian(S, params)},
            "S, dS/dX, dS/dP", "sj",
        )
    )  # fmt: skip

    # force element (Magic Formula or linear) on its own
    ssyms = [sp.Symbol(f"S_{i}", real=True) for i in range(S.rows)]
    Fy, Mz = mf_symbolic(model.mf_variant, ssyms, zeta7)
    src.append(_dense("mf_val", ssyms, params, {"T": [Fy, Mz]}, "(Fyc, Mzc) of S", "m"))
    prog, (vals, gFy, gMz) = reverse_gradient(
        [Fy, Mz], ssyms + params, prefix="mg", values_prefix="mv"
    )
    ncol = len(ssyms) + len(params)
    prog.outputs = {
        "T": ((2,), {(0,): vals[0], (1,): vals[1]}),
        "G": (
            (2, ncol),
            {
                **{(0, j): g for j, g in enumerate(gFy) if g != 0},
                **{(1, j): g for j, g in enumerate(gMz) if g != 0},
            },
        ),
    }
    src.append(render_function("mf_grad", ssyms, params, prog, doc="T and dT/d(S, P)"))

    prog, (vals, gFy, gMz) = reverse_gradient(
        [Fy, Mz], ssyms + [param("F_z")], prefix="ms", values_prefix="mv"
    )
    prog.outputs = {
        "T": ((2,), {(0,): vals[0], (1,): vals[1]}),
        "G": (
            (2, len(ssyms) + 1),
            {
                **{(0, j): g for j, g in enumerate(gFy) if g != 0},
                **{(1, j): g for j, g in enumerate(gMz) if g != 0},
            },
        ),
    }
    src.append(render_function("mf_grad_s", ssyms, params, prog, doc="T and dT/d(S, F_z)"))

    # dynamics: values and derivatives through the expression graph (reverse mode)
    F = sp.Matrix.vstack(model.forcing, model.zdot)
    M = model.mass
    src.append(
        _dense("dyn_val", XT, params, {"M": M, "F": list(F)}, "mass matrix and forcing", "d")
    )
    nX, nP = len(X), len(params)
    Mflat = [M[i, j] for i in range(nq) for j in range(nq)]
    prog, (vals, *grads) = reverse_gradient(
        list(F) + Mflat, XT + params, prefix="dj", values_prefix="dv"
    )
    nF = F.rows
    out: dict = {
        "M": ((nq, nq), {}),
        "F": ((nF,), {}),
        "M_X": ((nq * nq, nX), {}),
        "M_P": ((nq * nq, nP), {}),
        "F_XT": ((nF, len(XT)), {}),
        "F_P": ((nF, nP), {}),
    }
    for k in range(nF):
        out["F"][1][(k,)] = vals[k]
        for j, g in enumerate(grads[k]):
            if g != 0:
                key = ("F_XT", (k, j)) if j < len(XT) else ("F_P", (k, j - len(XT)))
                out[key[0]][1][key[1]] = g
    for r in range(nq * nq):
        v = vals[nF + r]
        if v != 0:
            out["M"][1][(r // nq, r % nq)] = v
        for j, g in enumerate(grads[nF + r]):
            if g == 0:
                continue
            if j < nX:
                out["M_X"][1][(r, j)] = g
            elif j >= len(XT):
                out["M_P"][1][(r, j - len(XT))] = g
    prog.outputs = out
    src.append(
        render_function(
            "dyn_jac",
            XT,
            params,
            prog,
            doc="M, F and derivatives (M_X, M_P flattened over the first two axes)",
        )
    )
    # the same without parameter derivatives (Newton on the states needs only
    # these; the parameter part is most of the adjoint sweep's outputs)
    prog, (vals, *grads) = reverse_gradient(list(F) + Mflat, XT, prefix="dx", values_prefix="dv")
    out = {"M": ((nq, nq), {}), "F": ((nF,), {}), "M_X": ((nq * nq, nX), {}),
           "F_XT": ((nF, len(XT)), {})}  # fmt: skip
    for k in range(nF):
        out["F"][1][(k,)] = vals[k]
        out["F_XT"][1].update({(k, j): g for j, g in enumerate(grads[k]) if g != 0})
    for r in range(nq * nq):
        if vals[nF + r] != 0:
            out["M"][1][(r // nq, r % nq)] = vals[nF + r]
        out["M_X"][1].update({(r, j): g for j, g in enumerate(grads[nF + r][:nX]) if g != 0})
    prog.outputs = out
    src.append(render_function("dyn_jac_x", XT, params, prog, doc="M, F, M_X and F_XT"))
    if model.axle_mass is not None:
        A, B = model.axle_mass, model.axle_forcing
        src.append(
            _dense("axle_val", XT, params, {"A": A, "B": list(B)}, "axle load B - A q''", "a")
        )
        Aflat = [A[i, j] for i in range(2) for j in range(nq)]
        prog, (vals, *grads) = reverse_gradient(list(B) + Aflat, XT, prefix="aj")
        out = {
            "A": ((2, nq), {}),
            "B": ((2,), {}),
            "A_X": ((2 * nq, nX), {}),
            "B_XT": ((2, len(XT)), {}),
        }
        for k in range(2):
            out["B"][1][(k,)] = vals[k]
            out["B_XT"][1].update({(k, j): g for j, g in enumerate(grads[k]) if g != 0})
        for r in range(2 * nq):
            if vals[2 + r] != 0:
                out["A"][1][(r // nq, r % nq)] = vals[2 + r]
            out["A_X"][1].update({(r, j): g for j, g in enumerate(grads[2 + r][:nX]) if g != 0})
        prog.outputs = out
        src.append(render_function("axle_jac", XT, params, prog, doc="axle load and derivatives"))
    if model.M_L is not None:
        prog = dense_program({"M_L": model.M_L, "K_L": model.K_L}, prefix="st")
        src.append(render_function("struct_val", [], params, prog, "M_L, K_L", batch_from=""))
    return "\n\n".join(src)


def load_numeric(kind: str, tyre: str, lateral: bool = False, zeta7: str = "atan"):
    """The generated module of a model, from the cache or generated now.

    Parameters
    ----------
    kind : {"trailing", "tyre"}
    tyre : str
        A tyre model of :data:`shimmylib.symbolic.nonlinear.TYRE_MODELS`.
    lateral : bool
        Trailing wheel with lateral flexibility.
    zeta7 : {"atan", "acos"}
        Form of the Magic Formula's zeta_7.

    Returns
    -------
    (module, generated) : ModuleType and whether it was generated by this call.
    """
    key = model_key(kind, tyre, lateral, zeta7)
    stem = f"{tyre}_{kind}" + ("_lat" if lateral else "") + f"_{zeta7}"

    def build() -> str:
        from . import nonlinear

        if kind == "trailing":
            model = nonlinear.symbolic_trailing_wheel(tyre, lateral)
        else:
            model = nonlinear.symbolic_tyre_only(tyre)
        return build_source(model, zeta7)

    mod: ModuleType
    mod, generated = codegen.load_module(stem, key, build)
    return mod, generated
