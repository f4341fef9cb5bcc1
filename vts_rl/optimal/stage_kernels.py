"""The numba kernels of the condensed Newton system (`stage_qp`, `stage_ipm`): the Riccati recursion
of the LQ problem, its solve, the adjoint recursion and the per-stage products.

Why loops instead of `@` and `np.einsum`: the matrices are 6x6, 6x2 and 60x8 per stage. numba's `@`
calls BLAS once per product (7 calls per stage, each with more overhead than its few dozen
multiplications) and `einsum` runs a general strided loop. Written out, on a 10 s episode's shapes
(1000 stages) the factorization ran 4.6x faster than the `@` form, its solve 6.0x and the Gram products
G' W G 8.1x faster than `einsum` (`python benchmarks/bench_stage_kernels.py --busy`, quiet, one thread;
`benchmarks/results/bench_stage_kernels.json`). The loops also sum in a fixed order, so the result does
not depend on which BLAS kernel a machine picks (no fastmath: no reassociation, no fused multiply-add).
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
def _mul(a, b, out):
    """out = a b."""
    for i in range(a.shape[0]):
        for j in range(b.shape[1]):
            s = 0.0
            for c in range(a.shape[1]):
                s += a[i, c] * b[c, j]
            out[i, j] = s


@numba.njit(cache=True)
def _add_tmul(base, a, b, out, sign):
    """out = base + sign a' b (sign +-1), summed in the order written."""
    for i in range(a.shape[1]):
        for j in range(b.shape[1]):
            s = base[i, j]
            for c in range(a.shape[0]):
                s += sign * (a[c, i] * b[c, j])
            out[i, j] = s


@numba.njit(cache=True)
def _add_mv(base, a, v, out):
    """out = base + a v."""
    for i in range(a.shape[0]):
        s = base[i]
        for c in range(a.shape[1]):
            s += a[i, c] * v[c]
        out[i] = s


@numba.njit(cache=True)
def _add_tmv(base, a, v, out, sign):
    """out = base + sign a' v (sign +-1)."""
    for i in range(a.shape[1]):
        s = base[i]
        for c in range(a.shape[0]):
            s += sign * (a[c, i] * v[c])
        out[i] = s


@numba.njit(cache=True)
def _symmetrize(a):
    for i in range(a.shape[0]):
        for j in range(i + 1, a.shape[0]):
            a[i, j] = a[j, i] = 0.5 * (a[i, j] + a[j, i])


@numba.njit(cache=True)
def factor(Ht: np.ndarray, A: np.ndarray, B: np.ndarray, nx: int, fixed0: np.ndarray) -> tuple:
    """Riccati matrices of the LQ problem with stage Hessians Ht (N+1, nz, nz): P (N+1, nx, nx),
    K (N, nu, nx), R and its inverse (N, nu, nu), the inverse of the free block of P_0, and whether
    every R and that block are positive definite (the LQ problem has a unique minimizer)."""
    n = A.shape[0]
    nu = B.shape[2]
    P = np.zeros((n + 1, nx, nx))
    K = np.zeros((n, nu, nx))
    Rinv = np.zeros((n, nu, nu))
    Rm = np.zeros((n, nu, nu))
    PA, PB, Q = np.empty((nx, nx)), np.empty((nx, nu)), np.empty((nx, nx))
    R, S = np.empty((nu, nu)), np.empty((nu, nx))
    zero = np.zeros((nu, nx))
    P[n] = Ht[n, :nx, :nx]
    for k in range(n - 1, -1, -1):
        _mul(P[k + 1], A[k], PA)
        _mul(P[k + 1], B[k], PB)
        _add_tmul(Ht[k, nx:, :nx], B[k], PA, S, 1.0)  # S = Ht_ux + B' P A
        _add_tmul(Ht[k, nx:, nx:], B[k], PB, R, 1.0)  # R = Ht_uu + B' P B
        _symmetrize(R)
        if not _cholesky_inverse(R, Rinv[k]):
            return P, K, Rinv, Rm, np.zeros((0, 0)), False
        Rm[k] = R
        _add_tmul(zero, Rinv[k], S, K[k], -1.0)  # K = -R^-1 S (R^-1 is symmetric)
        _add_tmul(Ht[k, :nx, :nx], A[k], PA, Q, 1.0)  # Q = Ht_xx + A' P A
        _add_tmul(Q, S, K[k], P[k], 1.0)  # P_k = Q + S' K, symmetrized
        _symmetrize(P[k])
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
def solve(P: np.ndarray, K: np.ndarray, Rinv: np.ndarray, Rm: np.ndarray, P0inv: np.ndarray, A: np.ndarray,
          B: np.ndarray, beta: np.ndarray, g: np.ndarray, nx: int, fixed0: np.ndarray) -> tuple:
    """The LQ step for the gradient g (N+1, nz) and dynamics offsets beta (N, nx):
    (d (N+1, nz), costates (N+1, nx)): the multipliers of the dynamics for this gradient."""
    n = A.shape[0]
    nz = g.shape[1]
    nu = nz - nx
    p = np.zeros((n + 1, nx))
    kap = np.zeros((n, nu))
    Pb, q, xn = np.empty(nx), np.empty(nx), np.empty(nx)
    r, Rk, zero = np.empty(nu), np.empty(nu), np.zeros(nu)
    p[n] = g[n, :nx]
    for k in range(n - 1, -1, -1):
        _add_mv(p[k + 1], P[k + 1], beta[k], Pb)  # P_k+1 beta_k + p_k+1
        _add_tmv(g[k, nx:], B[k], Pb, r, 1.0)
        _add_tmv(zero, Rinv[k], r, kap[k], -1.0)  # kappa = -R^-1 r (R^-1 is symmetric)
        # p_k = q + S' kappa with S' = -(K' R); written with K to avoid keeping S
        _add_tmv(zero, Rm[k], kap[k], Rk, 1.0)
        _add_tmv(g[k, :nx], A[k], Pb, q, 1.0)
        _add_tmv(q, K[k], Rk, p[k], -1.0)
    d = np.zeros((n + 1, nz))
    free = np.where(~fixed0)[0]
    for a in range(free.size):
        s = 0.0
        for c in range(free.size):
            s -= P0inv[a, c] * p[0, free[c]]
        d[0, free[a]] = s
    lam = np.zeros((n + 1, nx))
    for k in range(n):
        _add_mv(kap[k], K[k], d[k, :nx], d[k, nx:])  # u = K x + kappa
        _add_mv(beta[k], A[k], d[k, :nx], xn)
        _add_mv(xn, B[k], d[k, nx:], d[k + 1, :nx])  # x_k+1 = A x + B u + beta
        _add_mv(p[k + 1], P[k + 1], d[k + 1, :nx], lam[k + 1])
    return d, lam


@numba.njit(cache=True)
def adjoint(grad: np.ndarray, A: np.ndarray, nx: int) -> np.ndarray:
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
def gram(W: np.ndarray, G: np.ndarray) -> np.ndarray:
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
def times(M: np.ndarray, v: np.ndarray) -> np.ndarray:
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
def transposed_times(M: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(N, cols): M_k' v_k per stage, for M (N, rows, cols) and v (N, rows) (einsum "kji,kj->ki")."""
    n, rows, cols = M.shape
    out = np.zeros((n, cols))
    for k in range(n):
        for j in range(rows):
            vj = v[k, j]
            for i in range(cols):
                out[k, i] += M[k, j, i] * vj
    return out
