"""The trailing wheel studies of chapter 5 (Ran 2016): the thesis's settings and analytic checks.

The generic studies live in :mod:`shimmylib.analysis.bifurcation`; this module
adds what belongs to the thesis only:

* :data:`E_RANGE`, the trail range of the one-parameter sweeps of chapter 5,
  and the wrappers :func:`equilibrium_branch`, :func:`hopf_points` and
  :func:`limit_cycle_branch` that use it as their default;
* :func:`shimmy_model`, the thesis's trailing wheel with some parameters
  changed (on the thesis baseline, :func:`shimmylib.load_parameters`);
* :func:`pitchfork_trail`, :func:`hopf_trails` and
  :func:`lateral_boundaries`, the analytic positions of Sec. 5.1.1 and
  eqs. 2.31-2.32;
* :func:`free_response`, the free response from an initial yaw angle used on
  the figures of Secs. 5.1-5.2 (several angles in one batched run).

The generic functions the chapter's pages also call are re-exported, so a
page imports this one module.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .. import continuation as cont
from ..analysis import bifurcation as _generic
from ..analysis.bifurcation import cycle_table, hopf_curves, positive_peaks, stability_grid
from ..analysis.simulate import SimulationResult, simulate
from ..models import TrailingWheel, trailing_wheel
from ..parameters import load_parameters
from ..tyres.magic_formula import cornering_stiffness, pneumatic_trail

__all__ = [
    "E_RANGE",
    "cycle_table",
    "equilibrium_branch",
    "free_response",
    "hopf_curves",
    "hopf_points",
    "hopf_trails",
    "lateral_boundaries",
    "limit_cycle_branch",
    "pitchfork_trail",
    "positive_peaks",
    "shimmy_model",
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
    model: TrailingWheel, name: str = "e", bounds: tuple[float, float] = E_RANGE, **options
) -> cont.Branch:
    """:func:`shimmylib.analysis.bifurcation.equilibrium_branch` over the thesis's trail range."""
    return _generic.equilibrium_branch(model, name, bounds, **options)


def hopf_points(
    model: TrailingWheel, name: str = "e", bounds: tuple[float, float] = E_RANGE, **options
) -> list[cont.SpecialPoint]:
    """:func:`shimmylib.analysis.bifurcation.hopf_points` over the thesis's trail range."""
    return _generic.hopf_points(model, name, bounds, **options)


def limit_cycle_branch(
    model: TrailingWheel,
    start: cont.SpecialPoint | tuple[np.ndarray, np.ndarray],
    name: str = "e",
    bounds: tuple[float, float] = E_RANGE,
    **options,
) -> cont.Branch:
    """:func:`shimmylib.analysis.bifurcation.limit_cycle_branch` over the thesis's trail range."""
    return _generic.limit_cycle_branch(model, start, name, bounds, **options)


def free_response(
    model: TrailingWheel,
    psi0_deg: float | Sequence[float],
    t_end: float,
    *,
    n_out: int = 2000,
    rtol: float = 1e-6,
    atol: float = 1e-8,
    method: str = "Radau",
) -> SimulationResult | list[SimulationResult]:
    """Free response from an initial yaw angle (all other states zero), as on Figs. 5.4-5.10.

    Several initial angles are integrated together as one batched run
    (:func:`shimmylib.simulate` with a batch of initial states).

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
    method : str
        The integrator (:func:`shimmylib.simulate`); ``"CVODE"`` for long runs of
        the contact-patch models.

    Returns
    -------
    SimulationResult, or a list of them for a sequence of angles.
    """
    single = np.ndim(psi0_deg) == 0
    psi0 = np.atleast_1d(np.asarray(psi0_deg, dtype=float))
    X0 = np.zeros((len(model.states), psi0.size))
    X0[model.states.index("psi")] = np.radians(psi0)
    t = np.linspace(0.0, t_end, int(n_out * t_end) + 1)
    runs = simulate(
        model, t_end, x0=X0, t_eval=t, rtol=rtol, atol=atol, blowup=np.inf, method=method
    )
    return runs[0] if single else runs
