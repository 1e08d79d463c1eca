"""SUNDIALS' CVODE (variable-order BDF, in C) for :func:`shimmylib.simulate`.

scipy's ``solve_ivp`` runs its Radau and BDF steps in Python; on the stiff
contact-patch models a step costs far more than the model evaluations it
makes. CVODE (through scikit-sundae) steps in C and calls back only for the
right-hand side and the Jacobian (dense, exact); a model that writes its
right-hand side in place (``fun.into``, the compiled trailing wheels) skips the
returned array. Measured on the runs of Fig. 5.13 (model mct at large slip, two
runs of 6 s, ``benchmarks/bench_simulate.py``): at rtol 1e-6, Radau 14.2 s and
CVODE 1.5 s (both runs as one system), with psi within 1.4e-7 and 6.4e-7 rad of
a reference; at rtol 1e-4, 4.8 s and 1.5 s.

With output times and without a progress callback or a wall-time limit the
run is one call into SUNDIALS; with either, it advances output time by output
time (CVODE interpolates to each). Both stop at least every 1/1000 of the span
and every 10 ms, so that CVODE's limit on the steps between two stops ends a
run that stalls,
and the callback and the limit are served without a Python call per internal
step. Without output times every internal step is an output. A state that
passes ``blowup`` stops the run through CVODE's root finding.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["CvodeRun", "solve_cvode"]

CHECKPOINTS = 1000  # the span is crossed in at least this many calls
CHECKPOINT_DT = 0.01  # s, and checkpoints at most this far apart (up to MAX_CHECKPOINTS)
MAX_CHECKPOINTS = 200_000
# internal steps between two stops before the run gives up: 10^6 steps per second of
# simulated time, some 100 times what the stiff contact patch of Fig. 5.13 needs
MAX_STEPS_PER_CALL = 10_000


@dataclass
class CvodeRun:
    """What a CVODE run gave: output times and states, and how it ended."""

    t: np.ndarray
    y: np.ndarray
    status: str  # "completed", "blow-up", "time limit" or "failed"
    t_reached: float
    t_blowup: float | None = None
    solver_message: str = ""


def solve_cvode(
    fun: Callable[[float, np.ndarray], np.ndarray],
    jac: Callable[[float, np.ndarray], np.ndarray],
    x0: np.ndarray,
    t_span: tuple[float, float],
    t_eval: np.ndarray | None,
    rtol: float,
    atol: float | np.ndarray,
    max_step: float,
    blowup: float,
    progress: Callable[[float, float], None] | None = None,
    time_limit: float | None = None,
) -> CvodeRun:
    """Integrate ``x' = fun(t, x)`` with CVODE's BDF and the Jacobian ``jac(t, x)``.

    ``t_eval`` None keeps every internal step as an output (one Python call per
    step). Otherwise only those times are kept. The wall-time limit is looked at
    between checkpoints (1/1000 of the span), so a run may pass it by that much.
    """
    try:
        from sksundae.cvode import CVODE
    except ImportError as exc:  # pragma: no cover - a dependency of the package
        raise ImportError("method='CVODE' needs scikit-sundae (pip install scikit-sundae)") from exc
    t0, t1 = (float(t) for t in t_span)
    x0 = np.asarray(x0, dtype=float)
    t_out = None
    if t_eval is not None:
        t_out = np.asarray(t_eval, dtype=float)
        if t_out.ndim != 1 or np.any(~((t_out >= t0) & (t_out <= t1))):
            raise ValueError(f"t_eval must hold times within t_span ({t0:g}, {t1:g})")
    # a model's own in-place right-hand side (TrailingWheel.ivp_functions) skips the
    # array a call returns: a third of the time of a run goes to these calls
    into = getattr(fun, "into", None)

    def rhs(t, y, yp):
        yp[:] = fun(t, y)

    def jacfn(t, y, yp, JJ):
        JJ[:, :] = jac(t, y)

    options = dict(
        method="BDF", rtol=rtol, atol=atol, jacfn=jacfn, linsolver="dense",
        max_step=0.0 if not np.isfinite(max_step) else float(max_step),
        max_num_steps=MAX_STEPS_PER_CALL,
    )  # fmt: skip
    if np.isfinite(blowup):

        def grows(t, y, e):
            e[0] = blowup - np.max(np.abs(y))

        grows.terminal, grows.direction = [True], [-1]
        options.update(eventsfn=grows, num_events=1)
    solver = CVODE(into if into is not None else rhs, **options)
    if t_out is not None and progress is None and time_limit is None:
        return _in_one_call(solver, x0, t0, t1, t_out, _checkpoints(t0, t1))
    solver.init_step(t0, x0)
    deadline = None if time_limit is None else time.monotonic() + float(time_limit)
    if t_out is None:  # every step is an output: no checkpoints needed
        return _step_by_step(solver, x0, t0, t1, progress, deadline)
    stops = np.union1d(t_out[t_out > t0], _checkpoints(t0, t1))
    keep = np.isin(stops, t_out)
    ts: list[float] = [t0] if np.any(t_out == t0) else []
    ys: list[np.ndarray] = [x0.copy()] if ts else []
    status, t_reached, t_blow, msg = "completed", t0, None, ""
    for target, kept in zip(stops, keep, strict=True):
        r = solver.step(target, tstop=t1)
        if not r.success:
            status, msg = "failed", str(r.message)
            t_reached = max(t_reached, float(r.t)) if np.isfinite(r.t) else t_reached
            break
        t_reached = float(r.t)
        if r.status == 2:  # a root: the blow-up stop
            status, t_blow = "blow-up", _root_time(r)
            break
        if kept:
            ts.append(t_reached)
            ys.append(np.array(r.y, dtype=float))
        if progress is not None:
            progress(t_reached, t1)
        if deadline is not None and time.monotonic() > deadline:
            status = "time limit"
            break
    return CvodeRun(np.array(ts), _states(ys, x0), status, t_reached, t_blow, msg)


STALL_STEPS = 100  # steps in a row that do not advance t: the run has stalled


def _step_by_step(solver, x0, t0: float, t1: float, progress, deadline) -> CvodeRun:
    """Every internal step kept as an output (no t_eval)."""
    ts, ys = [t0], [x0.copy()]
    status, t_blow, msg, stalled = "completed", None, "", 0
    while ts[-1] < t1:
        r = solver.step(t1, method="onestep", tstop=t1)
        if not r.success:
            status, msg = "failed", str(r.message)
            break
        t_now = float(r.t)
        stalled = stalled + 1 if t_now <= ts[-1] else 0
        if stalled >= STALL_STEPS:
            status = "failed"
            msg = f"{STALL_STEPS} steps in a row did not advance t (t + h = t)"
            break
        ts.append(t_now)
        ys.append(np.array(r.y, dtype=float))
        if r.status == 2:  # a root: the blow-up stop, kept as the last output
            status, t_blow = "blow-up", _root_time(r)
            break
        if progress is not None:
            progress(t_now, t1)
        if deadline is not None and time.monotonic() > deadline:
            status = "time limit"
            break
    return CvodeRun(np.array(ts), _states(ys, x0), status, ts[-1], t_blow, msg)


def _checkpoints(t0: float, t1: float) -> np.ndarray:
    """Times to stop at on the way: CVODE's step limit counts per requested time, so
    that a run which stalls (a step that no longer advances t, e.g. on nan) ends
    with a message."""
    k = int(min(max(CHECKPOINTS, np.ceil((t1 - t0) / CHECKPOINT_DT)), MAX_CHECKPOINTS))
    return np.linspace(t0, t1, k + 1)[1:]


def _in_one_call(solver, x0, t0: float, t1: float, t_out: np.ndarray, grid) -> CvodeRun:
    """The whole run in one call into SUNDIALS (nothing to report on the way)."""
    span = np.concatenate([[t0], np.union1d(t_out[t_out > t0], grid)])
    r = solver.solve(span, x0)
    t = np.asarray(r.t, dtype=float).reshape(-1)
    y = np.asarray(r.y, dtype=float).reshape(t.size, -1).T
    t_reached = float(t[-1]) if t.size else t0
    keep = np.isin(t, t_out)
    keep[1:] &= np.diff(t) > 0  # a time once (a stop lands on its last output again)
    if r.status == 2:  # the blow-up root
        keep &= t < t_reached
        return CvodeRun(t[keep], y[:, keep], "blow-up", t_reached, _root_time(r))
    if not r.success:
        keep &= t < t_reached
        return CvodeRun(t[keep], y[:, keep], "failed", t_reached, None, str(r.message))
    return CvodeRun(t[keep], y[:, keep], "completed", t_reached)


def _root_time(r) -> float:
    return float(np.asarray(r.t_events).ravel()[0]) if r.t_events is not None else float(r.t)


def _states(ys: list[np.ndarray], x0: np.ndarray) -> np.ndarray:
    return np.array(ys).T if ys else np.zeros((x0.size, 0))
