"""Exact parameter sensitivities of bifurcation points and limit cycles.

A Hopf point, a fold of equilibria (LP), a fold of cycles (LPC) or a limit
cycle found by :mod:`shimmylib.continuation` is the solution of a defining
system ``G(y, p) = 0``.  The implicit function theorem turns the first
derivatives of that system into the derivatives of the located parameter (the
critical trail, the critical speed, ...) or of the cycle's amplitude and period
with respect to every other model parameter, at the cost of one linear solve:
no re-location, no finite differences of the result.

:func:`sensitivity` is the one entry point; the returned table is ranked by
elasticity, ``(p / q) dq/dp``, the relative change of the quantity ``q`` per
relative change of the parameter ``p``, which makes parameters of different
units comparable.
"""

from __future__ import annotations

import sys as _sys
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .. import continuation as cont
from ..continuation import first_lyapunov
from ..parameters import UnknownParameterError, closest_names

__all__ = ["sensitivity", "hopf_curve_slope", "SensitivityError", "SUPPORTED_KINDS"]

#: kinds of :class:`~shimmylib.continuation.SpecialPoint` (or branch rows) handled
SUPPORTED_KINDS = {
    "H": "Hopf point: the located parameter, the frequency omega and l1",
    "LP": "fold of equilibria: the located parameter",
    "LPC": "fold of cycles: the located parameter",
    "cycle": "a point of a cycle branch (any row, or a UZ, PD or NS point): amplitude, period",
}

_CYCLE_KINDS = {"", "UZ", "PD", "NS"}  # rows of a cycle branch with a regular (U, T) problem
_H_X = 1e-4  # relative step of the directional differences of the Jacobian in x
_H_L1 = 5e-3  # relative step of the central differences of l1 along the Hopf locus


class SensitivityError(ValueError):
    """A point that :func:`sensitivity` cannot differentiate, reported in the user's terms."""


def hopf_curve_slope(
    point: cont.SpecialPoint, located: str, other: str, rel_step: float = 1e-4
) -> float:
    """The slope d(located)/d(other) of the Hopf curve through ``point``, by continuation.

    The independent route to the derivative :func:`sensitivity` gives: the Hopf
    point is continued in ``(located, other)`` and landed on ``other`` at
    ``p0 (1 +- rel_step)``; the central difference over those two points is the
    slope (its error is of order ``rel_step**2``).

    Parameters
    ----------
    point : SpecialPoint
        A Hopf point (kind ``"H"``) carrying its system.
    located : str
        The parameter the point was located in (``"e"``).
    other : str
        The second parameter of the curve (``"F_z"``, ``"k_psi"``, ``"V"``, ...).
    rel_step : float
        Relative half-width of the central difference.

    Returns
    -------
    float
        ``d located / d other`` along the Hopf curve, in SI units.

    Raises
    ------
    SensitivityError
        For a point that is not a Hopf point, a zero parameter value, or a curve
        that did not reach both landing points.
    """
    if getattr(point, "kind", None) != "H" or getattr(point, "system", None) is None:
        raise SensitivityError("hopf_curve_slope needs a Hopf point (kind 'H') with its system")
    sys = point.system
    _check_names(sys, [located, other])
    p0, x0 = float(point.params[other]), float(point.params[located])
    if p0 == 0.0 or not 0 < rel_step < 0.1:
        raise SensitivityError(
            f"{other} = {p0:g} with rel_step = {rel_step:g}: need {other} != 0 and "
            "0 < rel_step < 0.1"
        )
    d = abs(p0) * rel_step
    lo, hi = sorted((p0 - 3 * d, p0 + 3 * d))
    span = max(abs(x0), 1.0)
    curve = cont.hopf_curve(
        sys,
        point,
        (located, other),
        {located: (x0 - span, x0 + span), other: (lo, hi)},
        user_points={other: [p0 - d, p0 + d]},
        ds=0.2,
        ds_max=0.5,
    )
    land = {}
    for s in curve.of_kind("UZ"):
        for v in (p0 - d, p0 + d):
            if abs(s.params[other] - v) <= 1e-9 * abs(d):
                land[v] = s.params[located]
    if len(land) != 2:
        raise SensitivityError(
            f"the Hopf curve in ({located}, {other}) did not reach {other} = {p0 - d:.8g} and "
            f"{p0 + d:.8g} ({curve.stop_reason})"
        )
    return (land[p0 + d] - land[p0 - d]) / (2 * d)


