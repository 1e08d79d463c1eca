"""The thesis's printed shimmy energies (Figs 3.6-3.7) and where ours differ.

Figures 3.6 and 3.7 of S. Ran (2016) print the shimmy energy of the Von
Schlippe tyre for the combined motion ``eta = 1.5a``, ``xi = 150 deg`` (read
with ``A = 1 deg``) at ``lambda = 40a`` and ``10a``. With the string
parameters of Table II.2 the transfer functions give different numbers. This
module holds the printed values (labelled as such) and the calculations that
test explanations of the difference:

* :func:`von_schlippe_energy` evaluates eqs. 3.7-3.8 with the stiffnesses
  ``C_Fa``, ``C_Ma`` and the lengths ``sigma``, ``a`` as *independent* numbers
  (the string ties them together), so that other parameter sets can be tried;
* :func:`fit_printed_energies` finds the parameters or input readings that
  reproduce the printed numbers, by least squares;
* :func:`first_period_energy` integrates the power over the first period
  after a start from rest (a transient included), another candidate.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = [
    "PRINTED_FIG_3_6_3_7",
    "fit_printed_energies",
    "first_period_energy",
    "von_schlippe_energy",
]

#: printed on Figs 3.6 (lambda = 40a) and 3.7 (lambda = 10a): W_y, W_z, W in J
PRINTED_FIG_3_6_3_7: dict[int, dict[str, float]] = {
    40: {"W_y": 1.0867, "W_z": 0.95175, "W": 2.0384},
    10: {"W_y": 0.45032, "W_z": -0.94636, "W": -0.49605},
}


def von_schlippe_energy(
    wavelength: float | np.ndarray,
    A: float,
    eta: float,
    xi: float,
    C_Fa: float,
    C_Ma: float,
    sigma: float,
    a: float,
) -> dict[str, np.ndarray]:
    """W_y, W_z, W of the Von Schlippe tyre from eq. 3.7 with free parameters.

    Parameters
    ----------
    wavelength : float or array
        Path wavelength (m).
    A, eta, xi : float
        Yaw amplitude (rad), amplitude ratio (m/rad), phase lead (rad).
    C_Fa, C_Ma : float
        Cornering (N/rad) and aligning (N m/rad, negative) stiffness.
    sigma, a : float
        Relaxation length and half contact length (m).

    Returns
    -------
    dict
        ``"W_y", "W_z", "W"`` (J).
    """
    p = 2j * np.pi / np.asarray(wavelength, dtype=float)
    E = np.exp(-2.0 * a * p)
    L = sigma * p + 1.0
    H11 = -C_Fa * (2 * sigma * p + 1 - E) / (2 * (sigma + a) * L)
    H12 = C_Fa * (1 + E) / (2 * L)
    H21 = -C_Ma * (1 - E) / (2 * a * L)
    H22 = C_Ma * (2 * a * sigma * p - (sigma - a) + (sigma + a) * E) / (2 * a * L)
    Y = A * eta * np.exp(1j * xi)
    F = H11 * Y + H12 * A
    M = H21 * Y + H22 * A
    W_y = np.pi * np.imag(F * np.conj(Y))
    W_z = np.pi * np.imag(M * np.conj(A + 0j))
    return {"W_y": W_y, "W_z": W_z, "W": W_y + W_z}


def _string_values(params: Mapping[str, float]) -> dict[str, float]:
    a, s, cc = params["a"], params["sigma_string"], params["c_c"]
    return {
        "a": a,
        "sigma": s,
        "c_c": cc,
        "C_Fa": 2 * cc * (s + a) ** 2,
        "C_Ma": -2 * cc * a * (s * (s + a) + a * a / 3),
    }


def fit_printed_energies(
    free: Sequence[str],
    params: Mapping[str, float] | None = None,
    wavelengths: Sequence[int] = (40, 10),
) -> dict[str, object]:
    """Least-squares fit of chosen quantities to the printed energies of Figs 3.6-3.7.

    The residuals are the relative errors of ``W_y`` and ``W_z`` at the chosen
    wavelengths (four numbers for both figures).

    Parameters
    ----------
    free : sequence of str
        Names to fit, from ``"C_Fa", "C_Ma", "sigma", "a"`` (the tyre; or
        ``"c_c"`` instead of the two stiffnesses, which the string then ties
        to ``c_c, sigma, a`` by eq. 2.15) and
        ``"A", "eta", "xi"`` (the input reading); all others keep Table II.2's
        values and the reading ``A = 1 deg, eta = 1.5a, xi = 150 deg``.
    params : mapping, optional
        Starting parameters; default :func:`shimmylib.load_parameters`.
    wavelengths : sequence of int
        Wavelengths in units of ``a`` (keys of :data:`PRINTED_FIG_3_6_3_7`).

    Returns
    -------
    dict
        ``"values"`` (fitted values, SI), ``"residuals"`` (relative errors of
        ``W_y, W_z`` per wavelength), ``"max_residual"``.
    """
    from scipy.optimize import least_squares

    if params is None:
        from ..parameters import load_parameters

        params = load_parameters()
    base = _string_values(params)
    a0 = base["a"]
    base.update({"A": np.radians(1.0), "eta": 1.5 * a0, "xi": np.radians(150.0)})
    known = ("C_Fa", "C_Ma", "c_c", "sigma", "a", "A", "eta", "xi")
    if "c_c" in free and ("C_Fa" in free or "C_Ma" in free):
        raise ValueError("fit either c_c (stiffnesses tied by the string) or C_Fa/C_Ma")
    for f in free:
        if f not in known:
            raise ValueError(f"unknown quantity {f!r}; choose from {known}")
    scale = {k: abs(v) if v != 0 else 1.0 for k, v in base.items()}

    def values(z):
        v = dict(base)
        for f, zi in zip(free, z, strict=True):
            v[f] = zi * scale[f]
        if "c_c" in free:  # the string ties the stiffnesses to c_c, sigma, a (eq. 2.15)
            cc, sg, aa = v["c_c"], v["sigma"], v["a"]
            v["C_Fa"] = 2 * cc * (sg + aa) ** 2
            v["C_Ma"] = -2 * cc * aa * (sg * (sg + aa) + aa * aa / 3)
        return v

    def residuals(z):
        v = values(z)
        out = []
        for k in wavelengths:
            r = von_schlippe_energy(
                k * a0, v["A"], v["eta"], v["xi"], v["C_Fa"], v["C_Ma"], v["sigma"], v["a"]
            )
            printed = PRINTED_FIG_3_6_3_7[k]
            out += [r["W_y"] / printed["W_y"] - 1.0, r["W_z"] / printed["W_z"] - 1.0]
        return np.array(out)

    sol = least_squares(residuals, np.ones(len(free)), xtol=1e-14, ftol=1e-14, gtol=1e-14)
    v = values(sol.x)
    res = residuals(sol.x)
    return {
        "values": {f: float(v[f]) for f in free}
        | {k: float(v[k]) for k in ("C_Fa", "C_Ma") if "c_c" in free},
        "residuals": res,
        "max_residual": float(np.abs(res).max()),
    }


def first_period_energy(
    wavelength: float,
    A: float,
    eta: float,
    xi: float,
    params: Mapping[str, float] | None = None,
    points: int = 4001,
) -> dict[str, float]:
    """Energy of the first period after a start from rest (Von Schlippe, exact delay).

    The tyre rolls undeformed and straight up to ``t = 0``; the transient is
    part of the result. The steady value is :func:`shimmylib.shimmy_energy`.

    Returns
    -------
    dict
        ``"W_y", "W_z", "W"`` (J) over ``0 <= t <= T``, and the same with the
        thesis's alternative reading of the lateral power, ``Fy`` times the
        velocity of the contact-line centre (``"W_y_contact"``).
    """
    from scipy.integrate import simpson

    from ..tyres.string import simulate_von_schlippe

    if params is None:
        from ..parameters import load_parameters

        params = load_parameters()
    V = params["V"]
    w = 2 * np.pi * V / wavelength
    T = 2 * np.pi / w
    t = np.linspace(0.0, T, points)
    r = simulate_von_schlippe(
        lambda tt: A * eta * np.sin(w * tt + xi), lambda tt: A * np.sin(w * tt), t, V, params
    )
    dyw = A * eta * w * np.cos(w * t + xi)
    dpsi = A * w * np.cos(w * t)
    yc = 0.5 * (r.y1 + r.y2)
    dyc = np.gradient(yc, t, edge_order=2)
    W_y = simpson(r.Fy * dyw, x=t)
    W_z = simpson(r.Mz * dpsi, x=t)
    return {
        "W_y": float(W_y),
        "W_z": float(W_z),
        "W": float(W_y + W_z),
        "W_y_contact": float(simpson(r.Fy * dyc, x=t)),
    }
