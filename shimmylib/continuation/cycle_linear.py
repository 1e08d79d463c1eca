"""The linearised collocation problem of a cycle: critical eigenfunctions and forms.

Shared by branch switching (:mod:`.cycle_switch`) and the curves of cycle
bifurcations (:mod:`.cycle_curves`).  The linearised collocation operator on nodal
values v (nnodes, n) is the block matrix ``blk`` of the cycle problem (collocation
rows) completed by n boundary rows ``v(1) - mu v(0)``: singular exactly when mu is
a Floquet multiplier of the discretised cycle.  With mu = -1 it gives the
period-doubling eigenfunction; with mu = exp(i theta) the Neimark-Sacker one.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .collocation import Collocation

__all__ = ["boundary_operator", "bordered_operator", "null_vectors", "form_gradient"]


def _triplets(col: Collocation, blk: np.ndarray, mu: complex):
    n, nc, last = col.n, col.ncoll, (col.nnodes - 1) * col.n
    ia = np.arange(n)
    dtype = complex if isinstance(mu, complex) or np.iscomplexobj(mu) else float
    rows = [col.blk_rows, nc + ia, nc + ia]
    cols = [col.blk_cols, last + ia, ia]
    vals = [blk.ravel().astype(dtype, copy=False), np.ones(n, dtype), np.full(n, -mu, dtype)]
    return rows, cols, vals


def boundary_operator(col: Collocation, blk: np.ndarray, mu: complex) -> sp.csc_matrix:
    """The nu x nu matrix [collocation blocks; v(1) - mu v(0)] (complex if mu is)."""
    rows, cols, vals = _triplets(col, blk, mu)
    return sp.csc_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(col.nu, col.nu)
    )


def bordered_operator(
    col: Collocation, blk: np.ndarray, mu: complex, b: np.ndarray, c: np.ndarray
) -> sp.csc_matrix:
    """[[A, b], [c^T, 0]] with A the boundary operator, assembled in one go."""
    rows, cols, vals = _triplets(col, blk, mu)
    nu, ar = col.nu, np.arange(col.nu)
    rows += [ar, np.full(nu, nu)]
    cols += [np.full(nu, nu), ar]
    vals += [b, c]
    return sp.csc_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(nu + 1, nu + 1),
    )


def null_vectors(A: sp.spmatrix, iterations: int = 3, seed: int = 0) -> tuple[np.ndarray, ...]:
    """Right and left (plain transpose) near-null vectors of a nearly singular A.

    Inverse iteration from a fixed random start: at a located bifurcation the
    smallest singular value is many orders below the next, so three solves give
    the vectors to rounding.
    """
    rng = np.random.default_rng(seed)
    n = A.shape[0]
    A = sp.csc_matrix(A)
    try:
        lu = spla.splu(A)
    except RuntimeError:  # exactly singular to the pivot: move off it by rounding
        lu = spla.splu(A + sp.identity(n, dtype=A.dtype, format="csc") * 1e-13 * abs(A).max())
    v = rng.standard_normal(n).astype(A.dtype)
    w = rng.standard_normal(n).astype(A.dtype)
    for _ in range(iterations):
        v = lu.solve(v)
        v /= np.linalg.norm(v)
        w = lu.solve(w, trans="T")
        w /= np.linalg.norm(w)
    return v, w


def form_gradient(prob, y: np.ndarray, wc: np.ndarray, vU: np.ndarray) -> np.ndarray:
    """Gradient over y = (U, T/T0, s) of sum_c wc_c . (blk(y) vU)_c.

    ``blk`` are the collocation blocks d/dtau - T J(u(c)) of ``prob`` (a
    :class:`~.cycle_problem.CycleProblem`); ``wc`` (N m, n) weights the
    collocation rows and ``vU`` (nnodes, n) are nodal values; either may be
    complex.  The second derivatives of f enter only as the derivative of
    J(u)^T w along v, one central difference of ``jac`` per collocation point in
    the direction of v (J is symmetric in its last two indices' derivative).
    """
    col, n = prob.col, prob.n
    U, T, s = prob.unpack(y)
    p = prob.pm.values(s)
    u, _ = col.at_collocation(U, prob.tau)
    X = u.reshape(-1, n).T
    vc = np.einsum("ik,jkn->jin", col.Lc, vU[col.idx]).reshape(-1, n)  # (N m, n)
    scale = 1.0 + np.max(np.abs(X))
    gu = np.zeros(vc.shape, dtype=np.result_type(wc, vc))
    for part, unit in ((vc.real, 1.0), (vc.imag, 1j)):
        size = np.max(np.abs(part))
        if size == 0.0:
            continue
        h = 1e-6 * scale / size
        dJ = (prob.sys.jac_batch(X + h * part.T, p) - prob.sys.jac_batch(X - h * part.T, p)) / (
            2 * h
        )
        gu = gu + unit * np.einsum("ma,mab->mb", wc, dJ)
    Jc = prob.sys.jac_batch(X, p)
    G = (-T * gu).reshape(col.N, col.m, n)
    gU = np.zeros((col.nnodes, n), dtype=G.dtype)
    np.add.at(gU, col.idx, np.einsum("ik,jin->jkn", col.Lc, G))
    gT = -prob.T0 * np.einsum("ma,mab,mb->", wc, Jc, vc)
    gs = []
    for k, name in enumerate(prob.pm.names):
        hp = 1e-6 * max(1.0, abs(p[name]))
        qp, qm = dict(p), dict(p)
        qp[name] += hp
        qm[name] -= hp
        dJ = (prob.sys.jac_batch(X, qp) - prob.sys.jac_batch(X, qm)) / (2 * hp)
        gs.append(-T * prob.pm.scale[k] * np.einsum("ma,mab,mb->", wc, dJ, vc))
    return np.concatenate([gU.ravel(), [gT], gs])