# --------------------------------------------------------------------------- public
def sensitivity(
    point: cont.SpecialPoint | cont.Branch,
    wrt: str | Sequence[str] | None = None,
    *,
    parameter: str | None = None,
    row: int | None = None,
    state: str | None = None,
    l1: bool = False,
) -> pd.DataFrame:
    """Exact derivatives of a bifurcation point or a limit cycle in the model parameters.

    Parameters
    ----------
    point : SpecialPoint or Branch
        A special point from :mod:`shimmylib.continuation` (it carries its
        ``system``), or a branch together with ``row``.  Supported:

        * ``"H"`` (Hopf point of an equilibrium branch or a row of a Hopf curve):
          quantities the located parameter, ``omega`` (rad/s) and, with
          ``l1=True``, ``l1``;
        * ``"LP"`` (fold of equilibria, or a row of a fold curve): the located
          parameter;
        * ``"LPC"`` (fold of cycles, or a row of an LPC curve): the located
          parameter;
        * any other point of a cycle branch (a row, or a ``UZ``, ``PD`` or
          ``NS`` point): quantities ``amplitude`` and ``period``.
    wrt : str or sequence of str, optional
        Parameters to differentiate with respect to; default every parameter of
        the system except the located one.
    parameter : str, optional
        The located bifurcation parameter: the continuation parameter of the
        branch the point was found on (``"e"``, ``"V"``, ...), which is the
        unknown that the other parameters move.  A :class:`SpecialPoint` does not
        record it, so give it for Hopf, LP and LPC points (unless the point's
        ``data`` holds a ``"parameter"`` entry); with a ``Branch`` it defaults to
        the branch's first parameter.  Not used for cycle points, where every
        parameter, the branch's own included, is an input.
    row : int, optional
        With a ``Branch``: the row of ``branch.points`` (for an equilibrium
        branch, the row of one of its H or LP points, e.g. ``h.index``).
    state : str, optional
        Cycle points: the state whose amplitude is differentiated (default the
        first state, ``psi`` for the trailing wheel).
    l1 : bool
        Hopf points: also differentiate the first Lyapunov coefficient (quantity
        ``l1``).  Off by default: it costs four evaluations of l1 per parameter,
        far more than the rest (about 2 s for the 56 parameters of model m).

    Returns
    -------
    pandas.DataFrame
        Columns ``quantity``, ``parameter``, ``unit`` (SI unit of the parameter,
        ``""`` for a system without unit tables), ``derivative`` (d quantity /
        d parameter, SI) and ``elasticity`` (``(p / q) dq/dp``; NaN where the
        quantity is zero).  One row per quantity and parameter; the quantities
        appear in the order listed above, each sorted by ``|elasticity|``
        descending (zero-valued parameters, whose elasticity is 0, last).
        ``df.attrs`` holds ``kind`` (``"H"``, ``"LP"``, ``"LPC"`` or
        ``"cycle"``), ``quantity`` (the first quantity), ``value`` (its value),
        ``values`` (every quantity's value), ``parameter`` (the located
        parameter, None for cycles), ``state`` (cycles), ``params`` (the
        point's parameter values) and ``method`` (how each quantity was
        differentiated).

    Raises
    ------
    UnknownParameterError
        A name in ``wrt`` (or ``parameter``) that the system does not have; the
        message names the closest ones.
    SensitivityError
        A point without ``system``, a kind not in :data:`SUPPORTED_KINDS`, a
        missing ``parameter``, or a degenerate point (a Hopf point whose
        eigenvalues cross the axis with zero speed, a fold that does not turn).

    Notes
    -----
    Each quantity is differentiated by the implicit function theorem on its
    defining system:

    * **LP**: ``f(x, p) = 0`` with ``J`` singular.  With ``w`` the left null
      vector of ``J``, ``dlambda/dp = -(w . f_p) / (w . f_lambda)``: first
      derivatives only, exact.
    * **H**: ``f = 0`` and ``J q = i omega q``.  The critical eigenvalue ``mu``
      of the equilibrium family moves by ``dmu/dp = w^H (J_p + J_x[x_p]) q /
      (w^H q)`` with ``x_p = -J^{-1} f_p``; on the Hopf locus ``Re mu = 0``, so
      ``dlambda/dp = -Re mu_p / Re mu_lambda`` and ``domega/dp = Im mu_p + Im
      mu_lambda dlambda/dp`` (the same result as the bordered Hopf system of the
      Hopf curves).  The second derivatives ``w^H (d f_p/dx) q`` and
      ``J_x[u] q`` are fourth-order central differences of the system's exact
      first derivatives (``jac``, ``jac_params``/``jac_p``): the models have no
      generated second derivatives and are not complex-safe.  Relative error
      about 1e-10.
    * **l1**: an analytic route needs fourth derivatives of ``f``; instead l1
      is differentiated by central differences (relative steps 5e-3 and 1e-2,
      one Richardson step) of l1
      evaluated along the tangent of the Hopf locus, which agree with those of
      re-located Hopf points to second order in the step (one-sided for a
      parameter at the edge of its range, such as ``zeta_s = 0``).  The accuracy
      is that of l1 itself over the step: for the trailing wheel l1 carries a
      relative error of about 1e-6, so its elasticities are good to about 1e-3.
    * **cycles**: the collocation system of the orbit (collocation equations,
      periodicity, integral phase condition against the orbit itself) on the
      orbit's own mesh, square in the nodal values and the period.  One sparse
      LU gives ``d(U, T)/dp``; the period derivative is read off, and the
      amplitude ``A = max_t |x_s(t)|`` (the larger of ``max_<s>`` and
      ``-min_<s>`` of ``Branch.points``) moves by ``sign * dx_s(t*)/dp`` at the
      extremum ``t*`` (its shift does not count, to first order).  Exact
      derivatives of the discretised orbit; first derivatives only.
    * **LPC**: the same collocation system is singular at the fold; with ``w``
      its left null vector (from a bordered solve),
      ``dlambda/dp = -(w . G_p) / (w . G_lambda)``.  First derivatives only.

    Examples
    --------
    >>> import numpy as np
    >>> from shimmylib import continuation as cont
    >>> from shimmylib.analysis.sensitivity import sensitivity
    >>> def f(x, p):
    ...     r2 = x[0] ** 2 + x[1] ** 2
    ...     mu, w = p["mu"] - p["nu"] ** 2, p["w"]
    ...     return np.array([mu * x[0] - w * x[1] - x[0] * r2, w * x[0] + mu * x[1] - x[1] * r2])
    >>> sys = cont.ODE(f, {"mu": -0.5, "nu": 0.5, "w": 2.0}, states=["x", "y"])
    >>> h = cont.equilibria(sys, [0.0, 0.0], "mu", (-0.5, 0.5)).of_kind("H")[0]
    >>> df = sensitivity(h, parameter="mu")  # mu_H = nu^2: dmu_H/dnu = 2 nu = 1
    >>> df[df.quantity == "mu"].set_index("parameter").derivative.round(10).to_dict()
    {'nu': 1.0, 'w': 0.0}
    """
    pt = _resolve(point, parameter, row)
    sys = pt.system
    names = _wrt(sys, wrt, pt.parameter)
    if pt.kind == "LP":
        table = _fold(pt, names)
    elif pt.kind == "H":
        table = _hopf(pt, names, with_l1=l1)
    elif pt.kind == "LPC":
        table = _lpc(pt, names)
    else:
        table = _cycle(pt, names, state)
    return _frame(sys, pt, names, table)


