"""Structural damping (eqs. 4.15-4.20): closed form against the modal construction."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from shimmylib.models import trailing_wheel
from shimmylib.symbolic.damping import (
    StructureError,
    structural_damping_modal,
    structural_damping_symbolic,
)


def _closed_form(M, K, zeta):
    n = len(M)
    Ms = sp.Matrix(n, n, lambda i, j: sp.Symbol(f"m{i}{j}"))
    Ks = sp.Matrix(n, n, lambda i, j: sp.Symbol(f"k{i}{j}"))
    z = sp.Symbol("z")
    D = structural_damping_symbolic(Ms, Ks, z)
    sub = {z: zeta}
    sub.update({Ms[i, j]: M[i][j] for i in range(n) for j in range(n)})
    sub.update({Ks[i, j]: K[i][j] for i in range(n) for j in range(n)})
    return np.array(D.subs(sub).evalf(), dtype=float)


def test_closed_form_equals_modal_construction_on_random_structures():
    rng = np.random.default_rng(2)
    for n in (1, 2):
        for _ in range(5):
            A = rng.normal(size=(n, n))
            B = rng.normal(size=(n, n))
            M = A @ A.T + n * np.eye(n)
            K = 1e3 * (B @ B.T + 0.1 * np.eye(n))
            zeta = rng.uniform(0.01, 0.3)
            Dm = structural_damping_modal(M, K, zeta)
            Dc = _closed_form(M.tolist(), K.tolist(), zeta)
            assert np.allclose(Dm, Dc, rtol=1e-10)
            assert np.allclose(Dm, Dm.T)


def test_modal_damping_gives_every_mode_the_same_ratio():
    sys_ = trailing_wheel("m", lateral=True)
    s = sys_.structure()
    M, K, D = s["M_L"], s["K_L"], s["D_s"]
    n = len(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    lam = np.linalg.eigvals(A)
    ratios = -lam.real / np.abs(lam)
    assert np.allclose(ratios, sys_.params["zeta_s"], rtol=1e-9)


def test_damping_in_the_model_is_the_modal_one():
    """The yaw row of f responds to the yaw rate exactly as -D_s/I (tyre slip unchanged)."""
    sys_ = trailing_wheel("m", lateral=True)
    J0 = sys_.jac(sys_.equilibrium, dict(sys_.params, zeta_s=0.0))
    J1 = sys_.jac(sys_.equilibrium)
    s = sys_.structure()
    nq = 2
    dJ = J1[nq : 2 * nq, nq : 2 * nq] - J0[nq : 2 * nq, nq : 2 * nq]
    assert np.allclose(dJ, -np.linalg.solve(s["M_L"], s["D_s"]), rtol=1e-10)


def test_structure_without_stiffness_is_refused():
    with pytest.raises(StructureError, match="positive definite"):
        structural_damping_modal([[1.0]], [[0.0]], 0.02)
