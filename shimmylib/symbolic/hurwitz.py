"""Hurwitz determinants and Lienard-Chipart conditions of a polynomial.

For ``a0 s^n + a1 s^(n-1) + ... + an`` with ``a0 > 0`` all roots lie in the
open left half-plane iff every Hurwitz determinant is positive; the
Lienard-Chipart form needs only ``an, a(n-2), ... > 0`` and the alternate
determinants ``Delta_(n-1), Delta_(n-3), ... > 0``.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from .reproducible import reproducible

__all__ = ["hurwitz_determinants", "hurwitz_matrix", "lienard_chipart"]


def _coeffs(poly: sp.Poly | Sequence) -> list:
    if isinstance(poly, sp.Poly):
        return list(poly.all_coeffs())
    return list(poly)


def hurwitz_matrix(poly: sp.Poly | Sequence) -> sp.Matrix:
    """The n x n Hurwitz matrix ``H[i, j] = a_(2j - i + 1)`` (1-based i, j).

    Parameters
    ----------
    poly : sympy.Poly or sequence
        The polynomial, or its coefficients ``[a0, a1, ..., an]`` from the
        highest power down.
    """
    c = _coeffs(poly)
    n = len(c) - 1
    H = sp.zeros(n, n)
    for i in range(n):
        for j in range(n):
            k = 2 * (j + 1) - (i + 1)
            if 0 <= k <= n:
                H[i, j] = c[k]
    return H


def _minor(H: sp.Matrix, k: int, factor: bool) -> sp.Expr:
    """``Delta_k``: the k-th leading principal minor of ``H`` (factored if ``factor``)."""
    d = H[:k, :k].det(method="berkowitz")
    return sp.factor(d) if factor else d


@reproducible
def hurwitz_determinants(poly: sp.Poly | Sequence, factor: bool = True) -> list[sp.Expr]:
    """Leading principal minors ``Delta_1 ... Delta_n`` of the Hurwitz matrix.

    Parameters
    ----------
    poly : sympy.Poly or sequence
        The polynomial or its coefficients.
    factor : bool
        Return the determinants factored (readable; the default). Otherwise
        they are returned as computed, unexpanded, which is much faster for
        large symbolic polynomials and fine for numerical evaluation.
    """
    H = hurwitz_matrix(poly)
    return [_minor(H, k, factor) for k in range(1, H.shape[0] + 1)]


@reproducible
def lienard_chipart(poly: sp.Poly | Sequence, factor: bool = True) -> dict[str, sp.Expr]:
    """Lienard-Chipart conditions: all returned expressions must be positive.

    Returns ``{"a_n": ..., "a_(n-2)": ..., "Delta_(n-1)": ..., "Delta_(n-3)": ...}``
    (factored if ``factor``). Requires ``a0 > 0``.
    """
    c = _coeffs(poly)
    n = len(c) - 1
    H = hurwitz_matrix(c)
    out: dict[str, sp.Expr] = {}
    for k in range(n, -1, -2):
        if k > 0:
            out[f"a_{k}"] = sp.factor(c[k]) if factor else c[k]
    # only the alternate minors the criterion needs: factoring the others (Delta_5 of
    # the yaw-and-lateral wheel among them) is most of the work and none of the answer
    for k in range(n - 1, 0, -2):
        out[f"Delta_{k}"] = _minor(H, k, factor)
    return out