# --------------------------------------------------------------------------- input
class _Point:
    """What the numerics need of a point: kind, system, state, parameters, orbit."""

    def __init__(self, kind, system, x, params, parameter, orbit=None, data=None):
        self.kind = kind
        self.system = system
        self.x = np.asarray(x, dtype=float)
        self.params = dict(params)
        self.parameter = parameter
        self.orbit = orbit
        self.data = data or {}


def _resolve(point: Any, parameter: str | None, row: int | None) -> _Point:
    if isinstance(point, cont.Branch):
        return _from_branch(point, parameter, row)
    if row is not None:
        raise SensitivityError("row= goes with a Branch; a SpecialPoint is already one point")
    if not isinstance(point, cont.SpecialPoint):
        raise SensitivityError(
            "sensitivity needs a SpecialPoint from shimmylib.continuation or a Branch with "
            f"row=, not {type(point).__name__}"
        )
    sys = point.system
    if sys is None:
        raise SensitivityError(
            f"the {point.kind!r} point carries no system (a point made by hand?): use a point "
            "returned by shimmylib.continuation, whose .system is its ODE"
        )
    orbit = point.data.get("orbit")
    kind = point.kind
    if kind in _CYCLE_KINDS and orbit is not None:
        kind = "cycle"
    _check_kind(kind, point.kind)
    if kind != "cycle":
        parameter = parameter or point.data.get("parameter")
        if parameter is None:
            raise SensitivityError(
                f"give parameter=: the continuation parameter of the branch this {kind!r} "
                "point was found on (the unknown the other parameters move), e.g. "
                "sensitivity(h, parameter='e'); or pass the branch: "
                "sensitivity(branch, row=h.index)"
            )
        _check_names(sys, [parameter])
    if kind == "LPC" and orbit is None:
        raise SensitivityError("the LPC point carries no orbit")
    return _Point(kind, sys, point.x, point.params, parameter, orbit, point.data)


