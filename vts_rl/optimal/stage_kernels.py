"""The numba kernels of the condensed Newton system (`stage_qp`, `stage_ipm`): the Riccati recursion
of the LQ problem, its solve, the adjoint recursion and the per-stage products.

Why loops instead of `@` and `np.einsum`: the matrices are 6x6, 6x2 and 60x8 per stage. numba's `@`
calls BLAS once per product (7 calls per stage, each a few hundred nanoseconds of overhead for a
few dozen multiplications) and `einsum` runs a general strided loop; written out, the Riccati
factorization of a 10 s episode (1000 stages) took 1.2 ms instead of 7.6 ms, and the whole
interior-point iteration about 25 % less (benchmarks/bench_stage_kernels.py). The loops also sum in a
fixed order, so the result does not depend on which BLAS kernel a machine picks (no fastmath: no
reassociation, no fused multiply-add contraction).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def _cholesky_inverse(R, Ri):
    """Ri = R^-1 for a symmetric R through its Cholesky factor; False (Ri untouched) when R is not
    positive definite."""
    nu = R.shape[0]
    L = np.zeros((nu, nu))
    for j in range(nu):
        s = R[j, j]
        for c in range(j):
            s -= L[j, c] * L[j, c]
        if not s > 0.0:
            return False
        L[j, j] = np.sqrt(s)
        for i in range(j + 1, nu):
            s = R[i, j]
            for c in range(j):
                s -= L[i, c] * L[j, c]
            L[i, j] = s / L[j, j]
    # L^-1 by forward substitution, then Ri = L^-T L^-1
    Li = np.zeros((nu, nu))
    for col in range(nu):
        for i in range(col, nu):
            s = 1.0 if i == col else 0.0
            for c in range(col, i):
                s -= L[i, c] * Li[c, col]
            Li[i, col] = s / L[i, i]
    for i in range(nu):
        for j in range(nu):
            s = 0.0
            for c in range(max(i, j), nu):
                s += Li[c, i] * Li[c, j]
            Ri[i, j] = s
    return True


@numba.njit(cache=True)
def factor(Ht, A, B, nx, fixed0):
    """Riccati matrices of the LQ problem with stage Hessians Ht (N+1, nz, nz): P (N+1, nx, nx),
    K (N, nu, nx), R and its inverse (N, nu, nu), the inverse of the free block of P_0, and whether
    every R and that block are positive definite (the LQ problem has a unique minimizer)."""
    n = A.shape[0]
    nu = B.shape[2]
    P = np.zeros((n + 1, nx, nx))
    K = np.zeros((n, nu, nx))
    Rinv = np.zeros((n, nu, nu))
    Rm = np.zeros((n, nu, nu))
    PA = np.empty((nx, nx))
    PB = np.empty((nx, nu))
    R = np.empty((nu, nu))
    S = np.empty((nu, nx))
    for i in range(nx):
        for j in range(nx):
            P[n, i, j] = Ht[n, i, j]
    for k in range(n - 1, -1, -1):
        for i in range(nx):
            for j in range(nx):
                s = 0.0
                for c in range(nx):
                    s += P[k + 1, i, c] * A[k, c, j]
                PA[i, j] = s
            for j in range(nu):
                s = 0.0
                for c in range(nx):
                    s += P[k + 1, i, c] * B[k, c, j]
                PB[i, j] = s
        for i in range(nu):
            for j in range(nx):
                s = Ht[k, nx + i, j]
                for c in range(nx):
                    s += B[k, c, i] * PA[c, j]
                S[i, j] = s
            for j in range(nu):
                s = Ht[k, nx + i, nx + j]
                for c in range(nx):
                    s += B[k, c, i] * PB[c, j]
                R[i, j] = s
        for i in range(nu):
            for j in range(i + 1, nu):
                R[i, j] = R[j, i] = 0.5 * (R[i, j] + R[j, i])
        if not _cholesky_inverse(R, Rinv[k]):
            return P, K, Rinv, Rm, np.zeros((0, 0)), False
        Rm[k] = R
        for i in range(nu):
            for j in range(nx):
                s = 0.0
                for c in range(nu):
                    s -= Rinv[k, i, c] * S[c, j]
                K[k, i, j] = s
        # P_k = Q + S' K with Q = Ht_xx + A' P A, symmetrized
        for i in range(nx):
            for j in range(nx):
                s = Ht[k, i, j]
                for c in range(nx):
                    s += A[k, c, i] * PA[c, j]
                for c in range(nu):
                    s += S[c, i] * K[k, c, j]
                P[k, i, j] = s
        for i in range(nx):
            for j in range(i + 1, nx):
                P[k, i, j] = P[k, j, i] = 0.5 * (P[k, i, j] + P[k, j, i])
    free = np.where(~fixed0)[0]
    P0 = np.zeros((free.size, free.size))
    for a in range(free.size):
        for c in range(free.size):
            P0[a, c] = 0.5 * (P[0, free[a], free[c]] + P[0, free[c], free[a]])
    P0inv = np.zeros((free.size, free.size))
    if free.size > 0 and not _cholesky_inverse(P0, P0inv):
        return P, K, Rinv, Rm, P0, False
    return P, K, Rinv, Rm, P0inv, True


@numba.njit(cache=True)
def solve(P, K, Rinv, Rm, P0inv, A, B, beta, g, nx, fixed0):
    """The LQ step for the gradient g (N+1, nz) and dynamics offsets beta (N, nx):
    (d (N+1, nz), costates (N+1, nx)): the multipliers of the dynamics for this gradient."""
    n = A.shape[0]
    nz = g.shape[1]
    nu = nz - nx
    p = np.zeros((n + 1, nx))
    kap = np.zeros((n, nu))
    Pb = np.empty(nx)
    r = np.empty(nu)
    Rk = np.empty(nu)
    for i in range(nx):
        p[n, i] = g[n, i]
    for k in range(n - 1, -1, -1):
        for i in range(nx):
            s = p[k + 1, i]
            for c in range(nx):
                s += P[k + 1, i, c] * beta[k, c]
            Pb[i] = s
        for i in range(nu):
            s = g[k, nx + i]
            for c in range(nx):
                s += B[k, c, i] * Pb[c]
            r[i] = s
        for i in range(nu):
            s = 0.0
            for c in range(nu):
                s -= Rinv[k, i, c] * r[c]
            kap[k, i] = s
        # p_k = q + S' kappa with S' = -(K' R); written with K to avoid keeping S
        for i in range(nu):
            s = 0.0
            for c in range(nu):
                s += Rm[k, i, c] * kap[k, c]
            Rk[i] = s
        for i in range(nx):
            s = g[k, i]
            for c in range(nx):
                s += A[k, c, i] * Pb[c]
            for c in range(nu):
                s -= K[k, c, i] * Rk[c]
            p[k, i] = s
    d = np.zeros((n + 1, nz))
    free = np.where(~fixed0)[0]
    for a in range(free.size):
        s = 0.0
        for c in range(free.size):
            s -= P0inv[a, c] * p[0, free[c]]
        d[0, free[a]] = s
    lam = np.zeros((n + 1, nx))
    for k in range(n):
        for i in range(nu):
            s = kap[k, i]
            for c in range(nx):
                s += K[k, i, c] * d[k, c]
            d[k, nx + i] = s
        for i in range(nx):
            s = beta[k, i]
            for c in range(nx):
                s += A[k, i, c] * d[k, c]
            for c in range(nu):
                s += B[k, i, c] * d[k, nx + c]
            d[k + 1, i] = s
        for i in range(nx):
            s = p[k + 1, i]
            for c in range(nx):
                s += P[k + 1, i, c] * d[k + 1, c]
            lam[k + 1, i] = s
    return d, lam


@numba.njit(cache=True)
def adjoint(grad, A, nx):
    """Costates that zero the state rows of the dual residual: lam_N = grad_N, lam_k = grad_k + A_k' lam_k+1."""
    n = A.shape[0]
    lam = np.zeros((n + 1, nx))
    for i in range(nx):
        lam[n, i] = grad[n, i]
    for k in range(n - 1, 0, -1):
        for i in range(nx):
            s = grad[k, i]
            for c in range(nx):
                s += A[k, c, i] * lam[k + 1, c]
            lam[k, i] = s
    return lam


