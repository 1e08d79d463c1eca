"""The problem object: an autonomous ODE dx/dt = f(x, p) with named parameters.

Derivatives the user does not supply are computed by complex step through ``f``
when ``f`` is complex-safe (checked once against finite differences), otherwise by
central differences.  Complex numbers never reach a user's ``jac`` or ``jac_p``.
"""

from __future__ import annotations

import copy
import warnings
from collections.abc import Callable, Mapping, Sequence

import numpy as np

__all__ = ["ODE", "ContinuationError"]

_EPS = np.finfo(float).eps
_CSTEP = 1e-20


class ContinuationError(ValueError):
    """Bad input or a failed start, reported in the user's terms."""


class ODE:
    """An autonomous ODE ``dx/dt = f(x, p)`` for continuation.

    Parameters
    ----------
    f : callable
        ``f(x, p) -> ndarray (n,)`` with ``x`` a 1-D array and ``p`` a mapping
        name -> float.
    params : mapping
        Parameter values; copied, never modified by any solver.
    jac : callable, optional
        ``jac(x, p) -> ndarray (n, n)``.  Computed numerically when absent.
    jac_p : callable, optional
        ``jac_p(x, p, name) -> ndarray (n,)``, derivative of ``f`` in one parameter.
    states : sequence of str, optional
        State names; default ``x0, x1, ...`` (the dimension is then taken from the
        first start vector, or from ``n``).
    f_batch : callable, optional
        ``f_batch(X, p) -> (n, m)`` for ``X`` of shape ``(n, m)``: many states at once.
    jac_batch : callable, optional
        ``jac_batch(X, p) -> (m, n, n)``.
    n : int, optional
        Number of states when ``states`` is not given.
    vectorize : bool
        Try ``f(X, p)`` with ``X`` of shape (n, m) as a batch evaluation (checked
        once against single calls).  When that works and ``f`` is complex-safe,
        Jacobians at many points are taken by complex step through the batched
        ``f``, which is exact and much faster than a Python loop over ``jac``.  Set
        False if ``f`` must only ever see 1-D states.
    check_jacobian : bool
        Compare the supplied ``jac`` (and ``jac_p``, per parameter) with
        derivatives of ``f`` (complex step when ``f`` is complex-safe, central
        differences otherwise) the first time each is called, at that state and
        at a nearby one; raise :class:`ContinuationError` naming the entries that
        disagree.  Off by default: it costs ``2 n`` evaluations of ``f`` once.

    Notes
    -----
    Subclasses may override :meth:`f`, :meth:`jac`, :meth:`jac_p`, :meth:`f_batch`
    and :meth:`jac_batch` instead of passing callables.
    """

    #: Exceptions that f and its derivatives raise for parameters or states outside
    #: the system's domain (a negative speed or stiffness): during a continuation
    #: step they mean "step too long", so the step is shortened, not the run ended.
    domain_errors: tuple[type[BaseException], ...] = ()

    def __init__(
        self,
        f: Callable | None = None,
        params: Mapping[str, float] | None = None,
        jac: Callable | None = None,
        jac_p: Callable | None = None,
        states: Sequence[str] | None = None,
        *,
        f_batch: Callable | None = None,
        jac_batch: Callable | None = None,
        n: int | None = None,
        vectorize: bool = True,
        check_jacobian: bool = False,
        domain_errors: tuple[type[BaseException], ...] | None = None,
    ) -> None:
        if domain_errors is not None:
            if not isinstance(domain_errors, tuple) or not all(
                isinstance(e, type) and issubclass(e, Exception) for e in domain_errors
            ):
                raise ContinuationError(
                    f"domain_errors must be a tuple of exception classes, not {domain_errors!r}"
                )
            self.domain_errors = domain_errors
        if f is None and type(self).f is ODE.f:
            raise ContinuationError("ODE needs a right-hand side f(x, p)")
        if f is not None and not callable(f):
            raise ContinuationError("f must be callable as f(x, p)")
        self._f = f
        self._jac = jac
        self._jac_p = jac_p
        self._f_batch_user = f_batch
        self._jac_batch_user = jac_batch
        params = {} if params is None else params
        if not isinstance(params, Mapping):
            raise ContinuationError("params must be a mapping name -> value")
        self.params: dict[str, float] = {str(k): float(v) for k, v in params.items()}
        self._states: list[str] | None = None
        if states is not None:
            self._states = [str(s) for s in states]
            if len(set(self._states)) != len(self._states):
                raise ContinuationError("state names must be unique")
            if n is not None and n != len(self._states):
                raise ContinuationError(f"n={n} but {len(self._states)} state names given")
        elif n is not None:
            self._states = [f"x{i}" for i in range(int(n))]
        self._cstep_x: bool | None = None
        self._auto_batch: bool | None = None if vectorize else False
        self._cstep_p: dict[str, bool] = {}
        if not isinstance(check_jacobian, bool | np.bool_):
            raise ContinuationError(f"check_jacobian must be True or False, not {check_jacobian!r}")
        # what is still to be checked: "x" for jac, parameter names for jac_p
        self._to_check: set[str] | None = {"x"} if check_jacobian else None

    # ------------------------------------------------------------------ structure
    @property
    def states(self) -> list[str]:
        """Names of the state components."""
        if self._states is None:
            raise ContinuationError("the number of states is not known yet; pass states= or n=")
        return list(self._states)

    @property
    def n(self) -> int | None:
        """Number of states, or None before it is known."""
        return None if self._states is None else len(self._states)

    @property
    def has_jac(self) -> bool:
        """True when an analytic state Jacobian is available."""
        return self._jac is not None or type(self).jac is not ODE.jac

    @property
    def has_jac_p(self) -> bool:
        """True when an analytic parameter derivative is available."""
        return self._jac_p is not None or type(self).jac_p is not ODE.jac_p

    @property
    def has_batch(self) -> bool:
        """True when vectorised evaluation is supplied (or f was found to vectorise)."""
        return (
            self._f_batch_user is not None
            or type(self).f_batch is not ODE.f_batch
            or bool(self._auto_batch)
        )

    def _batch_ok(self, X: np.ndarray, p: Mapping[str, float]) -> bool:
        """Whether f(X, p) with X (n, m) evaluates column by column (tested once)."""
        if self._auto_batch is None:
            self._auto_batch = False
            try:
                Y = np.column_stack([X[:, 0], X[:, 0] * (1 + 1e-3) + 1e-3, X[:, 0] * 0.5])
                with np.errstate(all="ignore"), warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    out = np.asarray(self.f(Y, p))
                    ref = np.stack([np.asarray(self.f(Y[:, i].copy(), p)) for i in range(3)], 1)
                self._auto_batch = bool(
                    out.shape == ref.shape
                    and np.all(np.isfinite(out))
                    and np.allclose(out, ref, rtol=1e-13, atol=1e-300)
                )
            except Exception:  # any failure just means: evaluate column by column
                self._auto_batch = False
        return self._auto_batch

    def check_param(self, name: str) -> None:
        """Raise a clear error if ``name`` is not a parameter."""
        if name not in self.params:
            known = ", ".join(sorted(self.params)) or "(none)"
            raise ContinuationError(f"unknown parameter {name!r}; the system has: {known}")

    def check_state(self, x: Sequence[float], what: str = "x0") -> np.ndarray:
        """Return ``x`` as a float vector of the right length, fixing ``n`` if unknown."""
        x = np.asarray(x, dtype=float)
        if x.ndim != 1:
            raise ContinuationError(f"{what} must be a 1-D vector, got shape {x.shape}")
        if self._states is None:
            self._states = [f"x{i}" for i in range(x.size)]
        if x.size != len(self._states):
            raise ContinuationError(
                f"{what} has length {x.size} but the system has {len(self._states)} states "
                f"({', '.join(self._states)})"
            )
        if not np.all(np.isfinite(x)):
            raise ContinuationError(f"{what} contains non-finite values")
        return x

    def replace(self, **values: float) -> ODE:
        """A copy of the system with some parameter values replaced; this one is unchanged.

        The copy shares the (immutable) right-hand side and its derivatives,
        so it costs nothing; what the copy learns about ``f`` (complex-step
        safety, vectorisation) is its own.
        """
        new = copy.copy(self)
        new.params = self.with_params(**values)
        new._cstep_p = dict(self._cstep_p)
        return new

    def with_params(self, **values: float) -> dict[str, float]:
        """A new parameter dict with some values replaced."""
        p = dict(self.params)
        for k, v in values.items():
            self.check_param(k)
            p[k] = float(v)
        return p

    # ------------------------------------------------------------------ evaluation
    def f(self, x: np.ndarray, p: Mapping[str, float] | None = None) -> np.ndarray:
        """Right-hand side at one state."""
        p = self.params if p is None else p
        return np.asarray(self._f(x, p))

    def jac(self, x: np.ndarray, p: Mapping[str, float] | None = None) -> np.ndarray:
        """State Jacobian ``df/dx`` (n, n)."""
        p = self.params if p is None else p
        if self._jac is not None:
            J = np.asarray(self._jac(x, p), dtype=float)
            n = np.size(x)
            if J.shape != (n, n):
                raise ContinuationError(
                    f"the jac supplied returned an array of shape {J.shape} at a state of "
                    f"{n} entries; it must return the ({n}, {n}) matrix df/dx"
                )
            if self._to_check is not None and "x" in self._to_check:
                self._to_check.discard("x")
                self._check_supplied(np.asarray(x, dtype=float), p, None, J)
            return J
        return self._numjac(np.asarray(x, dtype=float), p)

    def f_and_jac(
        self, x: np.ndarray, p: Mapping[str, float] | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``f`` and ``df/dx`` at one state, as :meth:`f` and :meth:`jac` give them.

        A model that computes both in one evaluation (the generated trailing wheels)
        overrides this; Newton steps of the Hopf and fold systems need both.
        """
        return self.f(x, p), self.jac(x, p)

    def jac_p(self, x: np.ndarray, p: Mapping[str, float] | None, name: str) -> np.ndarray:
        """Parameter derivative ``df/dp[name]`` (n,)."""
        p = self.params if p is None else p
        if self._jac_p is not None:
            d = np.asarray(self._jac_p(x, p, name), dtype=float)
            if d.shape != np.shape(x):
                raise ContinuationError(
                    f"the jac_p supplied returned an array of shape {d.shape} for parameter "
                    f"{name!r}; it must return df/d{name} of the state's shape {np.shape(x)}"
                )
            if self._to_check is not None and ("p:" + name) not in self._to_check:
                self._to_check.add("p:" + name)  # checked once per parameter
                self._check_supplied(np.asarray(x, dtype=float), p, name, d)
            return d
        return self._numjac_p(np.asarray(x, dtype=float), p, name)

    def f_batch(self, X: np.ndarray, p: Mapping[str, float] | None = None) -> np.ndarray:
        """Right-hand side at many states: ``X`` (n, m) -> (n, m)."""
        p = self.params if p is None else p
        if self._f_batch_user is not None:
            return np.asarray(self._f_batch_user(X, p))
        if type(self).f_batch is ODE.f_batch and self._batch_ok(X, p):
            return np.asarray(self.f(X, p))
        return np.stack([self.f(X[:, i], p) for i in range(X.shape[1])], axis=1)

    def jac_batch(self, X: np.ndarray, p: Mapping[str, float] | None = None) -> np.ndarray:
        """State Jacobians at many states: ``X`` (n, m) -> (m, n, n)."""
        p = self.params if p is None else p
        if self._jac_batch_user is not None:
            return np.asarray(self._jac_batch_user(X, p), dtype=float)
        if self._batchable(X, p) and self._complex_ok_x(X[:, 0], p):
            n, m = X.shape
            h = _CSTEP
            Xc = X[:, :, None] + 1j * h * np.eye(n)[:, None, :]
            out = self.f_batch(Xc.reshape(n, m * n), p).reshape(n, m, n)
            return np.ascontiguousarray(np.transpose(out.imag / h, (1, 0, 2)))
        return np.stack([self.jac(X[:, i], p) for i in range(X.shape[1])], axis=0)

    def jac_p_batch(self, X: np.ndarray, p: Mapping[str, float], name: str) -> np.ndarray:
        """Parameter derivatives at many states: ``X`` (n, m) -> (n, m)."""
        # Complex step through a vectorised f is exact and beats a Python loop over
        # the user's jac_p (which is still used when f is not complex-safe).
        if self._batchable(X, p) and self._complex_ok_p(X[:, 0], p, name):
            q = dict(p)
            h = _CSTEP * max(1.0, abs(p[name]))
            q[name] = p[name] + 1j * h
            return np.asarray(self.f_batch(X.astype(complex), q)).imag / h
        if not self.has_jac_p and self._batchable(X, p):
            h = _EPS ** (1 / 3) * max(1.0, abs(p[name]))
            qp, qm = dict(p), dict(p)
            qp[name] += h
            qm[name] -= h
            return (self.f_batch(X, qp) - self.f_batch(X, qm)) / (2 * h)
        return np.stack([self.jac_p(X[:, i], p, name) for i in range(X.shape[1])], axis=1)

    def _batchable(self, X: np.ndarray, p: Mapping[str, float]) -> bool:
        if self._f_batch_user is not None or type(self).f_batch is not ODE.f_batch:
            return True
        return self._batch_ok(X, p)

    # ------------------------------------------------------------------ numerics
    def _complex_ok_x(self, x: np.ndarray, p: Mapping[str, float]) -> bool:
        if self._cstep_x is None:
            rng = np.random.default_rng(12345)
            v = rng.standard_normal(x.size)
            v /= np.linalg.norm(v)
            self._cstep_x = _probe(lambda z: self.f(x + z * v, p), x, v)
        return self._cstep_x

    def _complex_ok_p(self, x: np.ndarray, p: Mapping[str, float], name: str) -> bool:
        if name not in self._cstep_p:
            scale = max(1.0, abs(p[name]))

            def g(z: complex) -> np.ndarray:
                q = dict(p)
                q[name] = p[name] + z * scale
                return self.f(x, q)

            self._cstep_p[name] = _probe(g, x, None)
        return self._cstep_p[name]

    def _numjac(self, x: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        n = x.size
        if self._complex_ok_x(x, p):
            if self._batchable(x[:, None], p):
                Xc = x[:, None] + 1j * _CSTEP * np.eye(n)
                return np.asarray(self.f_batch(Xc, p)).imag / _CSTEP
            J = np.empty((n, n))
            for k in range(n):
                xc = x.astype(complex)
                xc[k] += 1j * _CSTEP
                J[:, k] = self.f(xc, p).imag / _CSTEP
            return J
        J = np.empty((n, n))
        for k in range(n):
            h = _EPS ** (1 / 3) * max(1.0, abs(x[k]))
            xp, xm = x.copy(), x.copy()
            xp[k] += h
            xm[k] -= h
            J[:, k] = (self.f(xp, p) - self.f(xm, p)) / (xp[k] - xm[k])
        return J

    def _numjac_p(self, x: np.ndarray, p: Mapping[str, float], name: str) -> np.ndarray:
        scale = max(1.0, abs(p[name]))
        if self._complex_ok_p(x, p, name):
            q = dict(p)
            h = _CSTEP * scale
            q[name] = p[name] + 1j * h
            return self.f(x.astype(complex), q).imag / h
        h = _EPS ** (1 / 3) * scale
        qp, qm = dict(p), dict(p)
        qp[name] += h
        qm[name] -= h
        return (self.f(x, qp) - self.f(x, qm)) / (2 * h)

    def _check_supplied(
        self, x: np.ndarray, p: Mapping[str, float], name: str | None, supplied: np.ndarray
    ) -> None:
        """Compare a supplied jac (name None) or jac_p column with derivatives of f."""
        what = "jac" if name is None else f"jac_p for {name!r}"
        rng = np.random.default_rng(2024)
        # at the state of the first call, and at a nearby one: terms that vanish at
        # an equilibrium (often the origin) are then checked too
        x2 = x + 1e-2 * (1.0 + np.abs(x)) * rng.standard_normal(x.size)
        for k, xk in enumerate((x, x2)):
            given = supplied if k == 0 else self._supplied(xk, p, name)
            if name is None:
                exact = self._complex_ok_x(xk, p)
                ref = self._numjac(xk, p)
            else:
                exact = self._complex_ok_p(xk, p, name)
                ref = self._numjac_p(xk, p, name)
            rtol = 1e-8 if exact else 1e-5
            given2, ref2 = np.atleast_2d(given.T).T, np.atleast_2d(ref.T).T
            row = np.max(np.abs(ref2), axis=1, keepdims=True)
            tol = rtol * (np.abs(ref2) + 1e-2 * row) + 1e-12
            bad = np.argwhere(~(np.abs(given2 - ref2) <= tol))
            if bad.size == 0:
                continue
            names = self.states
            lines = []
            for i, j in bad[:8]:
                where = f"df[{names[i]}]/d{names[j]}" if name is None else f"df[{names[i]}]/d{name}"
                lines.append(f"{where}: supplied {given2[i, j]:.6g}, from f {ref2[i, j]:.6g}")
            more = f" (and {len(bad) - 8} more)" if len(bad) > 8 else ""
            at = "the first state it was called at" if k == 0 else "a state near the first one"
            how = "complex step" if exact else "central differences"
            count = f"{len(bad)} {'entry' if len(bad) == 1 else 'entries'}{more}"
            raise ContinuationError(
                f"the {what} supplied disagrees with {how} of f at {at}, x = {xk.tolist()}, in "
                f"{count}:\n  " + "\n  ".join(lines)
            )

    def _supplied(self, x: np.ndarray, p: Mapping[str, float], name: str | None) -> np.ndarray:
        if name is None:
            return np.asarray(self._jac(x, p), dtype=float)
        return np.asarray(self._jac_p(x, p, name), dtype=float)

    def __repr__(self) -> str:
        n = "?" if self._states is None else len(self._states)
        return f"ODE(n={n}, params={self.params!r})"


def _probe(g: Callable[[complex], np.ndarray], x: np.ndarray, v: np.ndarray | None) -> bool:
    """True if complex step through ``g`` agrees with central differences."""
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = np.asarray(g(1j * _CSTEP))
        if not np.iscomplexobj(out) or not np.all(np.isfinite(out)):
            return False
        d_cs = out.imag / _CSTEP
        h = 1e-6
        d_fd = (np.asarray(g(h)).real - np.asarray(g(-h)).real) / (2 * h)
    except (TypeError, ValueError, ArithmeticError):
        return False
    scale = max(np.max(np.abs(d_fd)), np.max(np.abs(d_cs)), 1e-300)
    return bool(np.max(np.abs(d_cs - d_fd)) <= 1e-5 * scale + 1e-8)