def _check_kind(kind: str, shown: str) -> None:
    if kind not in SUPPORTED_KINDS:
        raise SensitivityError(
            f"cannot differentiate a {shown!r} point; supported: "
            + "; ".join(f"{k} ({v})" for k, v in SUPPORTED_KINDS.items())
        )


def _from_branch(br: cont.Branch, parameter: str | None, row: int | None) -> _Point:
    sys = br.system
    if sys is None:
        raise SensitivityError("the branch carries no system (a branch made by hand?)")
    if row is None:
        raise SensitivityError("give row=: the row of branch.points to differentiate")
    n = len(br.points)
    if not -n <= int(row) < n:
        raise SensitivityError(f"row {row} is outside the branch's {n} points")
    i = int(row) % n
    rec = br.points.iloc[i]
    params = {k: float(rec[k]) for k in sys.params}
    x = np.array([rec[s] for s in sys.states], dtype=float)
    parameter = parameter or br.parameters[0]
    _check_names(sys, [parameter])
    kind = str(rec.get("special", "") or "")
    if br.curve == "equilibria":
        sp_ = next((s for s in br.special if s.index == i and s.kind in ("H", "LP")), None)
        if sp_ is None:
            raise SensitivityError(
                f"row {i} of the equilibrium branch is not an H or LP point; its special "
                f"points are at rows {[s.index for s in br.special]} "
                f"({', '.join(s.kind for s in br.special) or 'none'})"
            )
        return _Point(sp_.kind, sys, sp_.x, sp_.params, parameter, data=sp_.data)
    if br.curve == "Hopf curve":
        return _Point("H", sys, x, params, parameter)
    if br.curve == "fold curve":
        return _Point("LP", sys, x, params, parameter)
    orbit = br.orbits[i]
    if br.curve == "LPC curve":
        return _Point("LPC", sys, orbit.U[0], params, parameter, orbit)
    if br.curve == "cycles":
        if kind == "LPC":
            return _Point("LPC", sys, orbit.U[0], params, parameter, orbit)
        _check_kind("cycle" if kind in _CYCLE_KINDS else kind, kind)
        return _Point("cycle", sys, orbit.U[0], params, None, orbit)
    raise SensitivityError(f"cannot differentiate a row of a {br.curve!r} branch")


