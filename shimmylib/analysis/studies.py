"""The user's questions of a suspension model: its modes, its stability map, its limit cycles.

These are the toolkit's entry points for any model of the model interface
(:class:`shimmylib.models.SuspensionModel`), for example
``sl.trailing_wheel("mct", params=q)`` on the user's own gear and tyre:

* :func:`modes`: the linearised modes at the equilibrium, one row per mode;
* :func:`stability_map`: the Hopf curves of the equilibrium continued in two
  parameters, the divergence (real-eigenvalue) curves, the special points on
  them (GH, BT, ZH and the turning points of each curve, such as the lowest
  critical speed, located by Newton's method), and a coarse eigenvalue grid
  that cross-checks them;
* :func:`limit_cycles`: the limit-cycle branches born at every Hopf point of a
  one-parameter range.

Nothing here knows the thesis: ranges, loads and speeds are the caller's.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import scipy.linalg

from .. import continuation as cont
from .bifurcation import _distance, _near, hopf_curves, stability_grid
from .modes import COORDINATE_NAMES, kinetic_energy_shares

__all__ = [
    "StabilityMap",
    "limit_cycles",
    "modes",
    "stability_map",
    "turning_point",
]


# ----------------------------------------------------------------------------- modes
def _mode_name(model, vec: np.ndarray, lam: complex, M: np.ndarray | None) -> str:
    """The coordinate with the largest kinetic-energy share; else the largest state entry."""
    states = list(model.states)
    coords = list(getattr(model, "coordinates", []))
    nq = len(coords)
    if nq and M is not None and abs(lam) > 0 and np.any(vec[:nq]):
        c = coords[int(np.argmax(kinetic_energy_shares(vec[:nq], lam, M)))]
        return COORDINATE_NAMES.get(c, c)
    return f"state {states[int(np.argmax(np.abs(vec)))]}"


def modes(model, p: Mapping[str, float] | None = None) -> pd.DataFrame:
    """The linearised modes of a model at its equilibrium.

    Parameters
    ----------
    model : SuspensionModel
        Any model of the model interface (``states``, ``params``,
        ``equilibrium``, ``jac``; ``coordinates`` and ``mass_matrix`` when it
        has second-order coordinates, for the mode names).
    p : mapping, optional
        Parameters; default ``model.params``.

    Returns
    -------
    pandas.DataFrame
        One row per oscillatory mode (an eigenvalue pair, given by its member
        with ``Im > 0``) and per real mode, oscillatory modes first by
        frequency, then real ones by decreasing real part. Columns:
        ``eigenvalue`` (1/s), ``frequency_Hz`` (damped, ``Im(lambda)/2pi``),
        ``damping_ratio`` (``-Re(lambda)/|lambda|``), ``kind``
        (``"oscillatory"`` or ``"real"``), ``name`` (the generalised
        coordinate with the largest share of the modal kinetic energy, as in
        :mod:`shimmylib.analysis.modes`; ``state <s>`` by the largest
        eigenvector entry for a model without coordinates) and ``stable``
        (``Re(lambda) < 0``).
    """
    p = model.params if p is None else p
    x0 = np.asarray(model.equilibrium, dtype=float)
    J = model.jac(x0, p)
    if not np.all(np.isfinite(J)):
        raise ValueError("the Jacobian at the equilibrium is not finite; check the parameters")
    lam, vec = np.linalg.eig(J)
    M = model.mass_matrix(x0, p) if hasattr(model, "mass_matrix") else None
    scale = max(1.0, float(np.abs(lam).max()))
    rows = []
    for k, lk in enumerate(lam):
        if lk.imag < -1e-9 * scale:
            continue  # the conjugate of a pair
        oscillatory = lk.imag > 1e-9 * scale
        lk = complex(lk.real, lk.imag if oscillatory else 0.0)
        rows.append(
            {
                "eigenvalue": lk,
                "frequency_Hz": lk.imag / (2.0 * np.pi),
                "damping_ratio": -lk.real / abs(lk) if abs(lk) > 0 else np.nan,
                "kind": "oscillatory" if oscillatory else "real",
                "name": _mode_name(model, vec[:, k], lk, M),
                "stable": bool(lk.real < 0),
            }
        )
    df = pd.DataFrame(rows)
    osc = df[df.kind == "oscillatory"].sort_values("frequency_Hz")
    real = df[df.kind == "real"].sort_values("eigenvalue", key=lambda s: -np.real(s))
    return pd.concat([osc, real], ignore_index=True)


# ----------------------------------------------------------------------------- turning points
def _critical_eigen(J: np.ndarray, near: complex):
    """The eigenvalue nearest ``near``, its right and left eigenvectors (``w^H J = lam w^H``)."""
    lam, W, V = scipy.linalg.eig(J, left=True, right=True)
    k = int(np.argmin(np.abs(lam - near)))
    return lam[k], V[:, k], W[:, k]


def turning_point(
    model,
    kind: str,
    names: tuple[str, str],
    which: str,
    start: Mapping[str, float],
    *,
    omega: float = 0.0,
    tol: float = 1e-10,
    max_iter: int = 30,
) -> dict[str, float]:
    """Where a Hopf or divergence curve of the equilibrium turns in one parameter, by Newton.

    On the curve ``g(a, b) = Re(lambda) = 0`` of the critical eigenvalue
    ``lambda`` (the pair ``+-i omega`` of a Hopf curve, or the real eigenvalue
    through zero of a divergence curve), parameter ``b`` is extremal where the
    curve's tangent is along ``a``, i.e. where ``dg/da = 0`` (and ``a`` is
    extremal where ``dg/db = 0``). The pair ``(g, dg/da)`` is solved by
    Newton's method; ``dg/da`` is the eigenvalue derivative
    ``Re(w^H J_a v / w^H v)`` (``w^H J = lambda w^H``) with ``J_a`` by
    central differences of the exact Jacobian, so the point is located to
    the accuracy of that derivative (about 1e-9 relative), not to the
    spacing of the curve's stored points.

    Parameters
    ----------
    model : SuspensionModel
    kind : {"H", "divergence"}
    names : (a, b)
        The two parameters of the curve.
    which : str
        The parameter that is extremal at the point (``a`` or ``b``).
    start : mapping
        A nearby point of the curve (values of both parameters).
    omega : float
        The Hopf frequency near the start (rad/s); 0 for divergence.
    tol, max_iter
        Newton's stopping rule (relative to the parameters' scales).

    Returns
    -------
    dict
        ``{a: ..., b: ..., "omega": ..., "newton_iterations": ...}``.

    Raises
    ------
    RuntimeError
        Newton did not converge (the message gives the last residual).
    """
    a, b = names
    if which not in names:
        raise ValueError(f"which must be one of {names}, not {which!r}")
    other = b if which == a else a  # dg/d(other) = 0 at an extremum of ``which``
    base = dict(model.params)
    x0 = np.asarray(model.equilibrium, dtype=float)
    z = np.array([float(start[a]), float(start[b])])
    scale = np.maximum(np.abs(z), 1e-3)
    near = [complex(0.0, abs(omega))]

    def parts(z):
        p = {**base, a: z[0], b: z[1]}
        lam, v, w = _critical_eigen(model.jac(x0, p), near[0])
        h = 1e-6 * scale[names.index(other)]
        pp, pm = dict(p), dict(p)
        pp[other] += h
        pm[other] -= h
        Jd = (model.jac(x0, pp) - model.jac(x0, pm)) / (2 * h)
        dlam = (w.conj() @ Jd @ v) / (w.conj() @ v)
        return lam, np.array([lam.real, dlam.real * scale[names.index(other)]])

    lam, F = parts(z)
    for it in range(1, max_iter + 1):
        G = np.empty((2, 2))
        for j in range(2):
            dz = np.zeros(2)
            dz[j] = 1e-6 * scale[j]
            G[:, j] = (parts(z + dz)[1] - parts(z - dz)[1]) / (2 * dz[j])
        step = np.linalg.solve(G, -F)
        z = z + step
        lam, F = parts(z)
        near[0] = lam if kind == "H" else complex(lam.real, 0.0)
        if np.all(np.abs(step) <= tol * scale):
            return {a: float(z[0]), b: float(z[1]), "omega": float(abs(lam.imag)),
                    "newton_iterations": it}  # fmt: skip
    raise RuntimeError(
        f"the turning point in {which} did not converge in {max_iter} Newton steps "
        f"(residual {np.abs(F).max():.3g} at {a} = {z[0]:.6g}, {b} = {z[1]:.6g})"
    )


def _divergence_curve(model, names, bounds, start: Mapping[str, float], settings) -> cont.Branch:
    """The curve det J(x_eq; a, b) = 0 in the plane, by continuing a scalar equation.

    ``a`` plays the state and ``b`` the parameter of ``g(a; b) = det J``
    (scaled to order one at the start), so the continuation of its
    equilibria traces the curve, turning points included.
    """
    a, b = names
    base = dict(model.params)
    x0 = np.asarray(model.equilibrium, dtype=float)
    lam0 = np.linalg.eigvals(model.jac(x0, {**base, a: start[a], b: start[b]}))
    c = float(np.prod(np.abs(lam0[np.abs(lam0) > 1e-8 * np.abs(lam0).max()])))

    def g(x, p):
        return np.array([np.linalg.det(model.jac(x0, {**base, a: x[0], b: p[b]})) / c])

    aux = cont.ODE(g, {b: float(start[b])}, states=[a], vectorize=False)
    return cont.equilibria(
        aux, [float(start[a])], b, bounds[b], settings=settings, user_points=None
    )


# ----------------------------------------------------------------------------- stability map
@dataclass
class StabilityMap:
    """Stability of a model's equilibrium in two parameters.

    Attributes
    ----------
    names : (str, str)
        The horizontal and vertical parameter.
    bounds : dict
        ``{name: (lo, hi)}`` (SI).
    hopf : list of Branch
        Hopf curves (:func:`shimmylib.continuation.hopf_curve`).
    divergence : list of DataFrame
        Curves where a real eigenvalue crosses zero (columns: both names).
    special : DataFrame
        Special points: ``kind`` (GH, BT, ZH from the Hopf curves; ``min_<p>``
        / ``max_<p>`` for the turning points of each curve in parameter p),
        ``curve`` (``H<i>`` or ``D<i>``), both parameters and ``omega``.
    grid : (ndarray, ndarray, ndarray)
        ``(x, y, max_real)``: the eigenvalue cross-check on a coarse grid,
        ``max_real`` of shape ``(len(y), len(x))``, NaN where inadmissible.
    unexplained : DataFrame
        Stability changes between neighbouring grid points that no computed
        curve passes near (empty when the curves and the grid agree).
    """

    names: tuple[str, str]
    bounds: dict[str, tuple[float, float]]
    hopf: list[cont.Branch]
    divergence: list[pd.DataFrame]
    special: pd.DataFrame
    grid: tuple[np.ndarray, np.ndarray, np.ndarray]
    unexplained: pd.DataFrame = field(default_factory=pd.DataFrame)

    def curves(self) -> list[pd.DataFrame]:
        """Every boundary as a DataFrame of both parameters (Hopf first)."""
        a, b = self.names
        return [h.points[[a, b, "omega"]] for h in self.hopf] + list(self.divergence)

    def plot(self, ax=None, **kwargs):
        """Draw the map (see :func:`shimmylib.plotting.maps.plot_stability_map`)."""
        from ..plotting.maps import plot_stability_map

        return plot_stability_map(self, ax=ax, **kwargs)


def _turning_points(model, curve: pd.DataFrame, names, kind: str, label: str, bounds) -> list:
    rows = []
    for which in names:
        v = curve[which].to_numpy()
        if len(v) < 3:
            continue
        # a rounding-level wiggle (a curve along the other axis) is no turning point
        d = np.diff(v)
        d[np.abs(d) < 1e-9 * (bounds[which][1] - bounds[which][0])] = 0.0
        for i in np.nonzero(d[:-1] * d[1:] < 0)[0] + 1:  # interior extrema only
            start = {n: float(curve[n].iloc[i]) for n in names}
            om = float(curve["omega"].iloc[i]) if "omega" in curve else 0.0
            pt = turning_point(model, kind, names, which, start, omega=om)
            kindname = ("min_" if d[i - 1] < 0 else "max_") + which
            rows.append({"kind": kindname, "curve": label, **{n: pt[n] for n in names},
                         "omega": pt["omega"]})  # fmt: skip
    return rows


def stability_map(
    model,
    x: tuple[str, float, float],
    y: tuple[str, float, float],
    *,
    grid: tuple[int, int] = (41, 41),
    settings: cont.ContinuationSettings | None = None,
    **options,
) -> StabilityMap:
    """The stability map of a model's equilibrium in two parameters.

    The Hopf points of the equilibrium are found by sweeps of ``x`` at
    several values of ``y`` and at every stability change of the coarse grid
    that no curve explains, then each is continued in both parameters
    (:func:`shimmylib.analysis.bifurcation.hopf_curves`). Divergence
    boundaries (a real eigenvalue through zero: the pitchfork of straight
    running) are continued from the branch points of the same sweeps. The
    turning points of every curve in either parameter are located by
    :func:`turning_point`.

    Parameters
    ----------
    model : SuspensionModel
        A model whose equilibrium does not move with the parameters (such as
        straight running, x = 0, of :func:`shimmylib.trailing_wheel`).
    x, y : (name, lo, hi)
        The two parameters and their ranges, SI (e.g. ``("e", -0.3, 0.3)``,
        ``("V", 5.0, 80.0)``).
    grid : (int, int)
        Points of the eigenvalue cross-check along ``x`` and ``y``.
    settings : ContinuationSettings, optional
        For the curves; keyword options (``ds_max=...``) override it.

    Returns
    -------
    StabilityMap
    """
    (a, lo_a, hi_a), (b, lo_b, hi_b) = x, y
    for n, lo, hi in (x, y):
        model.check_param(n)
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise ValueError(f"the range of {n} must be finite and increasing, got ({lo}, {hi})")
    names = (a, b)
    bounds = {a: (float(lo_a), float(hi_a)), b: (float(lo_b), float(hi_b))}
    ga = np.linspace(lo_a, hi_a, grid[0])
    gb = np.linspace(lo_b, hi_b, grid[1])
    G = stability_grid(model, names, (ga, gb))
    if settings is not None:
        options["settings"] = settings
    hopf = hopf_curves(model, names, bounds, grid=(ga, gb), max_real=G, **options)
    # divergence: branch points of the equilibrium along a at a few values of b
    base = dict(model.params)
    div: list[pd.DataFrame] = []
    scales = [hi_a - lo_a, hi_b - lo_b]
    for vb in (base.get(b, 0.5 * (lo_b + hi_b)), 0.5 * (lo_b + hi_b), lo_b, hi_b):
        vb = float(np.clip(vb, lo_b, hi_b))
        at = model.replace(**{b: vb, a: float(np.clip(base[a], lo_a, hi_a))})
        eq = cont.equilibria(at, at.equilibrium, a, bounds[a], settings=settings)
        for bp in eq.of_kind("BP") + eq.of_kind("LP"):
            pt = {a: bp.params[a], b: vb}
            if any(_near(d, pt, names, scales) for d in div):
                continue
            br = _divergence_curve(model, names, bounds, pt, settings)
            div.append(br.points[[a, b]].reset_index(drop=True))
    rows: list[dict] = []
    for i, h in enumerate(hopf):
        for s in h.special:
            rows.append({"kind": s.kind, "curve": f"H{i}", a: s.params[a], b: s.params[b],
                         "omega": s.data.get("omega", np.nan)})  # fmt: skip
        rows += _turning_points(model, h.points, names, "H", f"H{i}", bounds)
    for i, d in enumerate(div):
        rows += _turning_points(model, d, names, "divergence", f"D{i}", bounds)
    special = pd.DataFrame(rows, columns=["kind", "curve", a, b, "omega"])
    # cross-check: every stability change along a on the grid lies near a curve
    curves = [h.points[[a, b]] for h in hopf] + div
    tol = 2.0 * max(np.diff(ga).max() / scales[0], np.diff(gb).max() / scales[1])
    bad = []
    for j, vb in enumerate(gb):
        row = G[j]
        for i in range(len(ga) - 1):
            if np.isfinite(row[i]) and np.isfinite(row[i + 1]) and (row[i] > 0) != (row[i + 1] > 0):
                pt = {a: 0.5 * (ga[i] + ga[i + 1]), b: vb}
                d = _distance(curves, pt, names, scales)
                if d > tol:
                    bad.append({a: pt[a], b: vb, "distance": d})
    unexplained = pd.DataFrame(bad, columns=[a, b, "distance"])
    return StabilityMap(names, bounds, hopf, div, special, (ga, gb, G), unexplained)


# ----------------------------------------------------------------------------- limit cycles
def limit_cycles(
    model,
    name: str,
    bounds: tuple[float, float],
    *,
    settings: cont.ContinuationSettings | None = None,
    **options,
) -> list[cont.Branch]:
    """The limit-cycle branches born at the Hopf points of the equilibrium in a range.

    The equilibrium is continued in ``name`` over ``bounds`` (from the model's
    value clipped into the range); each Hopf point starts a branch of cycles
    (:func:`shimmylib.continuation.cycles`), unless it is the far end of a
    branch already computed (a closed branch from one Hopf point to another
    appears once).

    Parameters
    ----------
    model : SuspensionModel
    name : str
        The parameter (SI, e.g. ``"e"`` in m).
    bounds : (lo, hi)
    settings : ContinuationSettings, optional
        Default :data:`shimmylib.continuation.CYCLES`; keyword options such as
        ``ntst``, ``ncol``, ``max_points``, ``ds_max`` override it.

    Returns
    -------
    list of Branch
        Each with ``.points`` (a column per parameter and state, ``max_<s>``
        and ``min_<s>`` over the orbit, ``period``, ``stable``), ``.special``
        (folds LPC, period doublings PD, torus NS) and ``.stop_reason``.

    Warns
    -----
    IncompleteBranchWarning
        A branch that stopped at ``max_points`` or on a failed step, before a
        bound or another Hopf point; its ``stop_reason`` then begins with
        ``incomplete:`` and says what to try (``branch.complete`` is False).
    """
    from .bifurcation import hopf_points

    model.check_param(name)
    hs = hopf_points(model, name, bounds, settings=None)
    branches: list[cont.Branch] = []
    width = bounds[1] - bounds[0]
    for h in hs:
        # the far end of a closed branch already computed from another Hopf point
        if any(
            abs(end[name] - h.params[name]) < 1e-3 * width
            for br in branches
            for end in br.hopf_ends
        ):
            continue
        br = cont.cycles(model, h, name, bounds, settings=settings, **options)
        _mark_incomplete(br, h, hs, name)
        branches.append(br)
    return branches


_STALLED = ("reached max_points", "step size fell below", "could not land")


def _mark_incomplete(br: cont.Branch, h, hs, name: str) -> None:
    """Say so, in the stop reason and with a warning, when a branch stopped short."""
    why = br.stop_reason
    if not any(s in why for s in _STALLED):
        return
    others = [o.params[name] for o in hs if o is not h]
    expect = ""
    if others:
        near = min(others, key=lambda v: abs(v - h.params[name]))
        expect = f"; it was expected to end at the Hopf point at {name} = {near:.6g} and did not"
    br.stop_reason = (
        f"incomplete: {why}{expect}; try a finer mesh (ntst=80) or more points "
        f"(max_points={2 * len(br.points)})"
    )
    warnings.warn(
        f"the limit-cycle branch from the Hopf point at {name} = {h.params[name]:.6g} is "
        f"{br.stop_reason}",
        cont.IncompleteBranchWarning,
        stacklevel=3,
    )
