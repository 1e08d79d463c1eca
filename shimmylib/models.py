"""The suspension models and the tyre alone: the model interface and its two implementations.

:func:`trailing_wheel` couples a tyre model of Table 4.1 (``"m"``, ``"mc"``,
``"mct"``, ``"mctr"``) to the trailing wheel suspension (Figs. 2.9 and 4.7)
and returns a :class:`shimmylib.continuation.ODE` with exact Jacobians in the
states and in every parameter. :func:`tyre_only` returns the same tyre driven
by a prescribed wheel-centre motion (the tyre-only protocol of
:mod:`shimmylib.tyres.protocol`).

The equations are derived symbolically (:mod:`shimmylib.symbolic.nonlinear`)
and generated into numpy code once (:mod:`shimmylib.symbolic.codegen`, cached
on disk). Here the pieces are combined numerically: the Magic Formula
``T = MF(S(x))``, the mass matrix solve ``q'' = M^-1 F``, and the chain rule
through both.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from .continuation._systems import ParamPoint
from .continuation.ode import ODE
from .parameters import (
    KIND_RULES,
    ParameterError,
    ParameterSet,
    UnknownParameterError,
    closest_names,
    load_parameters,
)
from .symbolic.damping import StructureError
from .symbolic.names import TYRE_MODELS
from .symbolic.numeric import load_numeric
from .symbolic.pointwise import c_on_large_batches, is_large_batch, pointwise
from .tyres.protocol import INPUT_NAMES

__all__ = [
    "TYRE_MODELS",
    "ModelError",
    "SuspensionModel",
    "TrailingWheel",
    "TyreOnly",
    "trailing_wheel",
    "tyre_only",
]

ZETA7_FORMS = ("atan", "acos")


class ModelError(ValueError):
    """Bad model name or option."""


@runtime_checkable
class SuspensionModel(Protocol):
    """The model interface: what every suspension model provides, and all analysis code uses.

    Written down here once (as scipy's ``OdeSolver`` lists what a solver
    provides); :class:`TrailingWheel` implements it, and so does any
    :class:`shimmylib.continuation.ODE` for the members marked *optional*.
    The analysis functions (:func:`shimmylib.modes`,
    :func:`shimmylib.stability_map`, :func:`shimmylib.limit_cycles`,
    :func:`shimmylib.simulate`, the continuation) use nothing else.

    Attributes
    ----------
    states : list of str
        State names, ``x = [q, dq/dt, z]``: generalised coordinates ``q``,
        their velocities (``d`` + name) and first-order (tyre) states ``z``.
    params : dict
        Parameter values by data/ name (SI): the defaults of every ``p=None``.
    param_names : list of str
        The parameters in the order of a parameter vector (optional).
    coordinates : list of str
        The generalised coordinates ``q`` (optional; for mode names).
    equilibrium : ndarray (n,)
        The equilibrium studied (straight running: ``x = 0``).
    output_names : list of str
        Names of :meth:`outputs` (optional).

    Methods
    -------
    f(x, p=None) -> (n,)
        Right-hand side ``dx/dt``.
    f_batch(X, p=None) -> (n, m)
        At many states; ``p`` a mapping or parameter vectors ``(n_params, m)``.
    jac(x, p=None) -> (n, n)
        Exact state Jacobian.
    jac_batch(X, p=None) -> (m, n, n)
        At many states (and parameter vectors).
    jac_p(x, p, name) -> (n,)
        Derivative of ``f`` in one parameter; ``jac_params(x, p=None)``
        gives all, ``(n, n_params)`` (optional).
    mass_matrix(x=None, p=None) -> (nq, nq)
        Of the second-order equations ``M(q) q'' = F`` (optional).
    param_vector(p=None) -> (n_params,)
        Validated parameter vector (optional); ``admissible(P)`` the mask of
        admissible columns of a batch.
    outputs(x, p=None) -> dict
        Named outputs (forces, slips; angles in deg, lengths in mm).
    ivp_functions(p=None, u=None) -> (fun(t, x), jac(t, x))
        For :func:`scipy.integrate.solve_ivp`.

    Every ``p`` defaults to ``model.params``; a parameter set with a name the
    model does not read is accepted (the model takes what it needs), one that
    lacks a name it reads is an error.
    """

    states: Sequence[str]
    params: Mapping[str, float]

    @property
    def equilibrium(self) -> np.ndarray: ...

    def f(self, x, p=None) -> np.ndarray: ...

    def jac(self, x, p=None) -> np.ndarray: ...

    def jac_p(self, x, p, name: str) -> np.ndarray: ...

    def outputs(self, x, p=None) -> dict[str, np.ndarray]: ...

    def ivp_functions(self, p=None, u=None): ...


def _check_tyre(tyre: str) -> str:
    if not isinstance(tyre, str) or tyre not in TYRE_MODELS:
        raise ModelError(
            f"unknown tyre model {tyre!r}; the tyre models that are ODEs (Tables 2.1, 4.1): "
            f"{', '.join(TYRE_MODELS)}"
        )
    return tyre


def _check_lateral(lateral) -> bool:
    if not isinstance(lateral, bool | np.bool_):
        raise ModelError(f"lateral must be True or False, not {lateral!r}")
    return bool(lateral)


def _check_zeta7(zeta7: str) -> str:
    if not isinstance(zeta7, str) or zeta7 not in ZETA7_FORMS:
        raise ModelError(f"zeta7 must be one of {ZETA7_FORMS}, not {zeta7!r}")
    return zeta7


#: the checks every parameter set must pass: (expression, names, reason)
_POSITIVE = {
    "V": "the forward velocity must be positive",
    "F_z": "the vertical force must be positive",
    "sigma_mf": "the relaxation length must be positive",
    "sigma_c": "the contact patch relaxation length must be positive",
    "m_c": "the contact patch mass must be positive (its equation is divided by it)",
    "m_b": "the belt mass must be positive",
    "I_bx": "the belt camber inertia must be positive",
    "I_bz": "the belt yaw inertia must be positive",
    "I_cz": "the contact patch yaw inertia must be positive",
    "R_e": "the effective rolling radius must be positive",
    "k_bpsi": "the belt yaw stiffness must be positive (static correction, eq. 4.10)",
    "k_cpsi": "the contact patch yaw stiffness must be positive (eq. 4.10)",
    # string tyres (eqs. 2.15, 2.22, 2.24): as shimmylib.analysis.linear.symbol_values
    "a": "the half contact length must be positive (Kluiters divides by a^2)",
    "sigma_string": "the relaxation length of the string must be positive",
    "c_c": "the lateral stiffness of the string must be positive",
}


#: where a model is laxer than a data/ table: a stiffness may be zero (a free castor,
#: k_psi = 0, or a continuation through it) and a damping coefficient negative (a what-if
#: energy source, or a difference quotient at zero damping); never NaN or infinite.
_MODEL_RULES = {"stiffness": "nonnegative", "damping": "any"}


#: derived masses that must stay positive: (names, expression, reason)
_RIM_CHECKS = (
    (("m_w", "m_c"), "m_w - m_c", "the rim mass m_w - m_c"),
    (("m_w", "m_b", "m_c"), "m_w - m_b - m_c", "the rim mass of the rigid ring"),
    (("I_wz", "I_bz", "I_cz"), "I_wz - I_bz - I_cz", "the rim yaw inertia of the ring"),
)


@functools.cache
def _reference():
    """The thesis baseline, read once: its names and kinds (never its values as defaults)."""
    return load_parameters()


class _Numeric:
    """Shared numerics of the generated models: parameter vector, MF chain rule."""

    def __init__(self, mod, params: Mapping[str, float] | None):
        self._mod = mod
        self.param_names: list[str] = list(mod.PARAMS)
        ref = _reference()
        if params is not None and not isinstance(params, Mapping):
            raise ParameterError(
                f"params must be a mapping name -> value (a ParameterSet or a dict), "
                f"not {type(params).__name__}"
            )
        base = ref if params is None else params
        # every name a parameter mapping may hold: the data/ names and the model's own
        self._known = frozenset(ref) | frozenset(self.param_names)
        self._check_names(base)
        missing = [n for n in self.param_names if n not in base]
        if missing:
            raise ParameterError(f"parameters missing for model {mod.NAME}: {', '.join(missing)}")
        self._index = {n: i for i, n in enumerate(self.param_names)}
        # the derived rim masses and inertia this model has: (names, expression, reason)
        self._rims = [
            (names, expr, why)
            for names, expr, why in _RIM_CHECKS
            if all(n in self._index for n in names) and (mod.TYRE == "mctr" or len(names) == 2)
        ]
        # the latest vectors that passed validate (as bytes), oldest first
        self._admitted: dict[bytes, None] = {}
        self.nq, self.nz, self.ns = mod.NQ, mod.NZ, mod.NS
        # the physical rule of every parameter, by its kind in data/ (see KIND_RULES)
        kinds = [ref.entry(n).kind if n in ref else "coefficient" for n in self.param_names]
        self._kinds = kinds
        rules = np.array([_MODEL_RULES.get(k, KIND_RULES[k][0]) for k in kinds])
        self._positive = rules == "positive"
        self._nonnegative = rules == "nonnegative"
        self._unit = rules == "unit_interval"
        # every rule of a single value as open and closed bounds (nan and inf fail them
        # too): one vector passes three comparisons, or validate says what is wrong
        lo_open = np.where(self._positive, 0.0, -np.inf)
        lo = np.where(self._nonnegative | self._unit, 0.0, -np.inf)
        hi_open = np.where(self._unit, 1.0, np.inf)
        for i, n in enumerate(self.param_names):
            if n in _POSITIVE:
                lo_open[i] = 0.0
            if n == "zeta_s":
                lo[i], hi_open[i] = 0.0, 1.0
        self._lo_open, self._lo, self._hi_open = lo_open, lo, hi_open
        self.default_params: dict[str, float] = {}
        for n in self.param_names:
            try:
                self.default_params[n] = float(base[n])
            except (TypeError, ValueError):
                raise ParameterError(f"{n} = {base[n]!r} is not a number") from None

    def _check_names(self, p: Mapping[str, float]) -> None:
        """A name no model or data/ table knows is a misspelling, not an extra to ignore."""
        if isinstance(p, ParameterSet) or p is self.__dict__.get("default_params"):
            return  # a ParameterSet's names were checked when it was made
        unknown = [k for k in p if k not in self._known]
        if unknown:
            k = unknown[0]
            close = closest_names(k, self._known)
            hint = f"; closest valid names: {', '.join(close)}" if close else ""
            raise UnknownParameterError(
                f"unknown parameter {k!r} for the model {self._mod.NAME}{hint}"
            )

    def pvec(self, p: Mapping[str, float] | None) -> np.ndarray:
        p = self.default_params if p is None else p
        self._check_names(p)
        try:
            P = np.array([p[n] for n in self.param_names], dtype=float)
        except KeyError as exc:
            raise ParameterError(
                f"parameter {exc.args[0]!r} missing; the model {self._mod.NAME} reads "
                f"{', '.join(self.param_names)}"
            ) from None
        except (TypeError, ValueError):
            bad = next(n for n in self.param_names if not _is_number(p[n]))
            raise ParameterError(f"{bad} = {p[bad]!r} is not a number") from None
        self.admit(P)
        return P

    def admit(self, P: np.ndarray) -> None:
        """Validate ``P`` unless it is one of the latest vectors that passed.

        Every evaluation validates its parameters; continuation asks with the same
        few vectors (a Newton step's point and its +-h neighbours in each parameter)
        thousands of times, so the latest admitted vectors are not checked again.
        """
        key = P.tobytes()
        if key not in self._admitted:
            self.validate(P)
            self._admitted[key] = None
            if len(self._admitted) > _ADMITTED_KEPT:
                del self._admitted[next(iter(self._admitted))]

    def _kind_ok(self, P: np.ndarray) -> np.ndarray:
        """Per parameter (and column): finite and within the rule of its kind."""
        P = np.asarray(P, dtype=float)
        shape = (-1,) + (1,) * (P.ndim - 1)
        ok = np.isfinite(P)
        ok &= ~self._positive.reshape(shape) | (P > 0)
        ok &= ~self._nonnegative.reshape(shape) | (P >= 0)
        ok &= ~self._unit.reshape(shape) | ((P >= 0) & (P < 1))
        return ok

    def admissible(self, P: np.ndarray) -> np.ndarray:
        """Which columns of a parameter batch ``P`` (n_params, m) pass the cheap checks.

        Every value finite and within the rule of its kind (zeta_s in [0, 1),
        masses positive, ...), the entries of ``_POSITIVE`` and the rim masses,
        vectorised; the structure check of :meth:`validate` (positive definite
        linearised structure) is left out.
        """
        P = np.asarray(P, dtype=float)
        ix = self._index
        ok = np.all(self._kind_ok(P), axis=0)
        for name in _POSITIVE:
            if name in ix:
                ok &= P[ix[name]] > 0
        for names, _, _ in self._rims:
            ok &= P[ix[names[0]]] - sum(P[ix[n]] for n in names[1:]) > 0
        return ok

    def validate(self, P: np.ndarray) -> None:
        ix = self._index
        # the single-value rules at once; only a vector that fails them is gone through
        # rule by rule below, for the message (a continuation validates every new step)
        bounded = bool(
            (P > self._lo_open).all() and (P >= self._lo).all() and (P < self._hi_open).all()
        )
        if not bounded and not np.all(np.isfinite(P)):
            n = self.param_names[int(np.argmin(np.isfinite(P)))]
            raise ParameterError(f"{n} = {P[ix[n]]!r} is not a finite number")
        for name, why in () if bounded else _POSITIVE.items():
            if name in ix and not P[ix[name]] > 0:
                raise ParameterError(f"{name} = {P[ix[name]]:g}: {why}")
        for names, expr, why in self._rims:
            v = P[ix[names[0]]] - sum(P[ix[n]] for n in names[1:])
            if not v > 0:
                raise ParameterError(f"{expr} = {v:g}: {why} must be positive")
        if "zeta_s" in ix:
            z = P[ix["zeta_s"]]
            if not 0 <= z < 1:
                raise ParameterError(f"zeta_s = {z:g}: a damping ratio must lie in [0, 1)")
            if z > 0:
                ML, KL = self._mod.struct_val(None, P)
                for A, what in ((ML, "mass"), (KL, "stiffness")):
                    A = np.atleast_2d(A)
                    ok = A[0, 0] > 0 and (A.shape[0] == 1 or np.linalg.det(A) > 0)
                    if not ok:
                        raise StructureError(
                            f"the {what} matrix of the linearised structure is not positive "
                            f"definite ({A.tolist()}) at "
                            + ", ".join(f"{n} = {P[ix[n]]:g}" for n in ("e", "k_psi", "k_y")
                                        if n in ix)
                            + ": the modal structural damping of eqs. 4.16-4.19 is undefined"
                        )  # fmt: skip
        if bounded:
            return
        bad = np.nonzero(~self._kind_ok(P))[0]
        if bad.size:
            n = self.param_names[bad[0]]
            v = float(P[bad[0]])
            if not np.isfinite(v):
                raise ParameterError(f"{n} = {v!r} is not a finite number")
            kind = self._kinds[bad[0]]
            raise ParameterError(
                f"{n} = {v:g}: a {kind} parameter of the model must be "
                + {"positive": "positive", "nonnegative": "zero or positive",
                   "unit_interval": "in [0, 1)"}[_MODEL_RULES.get(kind, KIND_RULES[kind][0])]
            )  # fmt: skip

    def tyre(
        self,
        X: np.ndarray,
        P: np.ndarray,
        grad: bool,
        grad_p: bool = True,
        p_index: Sequence[int] | None = None,
    ):
        """T = MF(S(X)) and, with grad, dT/dX and dT/dP (None unless grad_p).

        ``p_index``: dT/dP only in these columns. Where the Magic Formula reads none
        of them (the trail, the speed: parameters that act through the slips), the
        gradient in its coefficients is not formed at all (model m, 640 states, the
        column of e: 2.1 -> 0.6 ms).
        """
        mod = self._mod
        if not grad:
            S = mod.slips_val(X, P)[0]
            return mod.mf_val(S, P)[0]
        S, S_X, S_P = mod.slips_jac(X, P)
        ns = self.ns
        through_slips = p_index is not None and self.mf_reads.isdisjoint(p_index)
        if not grad_p or through_slips:  # the gradient in the slips only: no MF coefficients
            T, G = mod.mf_grad_s(S, P)
            G_S = G[:, :ns]
            T_X = np.einsum("ij...,jk...->ik...", G_S, S_X)
            if not grad_p:
                return T, T_X, None
            return T, T_X, np.einsum("ij...,jk...->ik...", G_S, S_P[:, p_index])
        T, G = mod.mf_grad(S, P)
        G_S, G_P = G[:, :ns], G[:, ns:]
        T_X = np.einsum("ij...,jk...->ik...", G_S, S_X)
        if p_index is not None:
            G_P, S_P = G_P[:, p_index], S_P[:, p_index]
        T_P = G_P + np.einsum("ij...,jk...->ik...", G_S, S_P)
        return T, T_X, T_P

    @functools.cached_property
    def mf_reads(self) -> frozenset[int]:
        """Indices of the parameter vector the Magic Formula reads (its generated code
        takes each as ``name = P[i]``; every other column of dT/dP is zero)."""
        fn = getattr(self._mod, "module", self._mod).mf_val  # the numpy code itself
        seen = _Reads(np.ones(len(self.param_names)))  # the values do not matter
        with np.errstate(all="ignore"):
            fn(np.zeros((self.ns, 1)), seen)
        return frozenset(seen.indices)


class _Reads:
    """A parameter vector that records which entries are read."""

    def __init__(self, P: np.ndarray) -> None:
        self._P = P
        self.indices: set[int] = set()

    def __getitem__(self, i: int) -> float:
        self.indices.add(int(i))
        return self._P[i]


#: how many admitted parameter vectors a model remembers (see _Numeric.pvec)
_ADMITTED_KEPT = 16


def _is_number(v) -> bool:
    try:
        float(v)
    except (TypeError, ValueError):
        return False
    return True


def _solve(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve M y = b with M (n, n, *batch) and b (n, *batch) or (n, k, *batch)."""
    if M.shape[0] == 1:
        return b / (M[0, 0] if b.ndim == M.ndim - 1 else M[0])
    if M.shape == (2, 2) and b.ndim == 1:  # one state of a two-coordinate model (simulation)
        (a, c), (d, e) = M.tolist()
        det = a * e - c * d
        if det != 0.0:
            b0, b1 = b.tolist()
            return np.array([(e * b0 - c * b1) / det, (a * b1 - d * b0) / det])
    if M.ndim == 2:
        return np.linalg.solve(M, b)
    Mb = np.moveaxis(M, (0, 1), (-2, -1))
    if b.ndim == M.ndim - 1:
        bb = np.moveaxis(b, 0, -1)[..., None]
        return np.moveaxis(np.linalg.solve(Mb, bb)[..., 0], -1, 0)
    bb = np.moveaxis(b, (0, 1), (-2, -1))
    return np.moveaxis(np.linalg.solve(Mb, bb), (-2, -1), (0, 1))


def _composed(fn, X: np.ndarray, P, large: bool) -> tuple[np.ndarray, ...] | None:
    """The outputs of a composed C function; None where any is not finite (or the
    shapes are not the C function's), so that the numpy route gives its own result,
    and for a large batch unless ``large`` (the quicker route there, measured)."""
    if not large and is_large_batch(X):
        return None
    try:
        out = fn(X, P)
    except (ValueError, TypeError):
        return None
    for a in out:
        if not np.isfinite(a).all():
            return None
    return out


class _GeneratedModel:
    """What the trailing wheel and the tyre-only models share: parameters by vector."""

    _num: _Numeric

    @property
    def param_names(self) -> list[str]:
        """The parameters the model reads, in the order of :meth:`param_vector`."""
        return list(self._num.param_names)

    def param_vector(self, p: Mapping[str, float] | None = None) -> np.ndarray:
        """The validated parameter vector of ``p`` (default ``self.params``), as the code reads it.

        Raises
        ------
        ParameterError, StructureError
            A parameter missing or not physical.
        """
        if type(p) is ParamPoint and p.owner is self:
            return self._P(p).copy()
        return self._num.pvec(self.params if p is None else p)

    def admissible(self, P: np.ndarray) -> np.ndarray:
        """Bool mask of the admissible columns of a batch of parameter vectors ``(n_params, m)``.

        Positive masses, inertias, speeds, loads and relaxation lengths, and
        ``0 <= zeta_s < 1``; what :meth:`param_vector` checks, less the
        positive definiteness of the linearised structure.
        """
        return self._num.admissible(P)

    def _P(self, p):
        if type(p) is ParamPoint and p.owner is self:  # a continuation step's values
            if not p.checked:
                self._num.admit(p.vector)
                p.checked = True
            return p.vector
        if p is None or isinstance(p, Mapping):
            return self._num.pvec(self.params if p is None else p)
        P = p if isinstance(p, list) else np.asarray(p, dtype=float)
        if len(P) != len(self._num.param_names):
            raise ParameterError(
                f"a parameter vector of the model {self._num._mod.NAME} has "
                f"{len(self._num.param_names)} entries ({', '.join(self._num.param_names)}), "
                f"not {len(P)}"
            )
        return P


class TrailingWheel(_GeneratedModel, ODE):
    """The trailing wheel with a nonlinear tyre model, as a continuation problem.

    Built by :func:`trailing_wheel`. States ``x = q + dq/dt + z`` with
    coordinates ``q`` (``psi``, ``y_s`` with lateral flexibility, then the tyre
    coordinates), their velocities (``d`` + name) and the first-order tyre
    states ``z``. ``x = 0`` is the straight-running equilibrium for every
    parameter value.

    Attributes
    ----------
    tyre : str
    lateral : bool
    zeta7 : str
    params : dict
        Every parameter of the model by its data/ name (SI); never D_s.
    states : list of str
    output_names : list of str
        Names accepted by :meth:`outputs`.
    generated : bool
        Whether this construction generated the code (cold cache).
    """

    # parameters a continuation step predicts past the admissible (V < 0, k_psi < 0)
    # shorten the step instead of ending the run
    domain_errors = (ParameterError, StructureError)

    def __init__(self, tyre: str, lateral: bool, params, zeta7: str = "atan"):
        mod, generated = load_numeric("trailing", tyre, lateral, zeta7)
        mod = pointwise(mod)  # single states on Python floats (simulation steps)
        self._num = _Numeric(mod, params)
        self._mod = mod
        self.tyre, self.lateral, self.zeta7 = tyre, lateral, zeta7
        self.generated = generated
        # f and its Jacobians composed in C, where the parts were compiled (.symbolic.composed)
        compiled = mod.compiled or {}
        self._c_f = compiled.get("composed_f")
        self._c_jac = {True: compiled.get("composed_jac"), False: compiled.get("composed_jac_x")}
        # on large batches numpy's vectorised functions beat C's point by point where the
        # Magic Formula stays on numpy (see .symbolic.pointwise): the composition too
        parts = ("slips_jac", "mf_grad", "dyn_jac")
        self._c_large = all(c_on_large_batches(compiled[k]) for k in parts if k in compiled)
        super().__init__(params=self._num.default_params, states=list(mod.STATES))
        self._num.pvec(self.params)  # refuse a bad baseline now

    @property
    def equilibrium(self) -> np.ndarray:
        """The trivial equilibrium x = 0 (straight running)."""
        return np.zeros(len(self.states))

    @property
    def coordinates(self) -> list[str]:
        """The generalised coordinates ``q`` (the first ``nq`` states)."""
        return list(self.states[: self._num.nq])

    def _X(self, x, batch: bool = False) -> np.ndarray:
        """``x`` as floats, refused unless it has one entry (row) per state."""
        X = np.asarray(x, dtype=float)
        n = len(self.states)
        if X.ndim not in ((1, 2) if batch else (1,)) or X.shape[0] != n:
            want = f"({n}, m)" if batch else f"({n},)"
            raise ValueError(
                f"a state of the model {self.tyre} has {n} entries ({', '.join(self.states)}); "
                f"got an array of shape {X.shape}, expected {want}"
            )
        return X

    def mass_matrix(self, x=None, p=None) -> np.ndarray:
        """Mass matrix ``M(q)`` (nq, nq) of the second-order equations ``M q'' = F``.

        At the state ``x`` (default the equilibrium) and parameters ``p``
        (default ``self.params``).
        """
        X = self.equilibrium if x is None else self._X(x)
        P = self._P(p)
        T = self._num.tyre(X, P, grad=False)
        M, _ = self._mod.dyn_val(np.concatenate([X, T]), P)
        return np.atleast_2d(np.asarray(M, dtype=float))

    # -- evaluation -----------------------------------------------------------
    def _rhs(self, X: np.ndarray, P: np.ndarray) -> np.ndarray:
        if self._c_f is not None:
            out = _composed(self._c_f, X, P, self._c_large)
            if out is not None:
                return out[0]
        num, mod = self._num, self._mod
        nq = num.nq
        T = num.tyre(X, P, grad=False)
        M, F = mod.dyn_val(np.concatenate([X, T]), P)
        qdd = _solve(M, F[:nq])
        return np.concatenate([X[nq : 2 * nq], qdd, F[nq:]])

    def _jacs(
        self,
        X: np.ndarray,
        P: np.ndarray,
        need_p: bool = True,
        p_index: Sequence[int] | None = None,
        need_j: bool = True,
    ):
        """J and (with ``need_p``) df/dp: every parameter column, or those of ``p_index``.

        The composed C function writes every column; for a few columns of a batch
        the numpy route takes them before the chain rule and the mass-matrix solve,
        where most of the work is (mctr lateral, 80 states, one column: 4.7 -> 1.5 ms),
        and leaves J out unless ``need_j`` (None in its place).
        """
        c = self._c_jac[need_p]
        if c is not None and p_index is None:
            out = _composed(c, X, P, self._c_large)
            if out is not None:
                return out[1], (out[2] if need_p else None)
        num, mod = self._num, self._mod
        nq, nx = num.nq, X.shape[0]
        T, T_X, T_P = num.tyre(X, P, grad=True, grad_p=need_p, p_index=p_index)
        M, F, M_X, M_P, F_XT, F_P = mod.dyn_jac(np.concatenate([X, T]), P)
        batch = X.shape[1:]
        F_T = F_XT[:, nx:]
        qdd = _solve(M, F[:nq])
        J = None
        if need_j or not need_p:
            F_X = F_XT[:, :nx] + np.einsum("ij...,jk...->ik...", F_T, T_X)
            M_X = M_X.reshape((nq, nq, nx) + batch)
            rX = F_X[:nq] - np.einsum("ijk...,j...->ik...", M_X, qdd)
            J = np.zeros((nx, nx) + batch)
            J[:nq, nq : 2 * nq] = np.eye(nq).reshape((nq, nq) + (1,) * len(batch))
            J[nq : 2 * nq] = _solve(M, rX)
            J[2 * nq :] = F_X[nq:]
        if not need_p:
            return J, None
        if p_index is not None:
            F_P, M_P = F_P[:, p_index], M_P[:, p_index]  # T_P has only these already
        F_Pt = F_P + np.einsum("ij...,jk...->ik...", F_T, T_P)
        M_P = M_P.reshape((nq, nq, -1) + batch)
        rP = F_Pt[:nq] - np.einsum("ijk...,j...->ik...", M_P, qdd)
        JP = np.zeros((nx, F_P.shape[1]) + batch)
        JP[nq : 2 * nq] = _solve(M, rP)
        JP[2 * nq :] = F_Pt[nq:]
        return J, JP

    def f(self, x, p=None) -> np.ndarray:
        """dx/dt at one state ``x`` (n,)."""
        return self._rhs(self._X(x), self._P(p))

    def f_batch(self, X, p=None) -> np.ndarray:
        """dx/dt at many states: ``X`` (n, m) -> (n, m).

        ``p`` is a mapping, or parameter vectors ``(n_params, m)`` in the order
        of :attr:`param_names` (one per column of ``X``; see :meth:`admissible`).
        """
        return self._rhs(self._X(X, batch=True), self._P(p))

    def jac(self, x, p=None) -> np.ndarray:
        """Exact state Jacobian (n, n)."""
        return self._jacs(self._X(x), self._P(p), need_p=False)[0]

    def f_and_jac(self, x, p=None) -> tuple[np.ndarray, np.ndarray]:
        """dx/dt and the exact state Jacobian at one state ``x`` (one evaluation)."""
        X, P = self._X(x), self._P(p)
        c = self._c_jac[False]
        if c is not None:
            out = _composed(c, X, P, self._c_large)
            if out is not None:
                return out[0], out[1]
        return self._rhs(X, P), self._jacs(X, P, need_p=False)[0]

    def jac_batch(self, X, p=None) -> np.ndarray:
        """State Jacobians at many states: (n, m) -> (m, n, n).

        ``p`` as for :meth:`f_batch`: a mapping or one parameter vector per column.
        """
        J = self._jacs(self._X(X, batch=True), self._P(p), need_p=False)[0]
        return np.moveaxis(J, -1, 0)

    def jac_p(self, x, p, name: str) -> np.ndarray:
        """Exact derivative of f in parameter ``name`` (n,), through D_s and the MF."""
        self.check_param(name)
        JP = self._jacs(self._X(x), self._P(p))[1]
        return JP[:, self._num._index[name]]

    def jac_p_batch(self, X, p, name: str) -> np.ndarray:
        """Parameter derivatives at many states: (n, m) -> (n, m)."""
        self.check_param(name)
        k = self._num._index[name]
        JP = self._jacs(self._X(X, batch=True), self._P(p), p_index=[k], need_j=False)[1]
        return JP[:, 0]

    def jac_params(self, x, p=None) -> np.ndarray:
        """df/dp for every parameter at once: (n, n_params), columns as :attr:`param_names`."""
        return self._jacs(self._X(x), self._P(p))[1]

    def ivp_functions(self, p=None, u=None):
        """``(fun(t, x), jac(t, x))`` for :func:`scipy.integrate.solve_ivp`, parameters fixed.

        ``fun.into`` is :meth:`ivp_into` (None without compiled code).
        """
        P = self._P(p)
        if self._c_f is None or self._c_jac[False] is None:
            return (lambda t, x: self._rhs(x, P)), (lambda t, x: self._jacs(x, P, need_p=False)[0])
        # the composed C functions on one buffer with P in place: most of a run's time is
        # in these calls; a result that is not finite comes again from the numpy route
        n = len(self.states)
        f_at, jac_at = self._c_f.at_parameters(P, n), self._c_jac[False].at_parameters(P, n)

        def fun(t, x):
            (f,) = f_at(x)
            return f if np.isfinite(f).all() else self._rhs(np.asarray(x, dtype=float), P)

        def jac(t, x):
            J = jac_at(x)[1]
            return J if np.isfinite(J).all() else self._jacs(np.asarray(x), P, False)[0]

        fun.into = self.ivp_into(P)
        return fun, jac

    def ivp_into(self, p=None, runs: int = 1):
        """``g(t, y, out)``: f written into ``out`` in place, parameters fixed, for an
        integrator in C (CVODE, :mod:`shimmylib.analysis.cvode`); None without compiled code.

        ``y`` and ``out`` hold ``runs`` states one after the other (a batch of runs
        integrated as one system).
        """
        if self._c_f is None:
            return None
        return self._c_f.into_at_parameters(self._P(p), len(self.states), runs)

    # -- structure and outputs ------------------------------------------------------
    def structure(self, p=None) -> dict[str, np.ndarray]:
        """Linearised structure ``M_L``, ``K_L`` and its damping ``D_s`` (eqs. 4.16-4.19)."""
        from .symbolic.damping import structural_damping_modal

        P = self._P(p)
        ML, KL = self._mod.struct_val(None, P)
        zeta = P[self._num._index["zeta_s"]]
        return {"M_L": ML, "K_L": KL, "D_s": structural_damping_modal(ML, KL, zeta)}

    output_names = ["Fy", "Mz", "alpha", "phi", "phi_F", "phi_M", "alpha_t"]

    def outputs(self, x, p=None) -> dict[str, np.ndarray]:
        """Named outputs for plotting, at one state or many (columns).

        ``Fy`` (N), ``Mz`` (N m) at the contact patch; Magic Formula slips
        ``alpha`` (deg), ``phi_F``, ``phi_M`` (rad/m), ``alpha_t`` (deg);
        every coordinate in degrees (angles, ``*_deg``) or millimetres
        (displacements, ``*_mm``).
        """
        X = self._X(x, batch=True)
        P = self._P(p)
        return _named_outputs(self._mod, X, P, self.states)


def _named_outputs(mod, X, P, states) -> dict[str, np.ndarray]:
    S = mod.slips_val(X, P)[0]
    T = mod.mf_val(S, P)[0]
    out = {"Fy": T[0], "Mz": T[1]}
    if mod.MF_VARIANT in ("side", "linear"):
        # linear (string tyres): S = (alpha_F, alpha_M), Fy = C_Fa alpha_F, Mz = C_Ma alpha_M
        out["alpha"] = np.degrees(S[0])
        out["alpha_t"] = np.degrees(S[1])
    else:
        out["alpha"] = np.degrees(S[0])
        out["phi_F"] = S[1]
        out["alpha_t"] = np.degrees(S[2])
        out["phi_M"] = S[3]
    for i, name in enumerate(states):
        base = name.lstrip("d")
        is_angle = base.startswith(("psi", "gamma", "alpha"))
        if name.startswith("phi"):
            out[name] = X[i]
        elif is_angle:
            out[name + "_deg"] = np.degrees(X[i])
        else:
            out[name + "_mm"] = 1e3 * X[i]
    return out


def trailing_wheel(
    tyre: str, lateral: bool = False, params: Mapping[str, float] | None = None, *,
    zeta7: str = "atan",
) -> TrailingWheel:  # fmt: skip
    """The trailing wheel suspension with any tyre model that is an ODE (chapters 2 and 4).

    Every tyre goes on the same suspension, derived by the same Lagrange
    routine (:mod:`shimmylib.symbolic.nonlinear`), so chapter 2's linear
    trailing wheel and chapter 4's nonlinear one are the same kind of object.
    The string tyres with a pure delay (Segel, Von Schlippe) are not ODEs and
    keep their own stability functions (:mod:`shimmylib.analysis.linear`).

    Parameters
    ----------
    tyre : {"straight_tangent", "kluiters", "m", "mc", "mct", "mctr"}
        A string tyre of Table 2.1 without delay (eqs. 2.24, 2.22) or a Magic
        Formula tyre of Table 4.1.
    lateral : bool, optional
        Include the lateral flexibility of the hinge (Fig. 4.7); default yaw only.
    params : mapping, optional
        Parameter values in SI by data/ name; default :func:`load_parameters`.
        Extra names are ignored.
    zeta7 : {"atan", "acos"}, keyword-only
        Form of the Magic Formula's zeta_7 (Appendix I as printed, or MF 6.1).

    Returns
    -------
    TrailingWheel
        A :class:`shimmylib.continuation.ODE` with ``f``, ``jac``, ``jac_p``,
        batched variants, ``params``, ``states``, ``outputs`` and
        ``equilibrium``.

    Raises
    ------
    ModelError
        Unknown model name (the message lists the valid ones).
    ParameterError, StructureError
        Non-physical parameters, or a linearised structure that is not
        positive definite (structural damping undefined).
    """
    return TrailingWheel(_check_tyre(tyre), _check_lateral(lateral), params, _check_zeta7(zeta7))


class TyreOnly(_GeneratedModel):
    """A tyre model driven by a prescribed wheel-centre motion (tyre-only protocol).

    ``u = [y_w, dy_w, ddy_w, psi, dpsi, ddpsi]``; :meth:`forces` returns the
    lateral force and yaw moment the tyre exerts on the wheel, as generalised
    forces conjugate to the inertial ``y_w`` and to ``psi`` (so the work done
    on the wheel is ``integral(Fy dy_w + Mz dpsi)``, eq. 3.5). :meth:`outputs`
    gives the force and moment at the contact patch and the slips.
    """

    def __init__(self, tyre: str, params, zeta7: str = "atan"):
        mod, generated = load_numeric("tyre", tyre, False, zeta7)
        mod = pointwise(mod)
        self._mod = mod
        self._num = _Numeric(mod, params)
        self.name = tyre
        self.zeta7 = zeta7
        self.generated = generated
        self.states: list[str] = list(mod.STATES)
        self.params: dict[str, float] = dict(self._num.default_params)
        self._num.pvec(self.params)

    @property
    def coordinates(self) -> list[str]:
        """The tyre's generalised coordinates (the first ``nq`` states; none for m)."""
        return list(self.states[: self._num.nq])

    def _xu(self, x, u):
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        if x.ndim == 0 or x.shape[0] != len(self.states):
            raise ValueError(
                f"a state of the tyre {self.name} has {len(self.states)} entries "
                f"({', '.join(self.states) or 'none'}); got an array of shape {x.shape}"
            )
        if u.shape[0] != len(INPUT_NAMES):
            raise ValueError(f"u must have {len(INPUT_NAMES)} rows {INPUT_NAMES}, got {u.shape}")
        if x.shape[1:] == u.shape[1:]:
            return np.concatenate([x, u]), x.shape[1:]
        batch = np.broadcast_shapes(x.shape[1:], u.shape[1:])
        x = np.broadcast_to(x, x.shape[:1] + batch)
        u = np.broadcast_to(u, u.shape[:1] + batch)
        return np.concatenate([x, u]), batch

    def evaluate(self, x, u, p=None, *, load: bool = True):
        """``(xdot, load, T)`` at states ``x`` and inputs ``u`` (batched along columns).

        ``load`` is ``(Fy, Mz)`` on the wheel (None with ``load=False``) and
        ``T`` the force and moment at the contact patch. ``p`` is a mapping or
        a parameter vector whose entries may be arrays broadcasting with the
        batch (see :meth:`param_vector`).
        """
        return self._eval(x, u, p, load=load)

    def _eval(self, x, u, p, P=None, load=True):
        num, mod = self._num, self._mod
        P = self._P(p) if P is None else P
        X, _ = self._xu(x, u)
        nq = num.nq
        T = num.tyre(X, P, grad=False)
        XT = np.concatenate([X, T])
        M, F = mod.dyn_val(XT, P)
        qdd = _solve(M, F[:nq]) if nq else F[:0]
        xdot = np.concatenate([X[nq : 2 * nq], qdd, F[nq:]])
        if not load:
            return xdot, None, T
        A, B = mod.axle_val(XT, P)
        load = B - (np.einsum("ij...,j...->i...", A, qdd) if nq else 0.0)
        return xdot, load, T

    def rhs(self, x, u, p=None) -> np.ndarray:
        """dx/dt of the tyre states for wheel-centre input ``u``."""
        return self._eval(x, u, p, load=False)[0]

    def forces(self, x, u, p=None) -> tuple[np.ndarray, np.ndarray]:
        """``(Fy, Mz)`` on the wheel at its centre (N, N m), generalised forces."""
        load = self._eval(x, u, p)[1]
        return load[0], load[1]

    def outputs(self, x, u, p=None) -> dict[str, np.ndarray]:
        """Contact patch force ``Fyc``, moment ``Mzc``, slips and states in deg/mm."""
        P = self._P(p)
        X, _ = self._xu(x, u)
        xdot, load, T = self._eval(x, u, p)
        out = _named_outputs(self._mod, X, P, self.states)
        out["Fyc"], out["Mzc"] = out.pop("Fy"), out.pop("Mz")
        out["Fy"], out["Mz"] = load[0], load[1]
        return out

    def ivp_functions(self, p=None, u=None):
        """``(fun(t, x), jac(t, x))`` for solve_ivp with input ``u(t)``, parameters fixed."""
        P = self._P(p)
        return (
            (lambda t, x: self._eval(x, u(t), None, P, load=False)[0]),
            (lambda t, x: self.jacobians(x, u(t), None, P)[0]),
        )

    def rhs_jacobian(self, x, u, p=None) -> np.ndarray:
        """Exact d(xdot)/dx only (what Newton on the state equations needs; cheaper)."""
        return self.jacobians(x, u, p, outputs=False)[0]

    def jacobians(self, x, u, p=None, P=None, outputs: bool = True):
        """Exact ``(A, B, C, D)``: d(xdot)/dx, d(xdot)/du, d(load)/dx, d(load)/du.

        With ``outputs=False`` only ``(A, B)`` (the load Jacobians are skipped).
        """
        num, mod = self._num, self._mod
        P = self._P(p) if P is None else P
        X, batch = self._xu(x, u)
        nq, nx = num.nq, len(self.states)
        T, T_X, _ = num.tyre(X, P, grad=True, grad_p=False)
        XT = np.concatenate([X, T])
        M, F, M_X, F_XT = mod.dyn_jac_x(XT, P)
        nX = X.shape[0]
        F_X = F_XT[:, :nX] + np.einsum("ij...,jk...->ik...", F_XT[:, nX:], T_X)
        Jfull = np.zeros((nx, nX) + batch)
        if nq:
            qdd = _solve(M, F[:nq])
            M_X = M_X.reshape((nq, nq, nX) + batch)
            rX = F_X[:nq] - np.einsum("ijk...,j...->ik...", M_X, qdd)
            dqdd = _solve(M, rX)
            Jfull[:nq, nq : 2 * nq] = np.eye(nq).reshape((nq, nq) + (1,) * len(batch))
            Jfull[nq : 2 * nq] = dqdd
        Jfull[2 * nq :] = F_X[nq:]
        if not outputs:
            return Jfull[:, :nx], Jfull[:, nx:]
        A_, B_, A_X, B_XT = mod.axle_jac(XT, P)
        L_X = B_XT[:, :nX] + np.einsum("ij...,jk...->ik...", B_XT[:, nX:], T_X)
        if nq:
            A_X = A_X.reshape((2, nq, nX) + batch)
            L_X = L_X - np.einsum("ijk...,j...->ik...", A_X, qdd)
            L_X = L_X - np.einsum("ij...,jk...->ik...", A_, dqdd)
        return Jfull[:, :nx], Jfull[:, nx:], L_X[:, :nx], L_X[:, nx:]

    def coordinate_matrices(self, p=None, *, validate: bool = True):
        """Mass and stiffness matrices ``(M, K)`` of the tyre's coordinates at rest (u = 0).

        ``K = -dF/dq`` of the second-order equations ``M q'' = F``. With
        ``validate=False`` the parameters are not checked, for a sub-structure
        such as the free belt (contact patch mass and stiffnesses set to zero).
        """
        if validate:
            P = self._P(p)
        else:
            src = self.params if p is None else p
            P = np.array([src[n] for n in self._num.param_names], dtype=float)
        nq = self._num.nq
        X = np.zeros(len(self.states) + len(INPUT_NAMES) + 2)
        with np.errstate(all="ignore"):
            M, _F, _MX, _MP, F_XT, _FP = self._mod.dyn_jac(X, P)
        return np.atleast_2d(M), -F_XT[:nq, :nq]

    def state_space(self, p=None):
        """Linearisation at rest (x = 0, u = 0): ``(A, B, C, D)`` for frequency responses.

        ``xdot = A x + B u``, ``(Fy, Mz) = C x + D u`` with ``u`` of
        :data:`shimmylib.tyres.protocol.INPUT_NAMES`.
        """
        return self.jacobians(np.zeros(len(self.states)), np.zeros(len(INPUT_NAMES)), p)

    def __repr__(self) -> str:
        return f"TyreOnly({self.name!r}, states={self.states})"


def tyre_only(
    tyre: str, params: Mapping[str, float] | None = None, *, zeta7: str = "atan"
) -> TyreOnly:
    """A tyre model of Table 4.1 driven by prescribed wheel-centre motion.

    Parameters
    ----------
    tyre : {"straight_tangent", "kluiters", "m", "mc", "mct", "mctr"}
    params : mapping, optional
        SI parameters by data/ name; default :func:`load_parameters`.
    zeta7 : {"atan", "acos"}, keyword-only

    Returns
    -------
    TyreOnly
        Implements :class:`shimmylib.tyres.protocol.TyreOnlyModel`.
    """
    return TyreOnly(_check_tyre(tyre), params, _check_zeta7(zeta7))