def _check_names(sys: cont.ODE, names: Sequence[str]) -> None:
    for name in names:
        if name not in sys.params:
            close = closest_names(name, sys.params)
            hint = f"; closest valid names: {', '.join(close)}" if close else ""
            raise UnknownParameterError(f"unknown parameter {name!r}{hint}")


def _wrt(sys: cont.ODE, wrt, located: str | None) -> list[str]:
    if wrt is None:
        names = [k for k in sys.params if k != located]
    else:
        names = [wrt] if isinstance(wrt, str) else [str(k) for k in wrt]
        _check_names(sys, names)
        if located in names:
            raise SensitivityError(
                f"{located!r} is the located parameter (the unknown); it cannot also be "
                "differentiated with respect to"
            )
        if len(set(names)) != len(names):
            raise SensitivityError("wrt names a parameter twice")
    if not names:
        raise SensitivityError("no parameter to differentiate with respect to")
    return names


# --------------------------------------------------------------------------- derivatives
def _has_jac_params(sys: cont.ODE) -> bool:
    """Whether the system gives df/dp for all its parameters at once (the models do)."""
    return callable(getattr(sys, "jac_params", None)) and set(
        getattr(sys, "param_names", ())
    ) >= set(sys.params)


def _fp(sys: cont.ODE, x: np.ndarray, p: Mapping[str, float], names: Sequence[str]) -> np.ndarray:
    """df/dp for the named parameters at one state, (n, len(names))."""
    if _has_jac_params(sys):
        JP = np.asarray(sys.jac_params(x, p), dtype=float)
        ix = {k: i for i, k in enumerate(sys.param_names)}
        return JP[:, [ix[k] for k in names]]
    return np.column_stack([sys.jac_p(x, p, k) for k in names])


def _d4(fun, x: np.ndarray, u: np.ndarray, h: float) -> np.ndarray:
    """Fourth-order central difference of ``fun`` at ``x`` along ``u``."""
    return (
        -fun(x + 2 * h * u) + 8.0 * fun(x + h * u) - 8.0 * fun(x - h * u) + fun(x - 2 * h * u)
    ) / (12.0 * h)


def _xstep(x: np.ndarray) -> float:
    return _H_X * (1.0 + float(np.max(np.abs(x))))


def _fold(pt: _Point, names: list[str]) -> dict:
    sys, x, p, lam = pt.system, pt.x, pt.params, pt.parameter
    J = sys.jac(x, p)
    U, S, Vh = np.linalg.svd(J)
    w = U[:, -1]
    F = _fp(sys, x, p, [lam, *names])
    den = float(w @ F[:, 0])
    if abs(den) <= 1e-12 * np.linalg.norm(F[:, 0]) * (1 + S[0]):
        raise SensitivityError(
            f"the fold does not turn in {lam!r} (w . df/d{lam} = 0): a branch point or a "
            "degenerate fold, whose location is not a smooth function of the parameters"
        )
    d = -(w @ F[:, 1:]) / den
    method = "implicit function theorem on f = 0, J v = 0 (first derivatives, exact)"
    return {"quantities": {lam: (p[lam], d)}, "method": {lam: method}}


def _hopf_pair(J: np.ndarray) -> tuple[complex, np.ndarray, np.ndarray]:
    """Eigenvalue nearest the imaginary axis with positive imaginary part; right, left vectors."""
    import scipy.linalg as sla

    lam, W, V = sla.eig(J, left=True, right=True)
    up = np.flatnonzero(lam.imag > 1e-12 * (1 + np.abs(lam)))
    if not up.size:
        raise SensitivityError("the Hopf point has no complex pair of eigenvalues")
    k = up[np.argmin(np.abs(lam[up].real))]
    return complex(lam[k]), V[:, k], W[:, k]


