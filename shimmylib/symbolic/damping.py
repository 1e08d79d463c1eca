"""Structural (modal) damping of eqs. 4.15-4.20 (Ran 2016, Sec. 4.2.2).

The linearised, undamped structure ``M_L q'' + K_L q = 0`` has modes ``Phi``
with modal masses ``m_i`` and stiffnesses ``k_i`` (eq. 4.17). Giving every
mode the damping ratio ``zeta_s`` (eq. 4.18) and transforming back (eq. 4.19)
gives ``D_s = Phi^-T diag(2 zeta_s sqrt(m_i k_i)) Phi^-1``.

The result does not depend on how the eigenvectors are scaled, and it equals
the matrix function ``D_s = 2 zeta_s M_L (M_L^-1 K_L)^(1/2)``. For one and two
degrees of freedom the square root has a closed form (Cayley-Hamilton):
with ``B = M_L^-1 K_L``, ``s = sqrt(det B)`` and ``t = sqrt(tr B + 2 s)``,
``sqrt(B) = (B + s I)/t``, hence

    D_s = 2 zeta_s (K_L + s M_L) / t.

:func:`structural_damping_symbolic` returns that expression, so the models
differentiate D_s with respect to every parameter exactly;
:func:`structural_damping_modal` is the eigenvector construction, used to
check it and shown in the book.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import sympy as sp

__all__ = [
    "StructureError",
    "check_structure",
    "structural_damping_modal",
    "structural_damping_symbolic",
]


class StructureError(ValueError):
    """The linearised structure is singular or not physical (D_s undefined)."""


def structural_damping_symbolic(M: sp.Matrix, K: sp.Matrix, zeta: sp.Expr) -> sp.Matrix:
    """Closed-form D_s for a structure of one or two degrees of freedom.

    Parameters
    ----------
    M, K : sympy.Matrix
        Symmetric positive definite mass and stiffness matrices (1x1 or 2x2).
    zeta : sympy expression
        Modal damping ratio zeta_s.

    Returns
    -------
    sympy.Matrix
        ``D_s``, equal to eqs. 4.17-4.19.
    """
    import sympy as sp  # here, not above: the models import this module for StructureError

    n = M.rows
    if n == 1:
        return sp.Matrix([[2 * zeta * sp.sqrt(M[0, 0] * K[0, 0])]])
    if n != 2:
        raise ValueError("the closed form covers one or two degrees of freedom")
    detB = K.det() / M.det()
    trB = (M.inv() * K).trace()
    s = sp.sqrt(detB)
    t = sp.sqrt(trB + 2 * s)
    return (2 * zeta / t) * (K + s * M)


def check_structure(M: np.ndarray, K: np.ndarray, what: str = "structure") -> None:
    """Raise :class:`StructureError` unless M and K are symmetric positive definite."""
    for name, A in (("mass", M), ("stiffness", K)):
        A = np.atleast_2d(np.asarray(A, dtype=float))
        if not np.all(np.isfinite(A)):
            raise StructureError(f"the {name} matrix of the {what} is not finite: {A.tolist()}")
        ev = np.linalg.eigvalsh(0.5 * (A + A.T))
        if not ev.min() > 0:
            raise StructureError(
                f"the {name} matrix of the linearised {what} is not positive definite "
                f"(eigenvalues {ev.tolist()}): modal damping (eqs. 4.16-4.19) needs a "
                f"positive definite {name} matrix"
            )


def structural_damping_modal(M: np.ndarray, K: np.ndarray, zeta: float) -> np.ndarray:
    """D_s by the modal construction of eqs. 4.16-4.19, numerically.

    Parameters
    ----------
    M, K : array_like (n, n)
        Mass and stiffness matrices of the linearised undamped structure.
    zeta : float
        Damping ratio given to every mode.

    Returns
    -------
    ndarray (n, n)
        ``Phi^-T diag(2 zeta sqrt(m_i k_i)) Phi^-1``.
    """
    import scipy.linalg  # here, not above: building a model does not call this

    M = np.atleast_2d(np.asarray(M, dtype=float))
    K = np.atleast_2d(np.asarray(K, dtype=float))
    check_structure(M, K)
    _, Phi = scipy.linalg.eigh(K, M)  # K phi = w^2 M phi, columns of Phi
    m = np.diag(Phi.T @ M @ Phi)
    k = np.diag(Phi.T @ K @ Phi)
    DL = np.diag(2.0 * zeta * np.sqrt(m * k))
    Pinv = np.linalg.inv(Phi)
    return Pinv.T @ DL @ Pinv
