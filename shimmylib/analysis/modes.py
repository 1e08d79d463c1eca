"""Vibration modes of straight running, tracked continuously along a parameter sweep (Sec. 6.2.1).

The modes of the linearised trailing wheel (Figs 6.7-6.11) are the complex
eigenvalues ``lambda`` of the Jacobian at x = 0 with ``Im lambda > 0``. Along a
sweep they are followed by their eigenvectors, not by sorting on frequency:
at every step the new eigenvalues are assigned to the tracks of the previous
step by a linear assignment on the mass-weighted modal assurance criterion
(MAC) of the coordinate part of the eigenvectors,

    MAC(a, b) = |a^H M b|^2 / ((a^H M a)(b^H M b)),

plus a small penalty on the eigenvalue jump from a linear prediction. Two
modes whose frequencies cross therefore keep their identity.

Definitions used on the figures:

* frequency: the damped frequency ``|Im lambda| / (2 pi)`` (Hz);
* damping ratio: ``-Re lambda / |lambda|`` (so the undamped natural frequency
  is ``|lambda| / (2 pi)``);
* name: the generalised coordinate with the largest share of the modal
  kinetic energy ``T = 1/2 dq^H M dq`` with ``dq = lambda q``, partitioned by
  coordinate as ``T_i = 1/2 Re(conj(dq_i) (M dq)_i)`` (the shares sum to one;
  with the relative belt coordinates of mctr the off-diagonal terms of M
  enter each share). Coordinates map to the names ``suspension yaw`` (psi),
  ``suspension lateral`` (y_s), ``belt lateral`` (y_b), ``belt yaw`` (psi_b),
  ``belt camber`` (gamma_b) and ``contact patch`` (y_c, psi_c).

The mass matrix ``M`` at x = 0 is the model's own
(:meth:`shimmylib.models.TrailingWheel.mass_matrix`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import pandas as pd
from scipy.optimize import linear_sum_assignment

__all__ = [
    "COORDINATE_NAMES",
    "ModeSweep",
    "coordinate_names",
    "kinetic_energy_shares",
    "mass_matrix",
    "mode_sweep",
    "track_modes",
]

#: mode names by generalised coordinate (largest kinetic-energy share)
COORDINATE_NAMES: dict[str, str] = {
    "psi": "suspension yaw",
    "y_s": "suspension lateral",
    "y_b": "belt lateral",
    "psi_b": "belt yaw",
    "gamma_b": "belt camber",
    "y_c": "contact patch",
    "psi_c": "contact patch",
}


def coordinate_names(states: Sequence[str]) -> list[str]:
    """Generalised coordinates ``q`` of a state list ``[q, dq, first-order states]``."""
    return [s for s in states if "d" + s in states]


def mass_matrix(model, p: Mapping[str, float] | None = None) -> np.ndarray:
    """Mass matrix ``M`` (nq, nq) of a trailing-wheel model at straight running."""
    return model.mass_matrix(None, p)


def kinetic_energy_shares(q: np.ndarray, lam: complex, M: np.ndarray) -> np.ndarray:
    """Share of each coordinate in the modal kinetic energy (sums to 1).

    Parameters
    ----------
    q : ndarray of complex (nq,)
        Coordinate part of the eigenvector.
    lam : complex
        Eigenvalue.
    M : ndarray (nq, nq)
        Mass matrix.
    """
    dq = lam * q
    parts = np.real(np.conj(dq) * (M @ dq))
    return parts / parts.sum()


def _mac(A: np.ndarray, B: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Mass-weighted MAC between the columns of A (nq, a) and B (nq, b) -> (a, b)."""
    cross = A.conj().T @ M @ B
    na = np.real(np.einsum("ia,ij,ja->a", A.conj(), M, A))
    nb = np.real(np.einsum("ib,ij,jb->b", B.conj(), M, B))
    return np.abs(cross) ** 2 / np.outer(na, nb)