def _dmu(sys, x, p, names, q, w) -> np.ndarray:
    """d mu / dp_k of the critical eigenvalue along the equilibrium family, (len(names),)."""
    J = sys.jac(x, p)
    F = _fp(sys, x, p, names)
    h = _xstep(x)
    wq = np.vdot(w, q)  # w^H q

    # w^H (d f_p / dx) q, by differences of f_p along Re q and Im q
    def fp(z: np.ndarray) -> np.ndarray:
        return _fp(sys, z, p, names)

    dr = _d4(fp, x, q.real, h)
    di = _d4(fp, x, q.imag, h)
    num = w.conj() @ (dr + 1j * di)
    # the equilibrium moves too: x_p = -J^{-1} f_p, adding w^H J_x[x_p] q
    Xp = -np.linalg.solve(J, F)
    scale = np.max(np.abs(Xp), axis=0)
    for k in np.flatnonzero(scale > 0):
        u = Xp[:, k] / scale[k]
        dJ = _d4(lambda z: sys.jac(z, p), x, u, h)
        num[k] += scale[k] * (w.conj() @ (dJ @ q))
    return num / wq


def _hopf(pt: _Point, names: list[str], with_l1: bool) -> dict:
    sys, x, p, lam = pt.system, pt.x, pt.params, pt.parameter
    J = sys.jac(x, p)
    mu, q, w = _hopf_pair(J)
    omega = mu.imag
    d = _dmu(sys, x, p, [lam, *names], q, w)
    mu_l, mu_p = d[0], d[1:]
    if abs(mu_l.real) <= 1e-10 * max(1.0, abs(mu_l)):
        raise SensitivityError(
            f"the eigenvalues cross the imaginary axis with zero speed in {lam!r} "
            "(d Re mu / d{lam} = 0): the Hopf point is not a smooth function of the parameters"
        )
    dlam = -mu_p.real / mu_l.real
    domega = mu_p.imag + mu_l.imag * dlam
    out = {
        "quantities": {lam: (p[lam], dlam), "omega": (omega, domega)},
        "method": {
            lam: "implicit function theorem on f = 0, J q = i omega q; second derivatives "
            "by fourth-order differences of the exact first derivatives",
            "omega": "as the located parameter",
        },
    }
    if with_l1:
        l10, dl1 = _hopf_l1(sys, x, p, lam, names, dlam, J)
        out["quantities"]["l1"] = (l10, dl1)
        out["method"]["l1"] = (
            f"central differences (relative steps {_H_L1:g}, {2 * _H_L1:g}, one Richardson "
            "step) of l1 along the tangent of the Hopf locus"
        )
    return out


def _l1_at(sys, x, p) -> float:
    mu, q, _ = _hopf_pair(sys.jac(x, p))
    return first_lyapunov(sys, x, p, mu.imag, q)[0]


def _hopf_l1(sys, x, p, lam, names, dlam, J) -> tuple[float, np.ndarray]:
    l10 = _l1_at(sys, x, p)
    F = _fp(sys, x, p, [lam, *names])
    # the tangent of the locus: dx/dp = -J^{-1} (f_p + f_lambda dlambda/dp)
    Xt = -np.linalg.solve(J, F[:, 1:] + np.outer(F[:, 0], dlam))
    out = np.empty(len(names))
    for k, name in enumerate(names):
        h = _H_L1 * (abs(p[name]) if p[name] != 0 else 1.0)

        def at(t: float, k: int = k, name: str = name) -> float:
            q = dict(p)
            q[name] = p[name] + t
            q[lam] = p[lam] + t * dlam[k]
            return _l1_at(sys, x + t * Xt[:, k], q)

        try:  # central differences at h and 2h, one Richardson step: error O(h^4)
            d1 = (at(h) - at(-h)) / (2 * h)
            d2 = (at(2 * h) - at(-2 * h)) / (4 * h)
            out[k] = (4 * d1 - d2) / 3
        except ValueError:  # a parameter on the edge of its range (zeta_s = 0): one-sided
            out[k] = (-3 * l10 + 4 * at(h) - at(2 * h)) / (2 * h)
    return l10, out


