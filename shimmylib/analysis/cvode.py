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

Without a progress callback or a wall-time limit the run is one call into
SUNDIALS. With one, it advances output time by output time (CVODE interpolates
to each), and at least every 1/1000 of the span, so that both are served
without a Python call per internal step. A state that passes ``blowup`` stops
the run through CVODE's root finding.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["CvodeRun", "solve_cvode"]

CHECKPOINTS = 1000  # the span is crossed in at least this many calls
MAX_STEPS_PER_CALL = 100_000  # internal steps between two output times before it gives up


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
    step). Otherwise only those times are kept.
    """
    try:
        from sksundae.cvode import CVODE
    except ImportError as exc:  # pragma: no cover - a dependency of the package
        raise ImportError("method='CVODE' needs scikit-sundae (pip install scikit-sundae)") from exc
    t0, t1 = t_span
    x0 = np.asarray(x0, dtype=float)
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
    if t_eval is not None and progress is None and time_limit is None:
        return _in_one_call(solver, x0, t0, t1, np.asarray(t_eval, dtype=float))
    solver.init_step(t0, x0)
    deadline = None if time_limit is None else time.monotonic() + float(time_limit)

    keep_steps = t_eval is None
    if keep_steps:
        stops = np.array([t1])
        keep = np.array([True])
    else:
        t_out = np.asarray(t_eval, dtype=float)
        grid = np.linspace(t0, t1, CHECKPOINTS + 1)[1:]
        stops = np.union1d(t_out[(t_out > t0) & (t_out <= t1)], grid)
        keep = np.isin(stops, t_out)
    ts: list[float] = []
    ys: list[np.ndarray] = []
    if keep_steps or (t_eval is not None and np.any(np.asarray(t_eval) == t0)):
        ts.append(t0)
        ys.append(x0.copy())
    status, t_reached, t_blow, msg = "completed", t0, None, ""
    i = 0
    while i < stops.size:
        target = stops[i]
        r = solver.step(target, method="onestep", tstop=t1) if keep_steps else solver.step(target)
        if not r.success:
            status, msg = "failed", str(r.message)
            break
        t_now = float(r.t)
        t_reached = t_now
        if r.status == 2:  # a root: the blow-up stop
            t_blow = float(np.asarray(r.t_events).ravel()[0]) if r.t_events is not None else t_now
            status = "blow-up"
            ts.append(t_now)
            ys.append(np.array(r.y, dtype=float))
            break
        if keep_steps or keep[i]:
            ts.append(t_now)
            ys.append(np.array(r.y, dtype=float))
        if progress is not None:
            progress(t_now, float(t1))
        if deadline is not None and time.monotonic() > deadline:
            status = "time limit"
            break
        if keep_steps and t_now < target:
            continue  # one more internal step towards t1
        i += 1
    y = np.array(ys).T if ys else np.zeros((x0.size, 0))
    return CvodeRun(np.array(ts), y, status, t_reached, t_blow, msg)


def _in_one_call(solver, x0: np.ndarray, t0: float, t1: float, t_out: np.ndarray) -> CvodeRun:
    """The whole run in one call into SUNDIALS (nothing to report on the way)."""
    inside = np.unique(t_out[(t_out > t0) & (t_out <= t1)])
    span = np.concatenate([[t0], inside, [] if inside.size and inside[-1] == t1 else [t1]])
    r = solver.solve(span, x0)
    t = np.asarray(r.t, dtype=float).reshape(-1)
    y = np.asarray(r.y, dtype=float).reshape(t.size, -1).T
    t_reached = float(t[-1]) if t.size else t0
    keep = np.isin(t, t_out)
    if r.status == 2:  # the blow-up root
        t_blow = float(np.asarray(r.t_events).ravel()[0])
        keep[-1] = True
        return CvodeRun(t[keep], y[:, keep], "blow-up", t_reached, t_blow)
    if not r.success:
        return CvodeRun(t[keep], y[:, keep], "failed", t_reached, None, str(r.message))
    return CvodeRun(t[keep], y[:, keep], "completed", t_reached)
