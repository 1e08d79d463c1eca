"""The sparse LU's kept column order (ColumnOrder): same solutions and determinant
signs as a factorisation from scratch, on matrices of one pattern and of another."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from shimmylib.continuation._engine import ColumnOrder, Factor


def _matrix(rng, pattern, n):
    """A well-conditioned sparse matrix on ``pattern`` (rows, cols) with random values."""
    rows, cols = pattern
    vals = rng.standard_normal(rows.size)
    A = sp.csc_matrix((vals, (rows, cols)), shape=(n, n))
    return A + sp.identity(n, format="csc") * (2.0 + np.abs(A).sum(axis=1).max())


def test_a_kept_order_solves_and_signs_like_a_fresh_factorisation():
    rng = np.random.default_rng(5)
    n = 60
    pattern = (rng.integers(0, n, 400), rng.integers(0, n, 400))
    order = ColumnOrder()
    signs = set()
    for k in range(6):
        A = _matrix(rng, pattern, n)
        if k % 2:  # the first row negated: the determinant changes sign, the pattern stays
            A = sp.csc_matrix(sp.diags(np.r_[-1.0, np.ones(n - 1)]) @ A)
        b = rng.standard_normal(n)
        kept = Factor(A, order=order)
        assert (kept.q is not None) == (k > 0)  # the first one computes the order
        x = kept.solve(b)
        assert np.allclose(A @ x, b, rtol=0, atol=1e-10 * np.abs(b).max())
        assert kept.det_sign() == np.sign(np.linalg.det(A.toarray()))
        assert kept.det_sign() == Factor(A).det_sign()
        signs.add(kept.det_sign())
    assert signs == {-1.0, 1.0}


def test_a_new_pattern_gets_its_own_order():
    rng = np.random.default_rng(6)
    n = 40
    order = ColumnOrder()
    A = _matrix(rng, (rng.integers(0, n, 200), rng.integers(0, n, 200)), n)
    Factor(A, order=order)
    B = _matrix(rng, (rng.integers(0, n, 200), rng.integers(0, n, 200)), n)
    assert not order.fits(B)
    fac = Factor(B, order=order)
    x = fac.solve(np.ones(n))
    assert np.allclose(B @ x, np.ones(n), atol=1e-10)
    assert fac.det_sign() == np.sign(np.linalg.det(B.toarray()))


def test_a_border_row_keeps_its_zeros_as_entries():
    """The bordered matrix has one pattern whatever the row's values (zeros included)."""
    rng = np.random.default_rng(7)
    n = 30
    A = _matrix(rng, (rng.integers(0, n, 120), rng.integers(0, n, 120)), n)[: n - 1, :]
    order = ColumnOrder()
    row1, row2 = rng.standard_normal(n), rng.standard_normal(n)
    row2[::3] = 0.0
    Factor(A, row1, order=order)
    fac = Factor(A, row2, order=order)
    assert fac.q is not None  # the kept order served the second row
    M = sp.vstack([A, sp.csr_matrix(row2)]).toarray()
    x = fac.solve(np.arange(n, dtype=float))
    assert np.allclose(M @ x, np.arange(n), atol=1e-9)