# --------------------------------------------------------------------------- cycles
class _Collocation:
    """The collocation system of one orbit in (U, T) on its own mesh, phase against itself."""

    def __init__(self, sys: cont.ODE, orbit: Any, p: Mapping[str, float]) -> None:
        self.sys, self.orbit, self.p = sys, orbit, dict(p)
        col = self.col = orbit.col
        self.tau, self.U, self.T = orbit.tau, orbit.U, orbit.T
        n = col.n
        u, du = col.at_collocation(self.U, self.tau)
        self.X = u.reshape(-1, n).T  # (n, N m) states at the collocation points
        h = np.diff(self.tau)
        Jc = sys.jac_batch(self.X, self.p).reshape(col.N, col.m, n, n)
        # d/dU_(j,k) of du - T f(u) at collocation point (j, i): Dc/h I - T Lc J
        eye = np.eye(n)
        blk = (col.Dc[None, :, None, :, None] / h[:, None, None, None, None]) * eye[
            None, None, :, None, :
        ] - self.T * col.Lc[None, :, None, :, None] * Jc[:, :, :, None, :]
        F = sys.f_batch(self.X, self.p).T  # (N m, n)
        nc, nu = col.ncoll, col.nu
        ar = np.arange(nc)
        ia = np.arange(n)
        phi = np.einsum("j,i,ik,jin->jkn", h, col.w, col.Lc, du).ravel()
        rows = [col.blk_rows, ar, nc + ia, nc + ia, np.full(phi.size, nc + n)]
        cols = [col.blk_cols, np.full(nc, nu), ia, (col.nnodes - 1) * n + ia, col.node_cols]
        vals = [blk.ravel(), -F.ravel(), np.ones(n), -np.ones(n), phi]
        self.D = sp.csc_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(nu + 1, nu + 1),
        )

    def G_p(self, names: Sequence[str]) -> np.ndarray:
        """dG/dp of the collocation rows (the others do not depend on p), (nu + 1, k)."""
        col = self.col
        out = np.zeros((col.nu + 1, len(names)))
        if _has_jac_params(self.sys) and len(names) > 1:
            # every parameter at once, point by point: cheaper than one batch per name
            Fp = np.stack([_fp(self.sys, x, self.p, names) for x in self.X.T])  # (N m, n, k)
            out[: col.ncoll] = -self.T * Fp.reshape(-1, len(names))
            return out
        for k, name in enumerate(names):
            Fp = self.sys.jac_p_batch(self.X, self.p, name)  # (n, N m)
            out[: col.ncoll, k] = -self.T * Fp.T.ravel()
        return out


def _extremum(orbit: Any, s: int) -> tuple[float, float, float]:
    """tau*, sign and value of the largest |x_s| over the orbit (polynomial Newton)."""
    col, tau, U = orbit.col, orbit.tau, orbit.U
    pts = np.linspace(0.0, 1.0, 40 * col.N + 1)
    vals = col.evaluate(U, tau, pts)[:, s]
    k = int(np.argmax(np.abs(vals)))
    sign = 1.0 if vals[k] >= 0 else -1.0
    t = pts[k]
    for _ in range(30):
        j = int(np.clip(np.searchsorted(tau, t, side="right") - 1, 0, col.N - 1))
        hj = tau[j + 1] - tau[j]
        z = (t - tau[j]) / hj
        nodes = U[col.idx[j], s]
        d1 = (col.basis([z], 1)[0] @ nodes) / hj
        d2 = (col.basis([z], 2)[0] @ nodes) / hj**2
        if sign * d2 >= 0:
            break
        step = d1 / d2
        t = float(np.clip(t - step, tau[0], tau[-1]))
        if abs(step) < 1e-15:
            break
    val = float(col.evaluate(U, tau, [t])[0, s])
    return t, sign, abs(val)