@dataclass
class ModeSweep:
    """Tracked modes along a sweep.

    Attributes
    ----------
    parameter : str
        Swept parameter name.
    values : ndarray (m,)
        Its values (SI).
    eigenvalues : ndarray of complex (m, k)
        Eigenvalue of track ``j`` at step ``i``; NaN where the track does not
        exist (not yet born, turned real, or lost).
    shares : ndarray (m, k, nq)
        Kinetic-energy share of each coordinate.
    coordinates : list of str
    names : list of str
        Name of each track (largest mean share over the steps where it exists).
    """

    parameter: str
    values: np.ndarray
    eigenvalues: np.ndarray
    shares: np.ndarray
    coordinates: list[str]
    names: list[str] = field(default_factory=list)

    @property
    def frequency(self) -> np.ndarray:
        """Damped frequency ``|Im lambda| / (2 pi)`` (Hz), (m, k)."""
        return np.abs(self.eigenvalues.imag) / (2.0 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """``-Re lambda / |lambda|`` (dimensionless), (m, k)."""
        return -self.eigenvalues.real / np.abs(self.eigenvalues)

    @property
    def natural_frequency(self) -> np.ndarray:
        """Undamped ``|lambda| / (2 pi)`` (Hz), (m, k)."""
        return np.abs(self.eigenvalues) / (2.0 * np.pi)

    def below(self, fmax: float) -> list[int]:
        """Tracks whose damped frequency is below ``fmax`` somewhere on the sweep."""
        f = self.frequency
        return [j for j in range(f.shape[1]) if np.nanmin(np.where(np.isnan(f[:, j]),
                np.inf, f[:, j])) < fmax]  # fmt: skip

    def to_frame(self) -> pd.DataFrame:
        """Long table: parameter, track, name, frequency (Hz), damping ratio, Re, Im."""
        rows = []
        for j, name in enumerate(self.names):
            for i, v in enumerate(self.values):
                lam = self.eigenvalues[i, j]
                if np.isnan(lam):
                    continue
                rows.append((v, j, name, abs(lam.imag) / (2 * np.pi), -lam.real / abs(lam),
                             lam.real, lam.imag))  # fmt: skip
        return pd.DataFrame(rows, columns=[self.parameter, "track", "name", "frequency_hz",
                                           "damping_ratio", "re", "im"])  # fmt: skip

    def crossing_unstable(self) -> pd.DataFrame:
        """Where a track's real part changes sign (linear interpolation): the Hopf points."""
        rows = []
        for j, name in enumerate(self.names):
            re = self.eigenvalues[:, j].real
            for i in range(len(re) - 1):
                a, b = re[i], re[i + 1]
                if np.isfinite(a) and np.isfinite(b) and a * b < 0:
                    t = a / (a - b)
                    v = self.values[i] + t * (self.values[i + 1] - self.values[i])
                    f = (1 - t) * self.frequency[i, j] + t * self.frequency[i + 1, j]
                    rows.append((name, j, v, f, "unstable" if b > 0 else "stable"))
        return pd.DataFrame(rows, columns=["name", "track", self.parameter, "frequency_hz",
                                           "becomes"])  # fmt: skip


def track_modes(
    jacobian: Callable[[float], np.ndarray],
    values: npt.ArrayLike,
    nq: int,
    mass: Callable[[float], np.ndarray] | np.ndarray,
    *,
    min_mac: float = 0.2,
    eig_weight: float = 0.1,
    coordinates: Sequence[str] | None = None,
    parameter: str = "p",
) -> ModeSweep:
    """Follow the oscillatory modes of ``jacobian(v)`` along ``values`` by eigenvector matching.

    Parameters
    ----------
    jacobian : callable
        ``v -> J`` (n, n), the state matrix at parameter value ``v``; states
        ordered ``[q (nq), dq (nq), first-order states]``.
    values : array_like (m,)
        The sweep (monotone, finely enough spaced for the modes to change
        little between steps).
    nq : int
        Number of generalised coordinates.
    mass : callable or ndarray
        Mass matrix (nq, nq), fixed or ``v -> M``.
    min_mac : float
        Below this MAC a candidate is not accepted as the continuation of a
        track (a new track starts instead).
    eig_weight : float
        Weight of the relative eigenvalue jump (from a linear prediction) in
        the assignment cost ``1 - MAC + eig_weight * |dlambda| / |lambda|``.
    coordinates : sequence of str, optional
        Names of the coordinates (default ``q0, q1, ...``).
    parameter : str

    Returns
    -------
    ModeSweep
    """
    vals = np.asarray(values, dtype=float)
    coords = list(coordinates) if coordinates is not None else [f"q{i}" for i in range(nq)]
    tracks_lam: list[dict[int, complex]] = []
    tracks_vec: list[np.ndarray] = []
    tracks_share: list[dict[int, np.ndarray]] = []
    active: list[int] = []
    for i, v in enumerate(vals):
        J = jacobian(v)
        M = mass(v) if callable(mass) else np.asarray(mass)
        lam, vec = np.linalg.eig(J)
        keep = lam.imag > 1e-9 * max(1.0, np.abs(lam).max())
        lam, Q = lam[keep], vec[:nq, keep]
        Q = Q / np.sqrt(np.real(np.einsum("ia,ij,ja->a", Q.conj(), M, Q)))[None]
        matched: dict[int, int] = {}
        if active and len(lam):
            prev = np.stack([tracks_vec[t] for t in active], axis=1)
            mac = _mac(prev, Q, M)
            pred = []
            for t in active:
                hist = tracks_lam[t]
                if i - 1 in hist and i - 2 in hist:
                    pred.append(2 * hist[i - 1] - hist[i - 2])
                else:
                    pred.append(hist[max(hist)])
            pred = np.asarray(pred)
            jump = np.abs(pred[:, None] - lam[None]) / np.maximum(np.abs(pred[:, None]), 1e-12)
            cost = 1.0 - mac + eig_weight * jump
            rows, cols = linear_sum_assignment(cost)
            for r, c in zip(rows, cols, strict=True):
                if mac[r, c] >= min_mac:
                    matched[c] = active[r]
        new_active = []
        for c in range(len(lam)):
            if c in matched:
                t = matched[c]
            else:
                t = len(tracks_lam)
                tracks_lam.append({})
                tracks_vec.append(Q[:, c])
                tracks_share.append({})
            # fix the phase of the eigenvector to follow the previous one
            ref = tracks_vec[t]
            ph = np.vdot(ref, M @ Q[:, c])
            qc = Q[:, c] * (np.conj(ph) / abs(ph) if abs(ph) > 0 else 1.0)
            tracks_vec[t] = qc
            tracks_lam[t][i] = lam[c]
            tracks_share[t][i] = kinetic_energy_shares(qc, lam[c], M)
            new_active.append(t)
        active = new_active
    k = len(tracks_lam)
    E = np.full((len(vals), k), np.nan, dtype=complex)
    S = np.full((len(vals), k, nq), np.nan)
    for t in range(k):
        for i, lam_ in tracks_lam[t].items():
            E[i, t] = lam_
            S[i, t] = tracks_share[t][i]
    names = []
    for t in range(k):
        mean = np.nanmean(S[:, t], axis=0)
        c = coords[int(np.nanargmax(mean))]
        names.append(COORDINATE_NAMES.get(c, c))
    return ModeSweep(parameter, vals, E, S, coords, names)


def mode_sweep(
    model,
    name: str,
    values: npt.ArrayLike,
    params: Mapping[str, float] | None = None,
    **options,
) -> ModeSweep:
    """Modes of straight running of a trailing-wheel model along one parameter.

    Parameters
    ----------
    model : TrailingWheel
        From :func:`shimmylib.trailing_wheel` (any tyre, with or without
        lateral flexibility).
    name : str
        Swept parameter (SI, e.g. ``"e"`` in m, ``"V"`` in m/s).
    values : array_like
    params : mapping, optional
        Base parameters (default the model's).
    **options
        Passed to :func:`track_modes`.

    Returns
    -------
    ModeSweep
        Track names are the coordinate names of :data:`COORDINATE_NAMES`.
    """
    base = dict(model.params if params is None else params)
    x0 = np.zeros(len(model.states))
    coords = coordinate_names(model.states)

    def p_of(v: float) -> dict[str, float]:
        return {**base, name: float(v)}

    return track_modes(
        lambda v: model.jac(x0, p_of(v)),
        values,
        len(coords),
        lambda v: mass_matrix(model, p_of(v)),
        coordinates=coords,
        parameter=name,
        **options,
    )