@numba.njit(cache=True)
def gram(W, G):
    """(N, nz, nz): W_k' G_k per stage, for W and G of shape (N, nt, nz) (einsum "kti,ktj->kij")."""
    n, nt, nz = G.shape
    out = np.zeros((n, nz, nz))
    for k in range(n):
        for t in range(nt):
            for i in range(nz):
                w = W[k, t, i]
                for j in range(nz):
                    out[k, i, j] += w * G[k, t, j]
    return out


@numba.njit(cache=True)
def times(M, v):
    """(N, rows): M_k v_k per stage, for M (N, rows, cols) and v (N, cols) (einsum "kij,kj->ki")."""
    n, rows, cols = M.shape
    out = np.empty((n, rows))
    for k in range(n):
        for i in range(rows):
            s = 0.0
            for j in range(cols):
                s += M[k, i, j] * v[k, j]
            out[k, i] = s
    return out


@numba.njit(cache=True)
def transposed_times(M, v):
    """(N, cols): M_k' v_k per stage, for M (N, rows, cols) and v (N, rows) (einsum "kji,kj->ki")."""
    n, rows, cols = M.shape
    out = np.zeros((n, cols))
    for k in range(n):
        for j in range(rows):
            vj = v[k, j]
            for i in range(cols):
                out[k, i] += M[k, j, i] * vj
    return out