def _cycle(pt: _Point, names: list[str], state: str | None) -> dict:
    sys, orbit = pt.system, pt.orbit
    states = sys.states
    state = states[0] if state is None else state
    if state not in states:
        close = closest_names(state, states)
        raise SensitivityError(
            f"unknown state {state!r}; the system's states are {', '.join(states)}"
            + (f" (closest: {', '.join(close)})" if close else "")
        )
    s = states.index(state)
    cs = _Collocation(sys, orbit, pt.params)
    col = cs.col
    lu = _splu(cs.D, "the collocation system of the cycle is singular (a fold or branch point?)")
    dY = -lu.solve(cs.G_p(names))
    dT = dY[col.nu]
    t_star, sign, amp = _extremum(orbit, s)
    dU = dY[: col.nu].T.reshape(len(names), col.nnodes, col.n)
    dA = np.array([sign * col.evaluate(u, orbit.tau, [t_star])[0, s] for u in dU])
    how = "implicit function theorem on the collocation system (first derivatives, exact)"
    return {
        "quantities": {"amplitude": (amp, dA), "period": (orbit.T, dT)},
        "method": {"amplitude": how + f"; amplitude = max |{state}(t)|", "period": how},
        "state": state,
    }


def _splu(A: sp.csc_matrix, why: str):
    try:
        return spla.splu(A)
    except RuntimeError:
        raise SensitivityError(why) from None


def _lpc(pt: _Point, names: list[str]) -> dict:
    sys, orbit, lam = pt.system, pt.orbit, pt.parameter
    cs = _Collocation(sys, orbit, pt.params)
    D = cs.D
    m = D.shape[0]
    rng = np.random.default_rng(0)
    b = c = rng.standard_normal(m)
    b, c = b / np.linalg.norm(b), c / np.linalg.norm(c)
    e = np.zeros(m + 1)
    e[-1] = 1.0
    for _ in range(3):  # bordered inverse iteration for the null vectors of D
        M = sp.bmat([[D, sp.csc_matrix(b[:, None])], [sp.csr_matrix(c[None, :]), None]]).tocsc()
        lu = _splu(M, "the bordered LPC system is singular")
        v = lu.solve(e)[:-1]
        w = lu.solve(e, trans="T")[:-1]
        b, c = w / np.linalg.norm(w), v / np.linalg.norm(v)
    Gp = cs.G_p([lam, *names])
    den = float(b @ Gp[:, 0])
    if abs(den) <= 1e-12 * np.linalg.norm(Gp[:, 0]):
        raise SensitivityError(
            f"the fold of cycles does not turn in {lam!r}: a degenerate fold or a branch point"
        )
    d = -(b @ Gp[:, 1:]) / den
    how = "implicit function theorem on the singular collocation system (first derivatives)"
    return {"quantities": {lam: (pt.params[lam], d)}, "method": {lam: how}}


# --------------------------------------------------------------------------- output
def _units(sys: cont.ODE) -> Mapping[str, str]:
    """SI units of the parameters: the data/ tables for the models, none for a plain ODE."""
    own = getattr(sys, "units", None)
    if isinstance(own, Mapping):
        return own
    models = _sys.modules.get("shimmylib.models")  # a model exists only if this was imported
    if models is not None and isinstance(sys, models.TrailingWheel):
        from ..parameters import load_parameters

        return load_parameters().units
    return {}


def _frame(sys: cont.ODE, pt: _Point, names: list[str], table: dict) -> pd.DataFrame:
    units = _units(sys)
    pv = np.array([pt.params[k] for k in names])
    parts = []
    for qname, (value, deriv) in table["quantities"].items():
        deriv = np.asarray(deriv, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            el = pv * deriv / value if value != 0 else np.full(len(names), np.nan)
        df = pd.DataFrame(
            {
                "quantity": qname,
                "parameter": names,
                "unit": [units.get(k, "") for k in names],
                "derivative": deriv,
                "elasticity": el,
            }
        )
        key = np.nan_to_num(np.abs(el), nan=-1.0)
        order = np.lexsort((-np.abs(deriv), -key))
        parts.append(df.iloc[order])
    out = pd.concat(parts, ignore_index=True)
    first = next(iter(table["quantities"]))
    out.attrs.update(
        kind=pt.kind,
        quantity=first,
        value=float(table["quantities"][first][0]),
        values={k: float(v[0]) for k, v in table["quantities"].items()},
        parameter=pt.parameter,
        state=table.get("state"),
        params=dict(pt.params),
        method=dict(table["method"]),
    )
    return out
