"""Baseline characteristics of the tyre models (Ran 2016, Sec. 4.1.2 and 4.2.1).

* :func:`step_response`: the force on the wheel after a step in side slip
  (Fig. 4.3). The wheel centre runs straight (psi = 0) and from s = 0 on
  moves sideways with ``dy_w/dt = -V alpha``, so that the steady-state slip
  seen by the Magic Formula equals the step ``alpha`` exactly (eq. 4.1 with
  V_x = V, V_y = -V alpha).
* :func:`relaxation_length`: the distance travelled until the force reaches
  ``1 - 1/e`` (63.2 %) of its steady-state value (Fig. 4.4), the distance at
  which a first-order lag with that relaxation length would be.
* :func:`tune_stiffness`: the carcass stiffness ``k_c`` of mc (or the residual
  stiffness ``k_cy`` of mctr) for which the 1-degree step response at 4 kN
  matches model m with sigma = sigma_mf (Sec. 4.2.1); three criteria.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..models import tyre_only
from ..parameters import load_parameters
from ..tyres.magic_formula import cornering_stiffness, magic_formula

__all__ = [
    "belt_frequencies",
    "k_cpsi_from_total",
    "StepResponse",
    "step_responses",
    "relaxation_length",
    "step_response",
    "tune_stiffness",
]

_FRACTION = 1.0 - np.exp(-1.0)


@dataclass
class StepResponse:
    """Force on the wheel against distance after a side slip step.

    Attributes
    ----------
    s : ndarray
        Distance travelled (m).
    Fy : ndarray
        Lateral force on the wheel (N).
    Fy_steady : float
        Steady-state force, the Magic Formula at the step slip (N).
    Fyc : ndarray
        Force at the contact patch (N).
    alpha, F_z, V : float
        Step (rad), vertical force (N), speed (m/s).
    """

    s: np.ndarray
    Fy: np.ndarray
    Fy_steady: float
    Fyc: np.ndarray
    alpha: float
    F_z: float
    V: float

    def relaxation_length(self, fraction: float = _FRACTION) -> float:
        """Distance at which Fy first reaches ``fraction`` of its steady value (m)."""
        target = fraction * self.Fy_steady
        r = self.Fy - target
        k = np.flatnonzero(np.sign(r) != np.sign(r[0]))
        if r[0] == 0 or not k.size:
            raise ValueError(f"the response does not reach {fraction:.3f} of its steady value")
        i = k[0]
        return float(self.s[i - 1] - r[i - 1] * (self.s[i] - self.s[i - 1]) / (r[i] - r[i - 1]))


_MODELS: dict = {}


def _model(tyre: str):
    if tyre not in _MODELS:
        _MODELS[tyre] = tyre_only(tyre)
    return _MODELS[tyre]


def step_responses(
    tyre: str,
    alpha_deg,
    F_z=None,
    params: Mapping[str, float] | None = None,
    *,
    distance: float = 1.5,
    n: int = 601,
    rtol: float = 1e-6,
    atol: float | None = None,
    **changes: float,
) -> list[StepResponse]:
    """Step responses for many slip steps and loads at once (Figs. 4.3, 4.4).

    All responses are integrated together as one block-diagonal system (the
    generated model code is vectorised over a trailing axis), with Radau and
    the exact, sparse Jacobian.

    Parameters
    ----------
    tyre : {"m", "mc", "mct", "mctr"}
    alpha_deg : float or array_like
        Sizes of the steps (deg).
    F_z : float or array_like, optional
        Vertical forces (N), broadcast against ``alpha_deg``; default the
        parameter set's.
    params : mapping, optional
        SI parameters; default the thesis baseline.
    distance : float
        Distance to simulate (m).
    n : int
        Number of output points.
    rtol, atol : float
        Solver tolerances; the default ``atol`` is 1e-7 m or rad on positions
        and slips, 1e-4 on velocities (the force then is accurate to about
        0.05 N, while the lightly damped contact patch ringing at about
        1.7 kHz need not be followed below that level).
    **changes : float or array_like
        Further parameter changes (SI), e.g. ``k_c=1.3e5``, ``V=10``; arrays
        are broadcast with ``alpha_deg`` and ``F_z`` (not ``V``).

    Returns
    -------
    list of StepResponse
        One per broadcast (alpha, F_z, changes) combination, flattened.
    """
    import scipy.sparse as sps
    from scipy.integrate import solve_ivp

    model = _model(tyre)
    p = dict(model.params if params is None else {k: params[k] for k in model.params})
    scalars = {k: float(v) for k, v in changes.items() if np.ndim(v) == 0}
    arrays = {k: np.asarray(v, float) for k, v in changes.items() if np.ndim(v) > 0}
    p.update(scalars)
    model.param_vector(p)  # validate the scalar parameters
    bc = np.broadcast_arrays(
        np.atleast_1d(np.asarray(alpha_deg, float)),
        np.atleast_1d(np.asarray(p["F_z"] if F_z is None else F_z, float)),
        *arrays.values(),
    )
    a, Fz = np.radians(bc[0].ravel()), bc[1].ravel().copy()
    varied = {k: v.ravel().copy() for k, v in zip(arrays, bc[2:], strict=True)}
    for k, v in varied.items():
        for vi in np.unique(v):
            model.param_vector(dict(p, **{k: vi}))
    if np.any(Fz <= 0):
        raise ValueError("F_z must be positive")
    m = a.size
    ns = len(model.states)
    V = p["V"]
    if "V" in varied:
        raise ValueError("the speed cannot vary within one batch")
    names = model.param_names
    P = [p[k] for k in names]
    P[names.index("F_z")] = Fz
    for k, v in varied.items():
        P[names.index(k)] = v
    U = np.zeros((6, m))
    U[1] = -V * a

    def unpack(y):
        return y.reshape(ns, m)

    rows = np.repeat(np.arange(ns), ns)[:, None] * m + np.arange(m)[None, :]
    cols = np.tile(np.arange(ns), ns)[:, None] * m + np.arange(m)[None, :]

    def fun(t, y):
        return model.evaluate(unpack(y), U, P, load=False)[0].ravel()

    def jac(t, y):
        J = model.jacobians(unpack(y), U, None, P)[0]  # (ns, ns, m)
        return sps.csc_matrix((J.reshape(ns * ns, m).ravel(), (rows.ravel(), cols.ravel())),
                              shape=(ns * m, ns * m))  # fmt: skip

    if atol is None:
        nq = len(model.coordinates)
        scale = np.full(ns, 1e-7)
        scale[nq : 2 * nq] = 1e-4
        atol = np.repeat(scale, m)
    T = distance / V
    t_eval = np.linspace(0.0, T, n)
    sol = solve_ivp(
        fun, (0.0, T), np.zeros(ns * m), method="Radau", jac=jac, t_eval=t_eval,
        rtol=rtol, atol=atol,
    )  # fmt: skip
    if sol.status != 0:
        raise RuntimeError(f"step response stopped at s = {V * sol.t[-1]:.4g} m: {sol.message}")
    X = sol.y.reshape(ns, m, -1)
    Pe = [v[:, None] if isinstance(v, np.ndarray) else v for v in P]
    Ue = np.broadcast_to(U[:, :, None], (6, m, X.shape[2]))
    _, load, Tc = model.evaluate(X, Ue, Pe)
    Fy_ss, _ = magic_formula(a, Fz, 0.0, p)
    return [
        StepResponse(
            s=V * sol.t,
            Fy=load[0, i],
            Fy_steady=float(Fy_ss[i]),
            Fyc=Tc[0, i],
            alpha=float(a[i]),
            F_z=float(Fz[i]),
            V=V,
        )  # fmt: skip
        for i in range(m)
    ]


def step_response(
    tyre: str,
    alpha_deg: float,
    F_z: float | None = None,
    params: Mapping[str, float] | None = None,
    *,
    distance: float = 1.5,
    n: int = 601,
    **changes: float,
) -> StepResponse:
    """Step response of a tyre model to one side slip step (Fig. 4.3).

    See :func:`step_responses` for the parameters.
    """
    return step_responses(tyre, alpha_deg, F_z, params, distance=distance, n=n, **changes)[0]


def relaxation_length(
    tyre: str, alpha_deg: float, F_z: float | None = None, params=None, **changes: float
) -> float:
    """Relaxation length identified from a step response (63.2 % of steady state), in m."""
    dist = 4.0 * load_parameters()["sigma_mf"]
    return step_response(tyre, alpha_deg, F_z, params, distance=dist, **changes).relaxation_length()


CRITERIA = ("lsq", "63%", "area")


def tune_stiffness(
    tyre: str = "mc",
    criterion: str | tuple[str, ...] = "lsq",
    *,
    alpha_deg: float = 1.0,
    F_z: float = 4000.0,
    params: Mapping[str, float] | None = None,
    distance: float = 1.5,
    bracket: tuple[float, float] | None = None,
    rounds: int = 3,
    **changes: float,
) -> float | dict[str, float]:
    """Carcass (mc: ``k_c``) or residual (mctr: ``k_cy``) stiffness matching model m.

    Parameters
    ----------
    tyre : {"mc", "mct", "mctr"}
    criterion : {"lsq", "63%", "area"} or a tuple of them
        ``"lsq"``: least squares between the two step responses over
        ``0 <= s <= distance``; ``"63%"``: the same relaxation length
        (distance to 63.2 % of the steady state); ``"area"``: the same area
        between the response and its steady value (for a linear first-order
        lag this area is sigma times the steady value). Several criteria are
        solved together, on the same batches of step responses.
    alpha_deg, F_z : float
        The step (1 deg) and the vertical force (4 kN) of Sec. 4.2.1.
    params : mapping, optional
    distance : float
        Range of the least-squares fit (m).
    bracket : (float, float), optional
        Search interval of the stiffness (N/m); default within a factor 1.3
        of the linear estimate ``K_ya / (sigma_mf - sigma_c)`` for mc and
        ``(1e5, 5e5)`` for mctr.
    rounds : int
        Number of grid refinements (9 stiffnesses each, 4 times finer each time).
    **changes : float
        Further parameter changes, e.g. the speed ``V``.

    Returns
    -------
    float or dict
        The stiffness in N/m (a dict by criterion when a tuple was given).
    """
    crits = (criterion,) if isinstance(criterion, str) else tuple(criterion)
    for c in crits:
        if c not in CRITERIA:
            raise ValueError(f"criterion must be one of {CRITERIA}, not {c!r}")
    name = {"mc": "k_c", "mct": "k_c", "mctr": "k_cy"}.get(tyre)
    if name is None:
        raise ValueError(f"tune_stiffness is for mc, mct or mctr, not {tyre!r}")
    base = load_parameters() if params is None else params
    long = max(distance, 6.0 * base["sigma_mf"])
    ref = step_response("m", alpha_deg, F_z, params, distance=long, n=1201, **changes)
    near = ref.s <= distance * (1 + 1e-12)
    ref_area = float(np.trapezoid(ref.Fy_steady - ref.Fy, ref.s))

    def measure(r, c):
        if c == "lsq":
            return float(np.trapezoid((r.Fy[near] - ref.Fy[near]) ** 2, r.s[near]))
        if c == "63%":
            return r.relaxation_length() - ref.relaxation_length()
        return float(np.trapezoid(r.Fy_steady - r.Fy, r.s)) - ref_area

    if bracket is None:
        if tyre == "mctr":
            bracket = (1e5, 5e5)
        else:
            k0 = cornering_stiffness(F_z, base) / (base["sigma_mf"] - base["sigma_c"])
            bracket = (k0 / 1.3, k0 * 1.3)
    ng = 9
    lims = {c: (np.log(bracket[0]), np.log(bracket[1])) for c in crits}
    result: dict[str, float] = {}
    for rnd in range(rounds):
        grids = {c: np.linspace(*lims[c], ng) for c in crits}
        ks = np.exp(np.concatenate([grids[c] for c in crits]))
        rs = step_responses(tyre, alpha_deg, F_z, params, distance=long, n=1201, **{name: ks},
                            **changes)  # fmt: skip
        for j, c in enumerate(crits):
            grid = grids[c]
            vals = np.array([measure(r, c) for r in rs[j * ng : (j + 1) * ng]])
            if c == "lsq":
                i = int(np.clip(np.argmin(vals), 1, ng - 2))
                y0, y1, y2 = vals[i - 1 : i + 2]
                h = grid[1] - grid[0]
                best = grid[i] + 0.5 * h * (y0 - y2) / (y0 - 2 * y1 + y2)
            else:
                sign = np.flatnonzero(np.sign(vals[1:]) != np.sign(vals[:-1]))
                if not sign.size:
                    raise ValueError(f"no stiffness in {bracket} matches by criterion {c}")
                i = int(sign[0])
                best = grid[i] - vals[i] * (grid[i + 1] - grid[i]) / (vals[i + 1] - vals[i])
                i = int(np.clip(i, 1, ng - 2))
            result[c] = float(np.exp(best))
            if rnd < rounds - 1:
                lims[c] = (grid[i - 1], grid[i + 1])
    return result[crits[0]] if isinstance(criterion, str) else result


def belt_frequencies(params: Mapping[str, float] | None = None) -> dict[str, float]:
    """Natural frequencies of the rigid ring's belt with the rim fixed (Appendix II), in Hz.

    The mass and stiffness matrices are taken from the derived rigid ring
    equations (:func:`shimmylib.tyre_only`, model mctr) linearised at rest,
    with the wheel fixed, the belt not rotating and free of the road (contact
    patch mass, inertia and residual stiffnesses set to zero). Each mode is
    named after the belt coordinate that dominates it.

    Returns
    -------
    dict
        ``{"lateral": f_y, "yaw": f_psi, "camber": f_gamma}``.
    """
    import scipy.linalg

    model = _model("mctr")
    p = dict(model.params if params is None else {k: params[k] for k in model.params})
    p.update(m_c=0.0, I_cz=0.0, k_cy=0.0, k_cpsi=0.0, d_cy=0.0, d_cpsi=0.0, V=1e-9)
    # the free belt: contact patch removed, so not a valid full model
    M, K = model.coordinate_matrices(p, validate=False)
    belt = [model.states.index(n) for n in ("y_b", "psi_b", "gamma_b")]
    Mb = M[np.ix_(belt, belt)]
    Kb = K[np.ix_(belt, belt)]
    w2, vec = scipy.linalg.eigh(Kb, Mb)
    labels = ["lateral", "yaw", "camber"]
    weight = np.abs(vec) * np.sqrt(np.diag(Mb))[:, None]  # (coordinate, mode)
    out: dict[str, float] = {}
    for _ in range(3):  # the largest weights first; a repeated frequency is shared
        i, k = np.unravel_index(np.argmax(weight), weight.shape)
        out[labels[i]] = float(np.sqrt(w2[k]) / (2 * np.pi))
        weight[i, :] = -1.0
        weight[:, k] = -1.0
    return {name: out[name] for name in labels}


def k_cpsi_from_total(params: Mapping[str, float] | None = None) -> float:
    """Contact patch yaw stiffness from the total tyre yaw stiffness (eq. II.8), N m/rad.

    The belt and the contact patch yaw springs act in series:
    ``1/k_psi,tyre = 1/k_bpsi + 1/k_cpsi``.
    """
    p = load_parameters() if params is None else params
    inv = 1.0 / p["k_psi_tyre"] - 1.0 / p["k_bpsi"]
    if not inv > 0:
        raise ValueError("the total yaw stiffness must be below the belt's (springs in series)")
    return 1.0 / inv
