"""Orthogonal collocation of periodic orbits on Gauss-Legendre points.

The orbit u(tau), tau in [0, 1], is a continuous piecewise polynomial of degree m
(``ncol``) on a mesh of N (``ntst``) intervals, represented by its values at m+1
equally spaced nodes per interval (N*m+1 nodes, the last equal to the first by
periodicity).  Everything here is vectorised over intervals.
"""

from __future__ import annotations

import numpy as np


class Collocation:
    """Fixed discretisation data for N intervals, degree m, n states."""

    def __init__(self, n: int, ntst: int, ncol: int) -> None:
        if ntst < 2 or not 1 <= ncol <= 7:
            raise ValueError("need ntst >= 2 and 1 <= ncol <= 7")
        self.n, self.N, self.m = n, ntst, ncol
        m = ncol
        self.z = np.linspace(0.0, 1.0, m + 1)
        c, w = np.polynomial.legendre.leggauss(m)
        self.c, self.w = 0.5 * (c + 1.0), 0.5 * w
        V = np.vander(self.z, m + 1, increasing=True)
        self.coef = np.linalg.inv(V)  # polynomial coefficients = coef @ nodal values
        self.Lc = self.basis(self.c)
        self.Dc = self.basis(self.c, 1)
        powers = np.arange(m + 1)
        self.wnode = self.coef.T @ (1.0 / (powers + 1.0))  # int_0^1 L_k
        self.nnodes = ntst * m + 1
        self.nu = self.nnodes * n
        self.idx = np.arange(ntst)[:, None] * m + np.arange(m + 1)[None, :]  # (N, m+1)
        # Sparsity pattern of the collocation blocks, (N, m, n, m+1, n).
        j = np.arange(ntst)[:, None, None, None, None]
        i = np.arange(m)[None, :, None, None, None]
        a = np.arange(n)[None, None, :, None, None]
        k = np.arange(m + 1)[None, None, None, :, None]
        b = np.arange(n)[None, None, None, None, :]
        shape = (ntst, m, n, m + 1, n)
        self.blk_rows = np.broadcast_to((j * m + i) * n + a, shape).ravel()
        self.blk_cols = np.broadcast_to((j * m + k) * n + b, shape).ravel()
        self.ncoll = ntst * m * n
        self.node_cols = (self.idx[:, :, None] * n + np.arange(n)[None, None, :]).ravel()

    def basis(self, zq: np.ndarray, deriv: int = 0) -> np.ndarray:
        """Lagrange basis (or its derivative) at local points: (len(zq), m+1)."""
        zq = np.asarray(zq, dtype=float)
        m = self.m
        P = np.zeros((zq.size, m + 1))
        for p in range(deriv, m + 1):
            fac = 1.0
            for r in range(deriv):
                fac *= p - r
            P[:, p] = fac * zq ** (p - deriv)
        return P @ self.coef

    def node_weights(self, tau: np.ndarray) -> np.ndarray:
        """Quadrature weights of the nodes for int_0^1 (.) dtau."""
        h = np.diff(tau)
        w = np.zeros(self.nnodes)
        np.add.at(w, self.idx.ravel(), (h[:, None] * self.wnode[None, :]).ravel())
        return w

    def at_collocation(self, U: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """u and du/dtau at the collocation points, each (N, m, n)."""
        Uj = U[self.idx]
        h = np.diff(tau)
        u = np.einsum("ik,jkn->jin", self.Lc, Uj)
        du = np.einsum("ik,jkn->jin", self.Dc, Uj) / h[:, None, None]
        return u, du

    def evaluate(self, U: np.ndarray, tau: np.ndarray, pts: np.ndarray) -> np.ndarray:
        """The piecewise polynomial at arbitrary tau (taken modulo 1): (len(pts), n)."""
        pts = np.mod(np.asarray(pts, dtype=float), 1.0)
        j = np.clip(np.searchsorted(tau, pts, side="right") - 1, 0, self.N - 1)
        h = np.diff(tau)
        zl = (pts - tau[j]) / h[j]
        B = self.basis(zl)
        return np.einsum("pk,pkn->pn", B, U[self.idx[j]])

    def nodes_tau(self, tau: np.ndarray) -> np.ndarray:
        """tau of every node."""
        h = np.diff(tau)
        t = (tau[:-1, None] + h[:, None] * self.z[None, :-1]).ravel()
        return np.append(t, 1.0)

    def extrema(self, U: np.ndarray, tau: np.ndarray, q: int = 8) -> tuple[np.ndarray, ...]:
        """Max and min of each state over the orbit, from the polynomials.

        Sampled on q+1 points per interval, then Newton on p'(z) = 0 in the best
        interval and both neighbours (max and min together, vectorised).
        """
        N, n = self.N, self.n
        zq = np.linspace(0.0, 1.0, q + 1)
        Uj = U[self.idx]
        vals = np.matmul(self.basis(zq), Uj).reshape(N * (q + 1), n)
        coefs = np.matmul(self.coef, Uj)  # (N, m+1, n) monomial coefficients
        ar = np.arange(n)
        fmax, fmin = np.argmax(vals, axis=0), np.argmin(vals, axis=0)
        flat = np.concatenate([fmax, fmin])
        jj, qq = flat // (q + 1), flat % (q + 1)
        sign = np.repeat([1.0, -1.0], n)
        jc = np.concatenate([(jj - 1) % N, jj, (jj + 1) % N])
        z = np.concatenate([np.ones(2 * n), zq[qq], np.zeros(2 * n)])
        sg = np.tile(sign, 3)
        cf = coefs[jc, :, np.tile(ar, 6)]  # (6n, m+1)
        for _ in range(4):
            _, d1, d2 = _horner(cf, z)
            with np.errstate(all="ignore"):
                step = np.where(sg * d2 < 0, d1 / d2, 0.0)
            z = np.clip(z - step, 0.0, 1.0)
        best = (sg * _horner(cf, z)[0]).reshape(3, 2 * n)
        sampled = sign * vals[flat, np.tile(ar, 2)]
        top = sign * np.max(np.vstack([best, sampled[None]]), axis=0)
        return top[:n], top[n:]

    def adapt_mesh(self, U: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """A new mesh equidistributing |u^(m+1)|^(1/(m+1)) (as AUTO does)."""
        N, m = self.N, self.m
        h = np.diff(tau)
        Uj = U[self.idx]
        # The m-th derivative is constant on each interval.
        dm = np.einsum("k,jkn->jn", self.basis(np.array([0.5]), m)[0], Uj) / h[:, None] ** m
        nxt = np.roll(dm, -1, axis=0)
        hn = np.roll(h, -1)
        d1 = 2.0 * np.abs(nxt - dm) / (h + hn)[:, None]  # between interval j and j+1
        est = 0.5 * (d1 + np.roll(d1, 1, axis=0))
        mon = np.max(est, axis=1) ** (1.0 / (m + 1))
        mon = np.maximum(mon, 1e-3 * np.max(mon) + 1e-300)  # bound the mesh ratio
        cum = np.concatenate([[0.0], np.cumsum(mon * h)])
        new = np.interp(np.linspace(0.0, cum[-1], N + 1), cum, tau)
        new[0], new[-1] = 0.0, 1.0
        return new


def _horner(cf: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Value, first and second derivative of polynomials (rows of cf, ascending) at z."""
    p = cf[:, -1].copy()
    dp = np.zeros_like(p)
    ddp = np.zeros_like(p)
    for k in range(cf.shape[1] - 2, -1, -1):
        ddp = ddp * z + dp
        dp = dp * z + p
        p = p * z + cf[:, k]
    return p, dp, 2.0 * ddp


class Orbit:
    """A computed periodic orbit: mesh, nodal values and period."""

    def __init__(self, col: Collocation, tau: np.ndarray, U: np.ndarray, T: float) -> None:
        self.col, self.tau, self.U, self.T = col, np.array(tau), np.array(U), float(T)

    def sample(self, n_per_interval: int = 8) -> tuple[np.ndarray, np.ndarray]:
        pts = np.linspace(0.0, 1.0, self.col.N * n_per_interval + 1)
        X = self.col.evaluate(self.U, self.tau, pts)
        X[-1] = X[0]
        return pts * self.T, X

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """States at times t (periodic)."""
        return self.col.evaluate(self.U, self.tau, np.asarray(t) / self.T)
