"""Shimmy bifurcation studies of chapter 5 on top of :mod:`shimmylib.continuation`.

The functions here turn the generic continuation solver into the questions
chapter 5 of the thesis asks of the trailing wheel:

* :func:`shimmy_model` builds a model with some parameters changed;
* :func:`equilibrium_branch` / :func:`hopf_points` follow straight running in
  one parameter and locate its Hopf points and the pitchfork;
* :func:`pitchfork_trail` and :func:`hopf_trails` are the analytic positions
  of Sec. 5.1.1 (``e = -(t_p + k_psi/C_Fa)``, ``e = -t_p``, ``e = sigma``);
* :func:`limit_cycle_branch` continues the periodic orbits born at a Hopf
  point, and :func:`cycle_table` gives their amplitude (deg, or rad/m for turn
  slip) and frequency (Hz);
* :func:`hopf_curves` continues every Hopf point of a one-parameter sweep in
  two parameters; :func:`stability_grid` is the brute-force check (largest
  real part of the eigenvalues on a grid), used for shading and in the tests;
* :func:`simulate` and :func:`positive_peaks` give time histories.

All parameters are SI by their ``data/`` names (``V`` in m/s, ``F_z`` in N,
``k_psi`` in N m/rad); conversion to km/h, kN or degrees happens in the
plotting and in the notebooks only.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

from .. import continuation as cont
from ..models import TrailingWheel, trailing_wheel
from ..parameters import load_parameters
from ..tyres.magic_formula import cornering_stiffness, pneumatic_trail

__all__ = [
    "TimeHistory",
    "cycle_table",
    "equilibrium_branch",
    "hopf_curves",
    "hopf_points",
    "hopf_trails",
    "lateral_boundaries",
    "limit_cycle_branch",
    "pitchfork_trail",
    "positive_peaks",
    "shimmy_model",
    "simulate",
    "stability_grid",
]

#: default range of the mechanical trail for one-parameter sweeps (m)
E_RANGE = (-0.9, 0.7)


def shimmy_model(
    tyre: str = "m",
    lateral: bool = False,
    params: Mapping[str, float] | None = None,
    **values: float,
) -> TrailingWheel:
    """The trailing wheel of chapter 5 with some parameters changed.

    Parameters
    ----------
    tyre : {"m", "mc", "mct"}
        Tyre model of Table 4.1.
    lateral : bool
        Include the lateral flexibility of the hinge (Sec. 5.1.2).
    params : ParameterSet, optional
        Base parameters (default :func:`shimmylib.load_parameters`).
    **values : float
        Parameters to replace, SI, e.g. ``zeta_s=0.0, F_z=3000.0``.

    Returns
    -------
    TrailingWheel
    """
    base = load_parameters() if params is None else params
    if values:
        base = base.replace(**{k: float(v) for k, v in values.items()})
    return trailing_wheel(tyre, lateral, base)


def pitchfork_trail(model: TrailingWheel) -> float:
    """Analytic pitchfork position ``e = -(t_p + k_psi / C_Fa)`` (Sec. 5.1.1), in m."""
    p = model.params
    P = load_parameters().replace(**{k: v for k, v in p.items()})
    Fz = p["F_z"]
    return -(float(pneumatic_trail(Fz, P)) + p["k_psi"] / float(cornering_stiffness(Fz, P)))


def hopf_trails(model: TrailingWheel) -> tuple[float, float]:
    """Analytic Hopf positions ``(-t_p, sigma)`` of the yaw-only model m, zeta_s = 0 (m)."""
    p = model.params
    P = load_parameters().replace(**{k: v for k, v in p.items()})
    return -float(pneumatic_trail(p["F_z"], P)), float(p["sigma_mf"])


def lateral_boundaries(model: TrailingWheel, e: np.ndarray) -> dict[str, np.ndarray]:
    """Analytic boundaries ``P1``, ``P2``, ``L`` (k_psi in N m/rad) of eqs. 2.31-2.32 along ``e``.

    The Hurwitz boundaries of the undamped yaw-and-lateral suspension with the
    straight tangent tyre (derived in :mod:`shimmylib.symbolic.stability`),
    evaluated with the linearisation of model m: contact length ``a = 0``,
    relaxation length ``sigma_mf``, ``C_Fa = K_ya(F_z)`` and ``t_p(F_z)``.
    """
    import sympy as sp

    from ..symbolic.stability import analytic_boundaries

    p = model.params
    P = load_parameters().replace(**{k: v for k, v in p.items()})
    vals = {
        "m": p["m_w"] + p["m_s"],
        "I_z": p["I_wz"] + p["I_sz"],
        "k_y": p["k_y"],
        "sigma": p["sigma_mf"],
        "a": 0.0,
        "C_Fa": float(cornering_stiffness(p["F_z"], P)),
        "t_p": float(pneumatic_trail(p["F_z"], P)),
    }
    e = np.asarray(e, dtype=float)
    out = {}
    for key, expr in analytic_boundaries(True).boundaries.items():
        if key == "inertia":
            continue
        syms = sorted(expr.free_symbols, key=str)
        fn = sp.lambdify(syms, expr, "numpy")
        args = [e if str(s_) == "e" else vals[str(s_)] for s_ in syms]
        out[key] = np.broadcast_to(fn(*args), e.shape).astype(float)
    return out


def equilibrium_branch(
    model: TrailingWheel,
    name: str = "e",
    bounds: tuple[float, float] = E_RANGE,
    **options,
) -> cont.Branch:
    """Straight running (x = 0) continued in one parameter, with its BP and H points.

    Parameters
    ----------
    model : TrailingWheel
    name : str
        Continuation parameter (default the mechanical trail ``e``).
    bounds : (lo, hi)
    **options
        Passed to :func:`shimmylib.continuation.equilibria`.

    Returns
    -------
    Branch

    Notes
    -----
    x = 0 is an equilibrium for every parameter value, so the branch starts at
    the model's current value of ``name`` clipped into ``bounds``.
    """
    base = model.params
    start = float(np.clip(base[name], *bounds))
    if start == base[name]:
        return cont.equilibria(model, model.equilibrium, name, bounds, **options)
    model.params = {**base, name: start}
    try:
        return cont.equilibria(model, model.equilibrium, name, bounds, **options)
    finally:
        model.params = base


def hopf_points(
    model: TrailingWheel,
    name: str = "e",
    bounds: tuple[float, float] = E_RANGE,
    **options,
) -> list[cont.SpecialPoint]:
    """The Hopf points of straight running along one parameter, in order of the parameter."""
    br = equilibrium_branch(model, name, bounds, **options)
    return sorted(br.of_kind("H"), key=lambda s: s.params[name])


def limit_cycle_branch(
    model: TrailingWheel,
    start: cont.SpecialPoint | tuple[np.ndarray, np.ndarray],
    name: str = "e",
    bounds: tuple[float, float] = E_RANGE,
    *,
    ntst: int = 20,
    ncol: int = 4,
    max_points: int = 300,
    **options,
) -> cont.Branch:
    """Limit cycles born at a Hopf point (or from a simulated orbit), continued in one parameter.

    Parameters
    ----------
    model : TrailingWheel
    start : SpecialPoint or (t, X)
        A Hopf point of :func:`hopf_points`, or one period of an orbit.
    name : str
    bounds : (lo, hi)
    ntst, ncol, max_points
        Collocation mesh and branch length (defaults suit the trailing wheel).
    **options
        Passed to :func:`shimmylib.continuation.cycles` (``ds``, ``ds_max``, ...).

    Returns
    -------
    Branch
        A cycle branch; its stop reason says why it ended (back at a Hopf
        point for the closed curves of Fig. 5.3, or at a bound).
    """
    options.setdefault("ds_max", 0.5)
    return cont.cycles(
        model, start, name, bounds, ntst=ntst, ncol=ncol, max_points=max_points, **options
    )


def _amplitude(df: pd.DataFrame, state: str) -> np.ndarray:
    return np.maximum(np.abs(df[f"max_{state}"]), np.abs(df[f"min_{state}"])).to_numpy()


def cycle_table(
    branch: cont.Branch, states: Sequence[str] = ("psi",), name: str | None = None
) -> pd.DataFrame:
    """Amplitude and frequency of the cycles of a branch, in the thesis's units.

    Parameters
    ----------
    branch : Branch
        A cycle branch.
    states : sequence of str
        States whose amplitude ``max |x|`` over the orbit to report; angles
        (``psi``, ``alpha*``) in degrees as ``<state>_deg``, turn slip ``phi``
        in rad/m, displacements in mm as ``<state>_mm``.
    name : str, optional
        Continuation parameter column to keep (default the branch's).

    Returns
    -------
    DataFrame
        Columns: the parameter, ``frequency_hz``, ``period``, ``stable`` and the
        amplitudes.
    """
    df = branch.points
    name = name or branch.parameters[0]
    out = pd.DataFrame({name: df[name].to_numpy()})
    out["period"] = df["period"].to_numpy()
    out["frequency_hz"] = 1.0 / out["period"]
    out["stable"] = df["stable"].to_numpy(dtype=bool)
    for s in states:
        a = _amplitude(df, s)
        if s.startswith("phi"):
            out[s] = a
        elif s.startswith(("psi", "alpha", "gamma")):
            out[f"{s}_deg"] = np.degrees(a)
        else:
            out[f"{s}_mm"] = 1e3 * a
    return out


def _near(curve: cont.Branch, pt: Mapping[str, float], names, scales) -> bool:
    df = curve.points
    d = np.zeros(len(df))
    for n, s in zip(names, scales, strict=True):
        d = d + ((df[n].to_numpy() - pt[n]) / s) ** 2
    # distance to the polyline's vertices, with the typical vertex spacing as tolerance
    if len(df) < 2:
        return bool(np.sqrt(d.min()) < 1e-3)
    steps = np.zeros(len(df) - 1)
    for n, s in zip(names, scales, strict=True):
        steps = steps + (np.diff(df[n].to_numpy()) / s) ** 2
    return bool(np.sqrt(d.min()) <= max(np.sqrt(steps.max()), 1e-3))


def hopf_curves(
    model: TrailingWheel,
    names: tuple[str, str],
    bounds: Mapping[str, tuple[float, float]],
    seeds: Sequence[float] | None = None,
    grid: tuple[Sequence[float], Sequence[float]] | None = None,
    **options,
) -> list[cont.Branch]:
    """All Hopf curves of straight running in two parameters.

    The first parameter is swept at each seed value of the second; every Hopf
    point found that is not already on a computed curve is continued in both
    parameters with :func:`shimmylib.continuation.hopf_curve`.

    Parameters
    ----------
    model : TrailingWheel
    names : (str, str)
        E.g. ``("e", "F_z")``.
    bounds : dict
        ``{name: (lo, hi)}`` for both parameters.
    seeds : sequence of float, optional
        Values of ``names[1]`` at which to look for Hopf points (default: its
        current value, the centre and both ends of its range).
    grid : (array, array), optional
        A coarse grid of both parameters. After the seeds, every change of
        stability along ``names[0]`` on this grid (:func:`stability_grid`) that
        no computed curve passes near is swept as a further seed, so isolated
        unstable islands are not missed.
    **options
        Passed to :func:`shimmylib.continuation.hopf_curve`.

    Returns
    -------
    list of Branch
        One Hopf curve per connected component met.
    """
    a, b = names
    lo_b, hi_b = bounds[b]
    if seeds is None:
        seeds = [model.params[b], 0.5 * (lo_b + hi_b), lo_b + 0.02 * (hi_b - lo_b),
                 hi_b - 0.02 * (hi_b - lo_b)]  # fmt: skip
    scales = [bounds[a][1] - bounds[a][0], hi_b - lo_b]
    curves: list[cont.Branch] = []
    base = dict(model.params)
    todo = [float(v) for v in seeds]
    if grid is not None:
        g0 = np.asarray(grid[0], dtype=float)
        g1 = np.asarray(grid[1], dtype=float)
        G = stability_grid(model, names, (g0, g1))
    tried: set[int] = set()
    rounds = 0
    while todo:
        v = todo.pop(0)
        p = dict(base)
        p[b] = float(v)
        model.params = p
        try:
            hs = hopf_points(model, a, bounds[a])
        finally:
            model.params = base
        for h in hs:
            if any(_near(c, h.params, names, scales) for c in curves):
                continue
            options.setdefault("ds_max", 0.05)
            curves.append(cont.hopf_curve(model, h, names, bounds, **options))
        if not todo and grid is not None and rounds < 6:
            rounds += 1
            tol = 2.0 * max(np.diff(g0).max() / scales[0], np.diff(g1).max() / scales[1])
            for j, vb in enumerate(g1):
                if j in tried:
                    continue
                row = np.sign(np.nan_to_num(G[j], nan=-1.0))
                pts = [{a: 0.5 * (g0[i] + g0[i + 1]), b: vb} for i in np.nonzero(np.diff(row))[0]]
                if any(min((_distance(c, q, names, scales) for c in curves), default=np.inf) > tol
                       for q in pts):  # fmt: skip
                    tried.add(j)
                    todo.append(float(vb))
                    break
    return curves


def _distance(curve: cont.Branch, pt: Mapping[str, float], names, scales) -> float:
    df = curve.points
    d = np.zeros(len(df))
    for n, s in zip(names, scales, strict=True):
        d = d + ((df[n].to_numpy() - pt[n]) / s) ** 2
    return float(np.sqrt(d.min())) if len(df) else np.inf


def _batched_jacobian(model: TrailingWheel, P: np.ndarray) -> np.ndarray | None:
    """Jacobians at x = 0 for a batch of parameter vectors (n_params, m) -> (n, n, m)."""
    fn = getattr(model, "_jacs", None)
    if fn is None:
        return None
    try:
        J = fn(np.zeros((len(model.states), P.shape[1])), P)[0]
    except Exception:  # the batched path is an optimisation only
        return None
    return J if J.shape[-1] == P.shape[1] else None


def stability_grid(
    model: TrailingWheel,
    names: tuple[str, str],
    values: tuple[Sequence[float], Sequence[float]],
) -> np.ndarray:
    """Largest real part of the eigenvalues of straight running on a parameter grid.

    Parameters
    ----------
    model : TrailingWheel
    names : (str, str)
        The two parameters, e.g. ``("e", "F_z")``.
    values : (array, array)
        Grid values of each (SI).

    Returns
    -------
    ndarray, shape (len(values[1]), len(values[0]))
        ``max Re(lambda)`` (1/s); positive where straight running is unstable.
        NaN where the parameters are not admissible.
    """
    v0 = np.asarray(values[0], dtype=float)
    v1 = np.asarray(values[1], dtype=float)
    G0, G1 = np.meshgrid(v0, v1)
    names_all = list(model.params)
    Pbase = np.array([model.params[n] for n in names_all])
    P = np.repeat(Pbase[:, None], G0.size, axis=1)
    P[names_all.index(names[0])] = G0.ravel()
    P[names_all.index(names[1])] = G1.ravel()
    J = _batched_jacobian(model, P)
    out = np.full(G0.size, np.nan)
    if J is not None:
        lam = np.linalg.eigvals(np.moveaxis(J, -1, 0))
        out = lam.real.max(axis=1)
    else:
        x0 = model.equilibrium
        for k in range(G0.size):
            p = dict(zip(names_all, P[:, k], strict=True))
            try:
                out[k] = np.linalg.eigvals(model.jac(x0, p)).real.max()
            except ValueError:
                pass
    return out.reshape(G0.shape)


@dataclass
class TimeHistory:
    """A simulated time history: times ``t`` (s), states ``x`` (n, m), names ``states``."""

    t: np.ndarray
    x: np.ndarray
    states: list[str]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.x[self.states.index(name)]

    def period_orbit(self, periods: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """The last ``periods`` periods, between two upward zero crossings of psi.

        Returns ``(t, X)`` with ``X`` of shape (m, n), ready for
        :func:`limit_cycle_branch`.
        """
        psi = self["psi"]
        up = np.nonzero((psi[:-1] < 0) & (psi[1:] >= 0))[0]
        if len(up) < periods + 1:
            raise ValueError("the history holds fewer than two upward zero crossings of psi")
        i0, i1 = up[-1 - periods], up[-1]
        return self.t[i0 : i1 + 1] - self.t[i0], self.x[:, i0 : i1 + 1].T


def simulate(
    model: TrailingWheel,
    psi0_deg: float | Sequence[float],
    t_end: float,
    *,
    n_out: int = 2000,
    rtol: float = 1e-6,
    atol: float = 1e-8,
) -> TimeHistory | list[TimeHistory]:
    """Free response from an initial yaw angle (all other states zero).

    Radau with the model's exact Jacobian (the contact patch makes the models
    stiff). Several initial angles are integrated together as one system, with
    the batched right-hand side and a block-diagonal Jacobian, which costs
    little more than one run.

    Parameters
    ----------
    model : TrailingWheel
    psi0_deg : float or sequence of float
        Initial yaw angle(s) in degrees.
    t_end : float
        End time (s).
    n_out : int
        Output samples per second of simulated time (from the dense output).
    rtol, atol : float
        Tolerances of the integrator.

    Returns
    -------
    TimeHistory, or a list of them for a sequence of angles.
    """
    single = np.ndim(psi0_deg) == 0
    psi0 = np.atleast_1d(np.asarray(psi0_deg, dtype=float))
    n, k = len(model.states), psi0.size
    X0 = np.zeros((n, k))
    X0[model.states.index("psi")] = np.radians(psi0)
    p = dict(model.params)

    def rhs(t, y):
        return model.f_batch(y.reshape(n, k, order="F"), p).ravel(order="F")

    def jac(t, y):
        J = model.jac_batch(y.reshape(n, k, order="F"), p)
        out = np.zeros((n * k, n * k))
        for j in range(k):
            out[j * n : (j + 1) * n, j * n : (j + 1) * n] = J[j]
        return out

    sol = solve_ivp(rhs, (0.0, t_end), X0.ravel(order="F"), method="Radau", jac=jac,
                    rtol=rtol, atol=atol, dense_output=True)  # fmt: skip
    if sol.status != 0:
        raise RuntimeError(f"simulation stopped at t = {sol.t[-1]:.6g} s: {sol.message}")
    t = np.linspace(0.0, t_end, int(n_out * t_end) + 1)
    Y = sol.sol(t)
    runs = [TimeHistory(t, Y[j * n : (j + 1) * n], list(model.states)) for j in range(k)]
    return runs[0] if single else runs


def positive_peaks(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the positive local maxima of a sampled signal (parabolic fit)."""
    y = np.asarray(y)
    i = np.nonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (y[1:-1] > 0))[0] + 1
    ym, y0, yp = y[i - 1], y[i], y[i + 1]
    den = ym - 2 * y0 + yp
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(den != 0, 0.5 * (ym - yp) / den, 0.0)
    dt = t[1] - t[0]
    return t[i] + d * dt, y0 - 0.25 * (ym - yp) * d
