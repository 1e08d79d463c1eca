"""Time simulation of any model: scipy's ``solve_ivp`` with the exact Jacobian.

The contact patch (0.01 kg on a 1.2e5 N/m carcass spring) makes the models
stiff, so the default method is Radau with the model's analytic Jacobian.
Events and outputs are named. A run that stops before its end (a failed
step, a state that blows up, a terminal event) is reported in plain words
with the time reached; with ``check=True`` a failure raises
:class:`SimulationError`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["SimulationError", "SimulationResult", "simulate"]

STIFF_METHODS = ("Radau", "BDF", "LSODA")

# A single run evaluates the generated code on Python floats (symbolic.pointwise), a
# batch on numpy arrays. Measured on mct (2 s, rtol 1e-4): 4 runs 4.5 s one by one
# against 4.3 s as a batch, 8 runs 9.9 s against 5.5 s; 2 runs (6 s) 3.9 s against 9.1 s.
_BATCH_FROM = 4


class SimulationError(RuntimeError):
    """A simulation that did not reach the end of its time span."""


@dataclass
class SimulationResult:
    """The outcome of :func:`simulate`.

    Attributes
    ----------
    t : ndarray (m,)
        Output times (s).
    x : ndarray (n, m)
        States at those times.
    states : list of str
    outputs : dict name -> ndarray (m,)
        Named outputs of the model at every time (forces, slips, deg, mm).
    events : dict name -> ndarray
        Times at which each named event occurred.
    completed : bool
        True if the run reached the end of ``t_span``.
    t_reached : float
    message : str
    sol : OdeSolution or None
        Dense output when requested.
    """

    t: np.ndarray
    x: np.ndarray
    states: list[str]
    outputs: dict[str, np.ndarray] = field(default_factory=dict)
    events: dict[str, np.ndarray] = field(default_factory=dict)
    completed: bool = True
    t_reached: float = 0.0
    message: str = ""
    sol: object = None

    def __getitem__(self, name: str) -> np.ndarray:
        """A state or an output by name."""
        if name in self.states:
            return self.x[self.states.index(name)]
        if name in self.outputs:
            return self.outputs[name]
        raise KeyError(
            f"{name!r} is neither a state ({', '.join(self.states)}) nor an output "
            f"({', '.join(self.outputs)})"
        )

    def period_orbit(self, periods: int = 1, state: str = "psi") -> tuple[np.ndarray, np.ndarray]:
        """The last ``periods`` periods, between two upward zero crossings of ``state``.

        Returns ``(t, X)`` with ``X`` of shape (m, n), ready to start a cycle
        continuation (:func:`shimmylib.continuation.cycles`).
        """
        y = self[state]
        up = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
        if len(up) < periods + 1:
            raise ValueError(
                f"the history holds fewer than {periods + 1} upward zero crossings of {state}"
            )
        i0, i1 = up[-1 - periods], up[-1]
        return self.t[i0 : i1 + 1] - self.t[i0], self.x[:, i0 : i1 + 1].T

    def to_frame(self):
        """A pandas DataFrame indexed by time, states and outputs as columns."""
        import pandas as pd

        data = {s: self.x[i] for i, s in enumerate(self.states)}
        data.update({k: np.broadcast_to(v, self.t.shape) for k, v in self.outputs.items()})
        return pd.DataFrame(data, index=pd.Index(self.t, name="t"))

    def __repr__(self) -> str:
        state = "completed" if self.completed else f"stopped at t = {self.t_reached:.6g} s"
        ev = ", ".join(f"{k}: {len(v)}" for k, v in self.events.items())
        return f"<SimulationResult: {len(self.t)} points, {state}{'; events ' + ev if ev else ''}>"


def _event(fn: Callable, name: str, terminal: bool, direction: float) -> Callable:
    def ev(t, x):
        return fn(t, x)

    ev.terminal = terminal
    ev.direction = direction
    ev.__name__ = name
    return ev


def simulate(
    model,
    t_end: float | tuple[float, float],
    *,
    x0,
    params: Mapping[str, float] | None = None,
    u: Callable[[float], np.ndarray] | None = None,
    method: str = "Radau",
    t_eval=None,
    events: Mapping[str, Callable | tuple] | None = None,
    rtol: float = 1e-8,
    atol: float | np.ndarray = 1e-10,
    max_step: float = np.inf,
    blowup: float = 1e3,
    dense_output: bool = False,
    check: bool = True,
    progress: Callable[[float, float], None] | None = None,
    time_limit: float | None = None,
) -> SimulationResult | list[SimulationResult]:
    """Integrate a model from ``x0`` to ``t_end`` with its exact Jacobian.

    The one time simulation of the package: for a suspension model
    (:func:`shimmylib.trailing_wheel`, or any object with ``states``,
    ``params``, ``ivp_functions`` and ``outputs``) and for a tyre-only model
    driven by a wheel-centre motion ``u(t)``.

    Parameters
    ----------
    model : TrailingWheel or TyreOnly
        A :func:`shimmylib.trailing_wheel` system (autonomous) or a
        :func:`shimmylib.tyre_only` tyre, which then needs the input ``u``.
    t_end : float or (t0, t1)
        End time (s), starting at 0, or the time span.
    x0 : array_like (n,) or (n, k), keyword
        Initial state, by the order of ``model.states``. With ``k`` columns,
        ``k`` runs of an autonomous model are integrated together as one
        block-diagonal system (the batched right-hand side), which costs
        little more than one run; a list of ``k`` results is returned. Events
        are not available for batches.
    params : mapping, optional
        Parameters changed from the model's own (``model.params``).
    u : callable, optional
        ``u(t) -> (6,)`` wheel-centre motion for a tyre-only model.
    method : {"Radau", "BDF", "LSODA", "CVODE"} or any solve_ivp method
        Stiff methods get the analytic Jacobian. "CVODE" is SUNDIALS' BDF in C
        (scikit-sundae, see :mod:`shimmylib.analysis.cvode`): several times
        quicker on the contact-patch models; no events and no dense output. At a
        given ``rtol`` its error is a few times Radau's (measured 4-40x on the
        thesis models): ask it for a tighter tolerance, which costs little there.
    t_eval : array_like, optional
        Output times; default the solver's steps.
    events : mapping name -> callable or (callable, terminal, direction)
        ``g(t, x)``; zero crossings are reported under their names.
    rtol, atol, max_step : solver tolerances.
    blowup : float
        The run stops (and reports) when any state exceeds this magnitude.
    dense_output : bool
    check : bool
        Raise :class:`SimulationError` when the run does not reach ``t1`` for
        any reason other than a terminal user event or the time limit.
    progress : callable, optional
        ``progress(t, t1)``, called after every step (e.g. to drive a bar).
    time_limit : float, optional
        Wall time (s) after which the run stops cleanly: the result holds the
        states up to the time reached, ``completed`` is False and ``message``
        says so.

    Returns
    -------
    SimulationResult, or a list of them for a batch of initial states.
    """
    t_span = (0.0, float(t_end)) if np.ndim(t_end) == 0 else tuple(map(float, t_end))
    if len(t_span) != 2 or not t_span[1] > t_span[0]:
        raise ValueError(f"t_end must be a time after the start or a span (t0, t1), not {t_end}")
    if time_limit is not None and not float(time_limit) > 0:
        raise ValueError(f"time_limit must be a positive number of seconds, not {time_limit!r}")
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be callable as progress(t, t_end), not {progress!r}")
    watch = _watch(progress, time_limit, t_span[1])
    x0 = np.asarray(x0, dtype=float)
    states = list(model.states)
    if not np.all(np.isfinite(x0)):
        raise ValueError(f"x0 must be finite numbers, got {x0.tolist()}")
    if x0.ndim == 2 and x0.shape[0] == len(states):
        if events or u is not None:
            raise ValueError("a batch of initial states takes no events and no input u")
        return _simulate_batch(
            model,
            x0,
            t_span,
            params,
            method,
            t_eval,
            rtol,
            atol,
            max_step,
            blowup,
            check,
            watch,
            time_limit,
            progress,
        )
    if x0.shape != (len(states),):
        raise ValueError(
            f"x0 must have {len(states)} entries ({', '.join(states)}) or be a batch "
            f"({len(states)}, k), got shape {x0.shape}"
        )
    p = dict(model.params) if params is None else dict(model.params, **dict(params))
    tyre_only = hasattr(model, "rhs")
    if tyre_only and u is None:
        raise ValueError("a tyre-only model needs the wheel-centre motion u(t)")
    fun, jac = model.ivp_functions(p, u)

    out = _solve(fun, jac, x0, t_span, method, t_eval, events, rtol, atol, max_step, blowup,
                 dense_output, watch, time_limit, progress)  # fmt: skip
    if check and out.failed:
        raise SimulationError(out.message)
    sol = out.sol
    ok = np.all(np.isfinite(sol.y), axis=0)
    t, x = sol.t[ok], sol.y[:, ok]
    outputs: dict[str, np.ndarray] = {}
    if t.size:
        if tyre_only:
            U = np.stack([np.asarray(u(ti), dtype=float) for ti in t], axis=1)
            outputs = model.outputs(x, U, p)
        else:
            outputs = model.outputs(x, p)
    return SimulationResult(
        t=t, x=x, states=states, outputs=outputs, events=out.events,
        completed=out.completed, t_reached=out.t_reached, message=out.message,
        sol=sol.sol if dense_output else None,
    )  # fmt: skip


@dataclass
class _Outcome:
    sol: Any
    events: dict[str, np.ndarray]
    completed: bool
    failed: bool  # stopped short for a reason other than a terminal event or the time limit
    t_reached: float
    message: str


def _solve(fun, jac, x0, t_span, method, t_eval, events, rtol, atol, max_step, blowup,
           dense_output, watch, time_limit, progress=None) -> _Outcome:  # fmt: skip
    """solve_ivp with the named events, the blow-up stop and the watch; what happened, in words."""
    if method == "CVODE":
        if events:
            raise ValueError(
                "method='CVODE' takes no events; use one of solve_ivp's methods "
                "(Radau, BDF, LSODA) for a run with events"
            )
        if dense_output:
            raise ValueError("method='CVODE' has no dense output; give t_eval instead")
        return _solve_cvode(fun, jac, x0, t_span, t_eval, rtol, atol, max_step, blowup,
                            progress, time_limit)  # fmt: skip
    names: list[str] = []
    ev_list = []
    for name, spec in (events or {}).items():
        fn, terminal, direction = (spec, False, 0.0) if callable(spec) else spec
        names.append(name)
        ev_list.append(_event(fn, name, terminal, direction))
    ev_list.append(_event(lambda t, x: blowup - np.max(np.abs(x)), "blow-up", True, -1.0))
    if watch is not None:
        ev_list.append(watch)
    kwargs = {"jac": jac} if method in STIFF_METHODS else {}
    with np.errstate(all="ignore"):
        sol = solve_ivp(
            fun, t_span, x0, method=method, t_eval=t_eval, events=ev_list, rtol=rtol,
            atol=atol, max_step=max_step, dense_output=dense_output, **kwargs,
        )  # fmt: skip
    t_reached = float(sol.t[-1]) if sol.t.size else float(t_span[0])
    i_blow = len(names)
    blew = len(sol.t_events[i_blow]) > 0
    timed_out = watch is not None and len(sol.t_events[-1]) > 0 and time_limit is not None
    finite = bool(np.all(np.isfinite(sol.y)))
    user_stop = sol.status == 1 and not blew and not timed_out
    completed = sol.status == 0 and finite
    stop = [n for i, n in enumerate(names) if len(sol.t_events[i])]
    message = _message(
        t_span, t_reached, timed_out=timed_out, time_limit=time_limit,
        t_blowup=sol.t_events[i_blow][0] if blew else None, blowup=blowup, finite=finite,
        solver_failed=sol.status == -1, solver_message=sol.message,
        stop=stop if user_stop else None,
    )  # fmt: skip
    events_out = {n: np.asarray(sol.t_events[i]) for i, n in enumerate(names)}
    failed = not completed and not user_stop and not timed_out
    return _Outcome(sol, events_out, completed, failed, t_reached, message)


def _message(t_span, t_reached, *, timed_out, time_limit, t_blowup, blowup, finite,
             solver_failed, solver_message, stop) -> str:  # fmt: skip
    """How a run ended, in words (both integrators' runs)."""
    of = f"(of {t_span[1]:g} s)"
    if timed_out:
        return f"stopped at the wall-time limit of {time_limit:g} s at t = {t_reached:.6g} s {of}"
    if t_blowup is not None:
        return f"the run blew up: a state exceeded {blowup:g} at t = {t_blowup:.6g} s {of}"
    if not finite:
        return f"the states became non-finite near t = {t_reached:.6g} s {of}"
    if solver_failed:
        return f"the solver failed at t = {t_reached:.6g} s {of}: {solver_message}"
    if stop:
        return f"stopped by event {', '.join(stop)} at t = {t_reached:.6g} s"
    return f"reached t = {t_reached:.6g} s"


def _solve_cvode(fun, jac, x0, t_span, t_eval, rtol, atol, max_step, blowup, progress,
                 time_limit) -> _Outcome:  # fmt: skip
    """The run on CVODE (:mod:`.cvode`), reported as a solve_ivp run is."""
    from types import SimpleNamespace

    from .cvode import solve_cvode

    with np.errstate(all="ignore"):
        run = solve_cvode(fun, jac, x0, t_span, t_eval, rtol, atol, max_step, blowup,
                          progress, time_limit)  # fmt: skip
    finite = bool(np.all(np.isfinite(run.y)))
    timed_out = run.status == "time limit"
    completed = run.status == "completed" and finite
    message = _message(
        t_span, run.t_reached, timed_out=timed_out, time_limit=time_limit,
        t_blowup=run.t_blowup, blowup=blowup, finite=finite,
        solver_failed=run.status == "failed", solver_message=run.solver_message, stop=None,
    )  # fmt: skip
    sol = SimpleNamespace(t=run.t, y=run.y, sol=None)
    return _Outcome(sol, {}, completed, not completed and not timed_out, run.t_reached, message)


def _watch(progress, time_limit, t_end):
    """A terminal event that reports progress and crosses zero at the wall-time limit.

    solve_ivp evaluates events after every step, so this is the one hook into
    its loop; the value changes sign once the limit has passed, and the run
    stops at the step where it did, with everything before it kept.
    """
    if progress is None and time_limit is None:
        return None
    deadline = None if time_limit is None else time.monotonic() + float(time_limit)
    last = [-np.inf]  # latest time reported
    state = {"t_ok": -np.inf, "t_mark": None}  # the root, frozen once the limit has passed

    def g(t, x):
        if progress is not None and t > last[0]:
            last[0] = t
            progress(float(t), float(t_end))
        if deadline is None:
            return 1.0
        if state["t_mark"] is None:
            if time.monotonic() < deadline:
                state["t_ok"] = max(state["t_ok"], t)
                return 1.0
            # from now on a function of t alone, so that the root search is consistent
            t_ok = state["t_ok"] if np.isfinite(state["t_ok"]) else t
            state["t_mark"] = 0.5 * (t_ok + t) if t > t_ok else t
        return state["t_mark"] - t

    return _event(g, "wall-time limit", True, -1.0)


def _simulate_batch(model, X0, t_span, params, method, t_eval, rtol, atol, max_step, blowup,
                    check, watch=None, time_limit=None,
                    progress=None) -> list[SimulationResult]:  # fmt: skip
    """k runs of an autonomous model as one system with a block-diagonal Jacobian.

    Fewer than ``_BATCH_FROM`` runs without a watch go one after the other instead.
    """
    n, k = X0.shape
    # (CVODE: a batch is one callback a step for all runs, quicker from two runs on)
    if 1 < k < _BATCH_FROM and watch is None and method != "CVODE":
        return [
            _simulate_batch(model, X0[:, [j]], t_span, params, method, t_eval, rtol, atol,
                            max_step, blowup, check)[0]
            for j in range(k)
        ]  # fmt: skip
    p = dict(model.params) if params is None else dict(model.params, **dict(params))
    states = list(model.states)

    if k == 1:  # one run: the single-state functions (Python floats, see symbolic.pointwise)
        rhs, jac = model.ivp_functions(p)
    else:
        P = model.param_vector(p)  # checked once, not at every step

        def rhs(t, y):
            return model.f_batch(y.reshape(n, k, order="F"), P).ravel(order="F")

        # the diagonal blocks' places, for one vectorised assignment (scipy's block_diag
        # took 150 us a call: a tenth of the two 80 s runs of Fig. 5.13 on CVODE)
        ib = np.arange(k)[:, None, None] * n
        rows = np.broadcast_to(ib + np.arange(n)[None, :, None], (k, n, n))
        cols = np.broadcast_to(ib + np.arange(n)[None, None, :], (k, n, n))

        def jac(t, y):
            J = np.zeros((n * k, n * k))
            J[rows, cols] = model.jac_batch(y.reshape(n, k, order="F"), P)
            return J

        if method == "CVODE" and callable(getattr(model, "ivp_into", None)):  # in-place f
            rhs.into = model.ivp_into(P, runs=k)

    cvode = method == "CVODE"  # no dense output: the output times themselves
    out = _solve(rhs, jac, X0.ravel(order="F"), t_span, method, t_eval if cvode else None, None,
                 rtol, atol, max_step, blowup, not cvode, watch, time_limit, progress)  # fmt: skip
    if check and out.failed:
        raise SimulationError(out.message)
    sol, t_reached, completed, message = out.sol, out.t_reached, out.completed, out.message
    if cvode:
        t, Y = sol.t, sol.y
    else:
        t = np.asarray(t_eval, dtype=float) if t_eval is not None else sol.t
        t = t[(t >= t_span[0]) & (t <= t_reached)]
        Y = sol.sol(t)
    runs = []
    for j in range(k):
        x = Y[j * n : (j + 1) * n]
        runs.append(SimulationResult(
            t=t, x=x, states=states, outputs=model.outputs(x, p) if t.size else {},
            completed=completed, t_reached=t_reached, message=message,
        ))  # fmt: skip
    return runs
