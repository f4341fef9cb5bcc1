"""A primal-dual interior point for the stage-structured QP with absolute-value terms.

    min  sum_k 1/2 d_k' H_k d_k + h_k' d_k  +  sum_k sum_i |t_ki + G_ki d_k|
    s.t. dX_{k+1} = A_k dX_k + B_k dU_k + b_k          k = 0..N-1
         lo_k <= d_k <= hi_k                            (infinite where unbounded)
         dX_0[fixed0] = 0

with d_k = (dX_k, dU_k) of nz = nx + nu entries for k < N and d_N = dX_N. This is the subproblem
of `sqp.py`: the optimal-control problem linearized around a trajectory, with one L1 term per signed
energy term of a control period (60 per period here).

Why not a library: every absolute value needs a split pair p - m = t with p, m >= 0. Given to
IPOPT/MUMPS, those pairs are 180 of the 192 KKT rows of a period (0.45-0.57 s per factorization
of a 10 s episode); given to Fatrop or HPIPM through CasADi, they become dense controls of a
stage (nu = 122) and its Riccati recursion costs 2.8x IPOPT (docs/optimal.md, solver-speed study).
Here each pair and its row are eliminated analytically in the Newton system: the pair adds
G_ki' G_ki / (p/pi_p + m/pi_m) to its stage's Hessian block, and what remains is an LQ problem
with nx = 6 states and nu = 2 inputs per stage, solved by a Riccati recursion in O(N). The pairs
stay in the iteration (their complementarity is what the barrier drives to zero), so the answer
is the exact L1 problem's; only the linear algebra is condensed.

Mehrotra's predictor-corrector on (d, p, m) and the bound slacks, with the duals y of the term
rows in (-1, 1) (p's dual is 1 - y, m's is 1 + y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import stage_kernels

STEP_TO_BOUNDARY = 0.995
REGULARIZATION = 1e-10  # added to every Hessian diagonal: the accumulator states have no bounds of their own


class NotConvex(ArithmeticError):
    """The QP's Hessian is not positive definite on the null space of its dynamics (`sqp` then
    regularizes it)."""


@dataclass
class StageQP:
    """The QP's data; shapes with N stages, nx states, nu inputs, nt terms per stage."""

    H: np.ndarray  # (N+1, nz, nz); stage N uses the leading (nx, nx) block
    h: np.ndarray  # (N+1, nz)
    A: np.ndarray  # (N, nx, nx)
    B: np.ndarray  # (N, nx, nu)
    b: np.ndarray  # (N, nx)
    G: np.ndarray  # (N, nt, nz)
    t: np.ndarray  # (N, nt)
    lo: np.ndarray  # (N+1, nz), -inf where unbounded; stage N: the leading nx entries
    hi: np.ndarray  # (N+1, nz)
    fixed0: np.ndarray  # (nx,) bool: entries of dX_0 held at 0

    @property
    def nx(self) -> int:
        return self.A.shape[1]


@dataclass
class QPResult:
    d: np.ndarray  # (N+1, nz) step (stage N: the leading nx entries; the rest 0)
    y: np.ndarray  # (N, nt) duals of the term rows, in [-1, 1] (the sign of the term where it is not 0)
    lam: np.ndarray  # (N+1, nx) costates: lam[k] multiplies the dynamics ending at stage k (lam[0] = 0)
    zeta: np.ndarray  # (N+1, nz) bound duals, lower minus upper
    iterations: int
    converged: bool
    objective: float


@dataclass
class Barrier:
    """One interior-point iterate's pieces of the condensed Newton system (shared with `stage_ipm`):
    the split parts p, m and their duals, the bound slacks and duals, the term rows' Jacobian G,
    the KKT residuals, and the stages' dynamics Jacobians."""

    p: np.ndarray
    m: np.ndarray
    pi_p: np.ndarray
    pi_m: np.ndarray
    sl: np.ndarray
    su: np.ndarray
    zl: np.ndarray
    zu: np.ndarray
    has_lo: np.ndarray
    has_hi: np.ndarray
    free: np.ndarray  # entries that move (not fixed at the start, not stage N's inputs, not pinned)
    G: np.ndarray
    A: np.ndarray
    B: np.ndarray
    r_d: np.ndarray  # dual residual (N+1, nz)
    r_row: np.ndarray  # term rows t + G d - p + m
    r_dyn: np.ndarray  # dynamics
    r_p: np.ndarray  # stationarity in p: 1 - y - pi_p
    r_m: np.ndarray  # stationarity in m: 1 + y - pi_m

    def __post_init__(self) -> None:
        self.winv = 1.0 / (self.p / self.pi_p + self.m / self.pi_m)
        self.Gw = self.G * self.winv[:, :, None]

    def hessian(self, H: np.ndarray, extra_diag: float = 0.0, pinned: np.ndarray | float = 0.0) -> np.ndarray:
        """The condensed stage Hessians: H + G' W^-1 G + the bound barriers' diagonal (+ extra_diag, then
        + pinned); stage N's input block the identity (those entries do not exist)."""
        nx = self.A.shape[1]
        nz = H.shape[1]
        Ht = H.copy()
        Ht[:-1] += stage_kernels.gram(self.Gw, self.G)
        diag = np.where(self.has_lo, self.zl / self.sl, 0.0) + np.where(self.has_hi, self.zu / self.su, 0.0)
        Ht[:, np.arange(nz), np.arange(nz)] += (diag + extra_diag) + pinned
        Ht[-1, nx:, :] = 0.0
        Ht[-1, :, nx:] = 0.0
        Ht[-1, nx:, nx:] = np.eye(nz - nx)
        return Ht

    def step(self, factors: tuple, fixed0: np.ndarray, c_p: np.ndarray, c_m: np.ndarray, c_l: np.ndarray,
             c_u: np.ndarray) -> tuple[np.ndarray, ...]:
        """The Newton step for the complementarity targets c (p pi_p + pi_p dp + p dpi_p = c_p + p pi_p, ...),
        from the factored condensed system `factors` (`stage_kernels.factor`'s first five): (dd, dlam, dy, dp, dm,
        dpi_p, dpi_m, dzl, dzu)."""
        has_lo, has_hi, sl, su = self.has_lo, self.has_hi, self.sl, self.su
        nx = self.A.shape[1]
        a = (c_p - self.p * self.r_p) / self.pi_p - (c_m - self.m * self.r_m) / self.pi_m
        g = self.r_d.copy()
        g[:-1] += stage_kernels.transposed_times(self.Gw, self.r_row - a)
        g -= np.where(has_lo, c_l / sl, 0.0) - np.where(has_hi, c_u / su, 0.0)
        g[~self.free] = 0.0
        P, K, Rinv, Rm, P0inv = factors
        dd, dlam = stage_kernels.solve(P, K, Rinv, Rm, P0inv, self.A, self.B, self.r_dyn, g, nx, fixed0)
        dd[~self.free] = 0.0
        dy = self.winv * (stage_kernels.times(self.G, dd[:-1]) + self.r_row - a)
        dpi_p, dpi_m = self.r_p - dy, self.r_m + dy
        dp = (c_p - self.p * dpi_p) / self.pi_p
        dm = (c_m - self.m * dpi_m) / self.pi_m
        dzl = np.where(has_lo, (c_l - self.zl * dd) / sl, 0.0)
        dzu = np.where(has_hi, (c_u + self.zu * dd) / su, 0.0)
        return dd, dlam, dy, dp, dm, dpi_p, dpi_m, dzl, dzu


def _mask_last(arr: np.ndarray, nx: int, fill: float) -> np.ndarray:
    out = arr.copy()
    out[-1, nx:] = fill
    return out


def _step_to_boundary(v: np.ndarray, dv: np.ndarray) -> float:
    neg = dv < 0
    if not np.any(neg):
        return 1.0
    return float(min(1.0, STEP_TO_BOUNDARY * np.min(-v[neg] / dv[neg])))


def solve(qp: StageQP, tol: float = 1e-8, max_iter: int = 80, mu0: float = 1e-2, verbose: bool = False) -> QPResult:
    """Solve the QP by Mehrotra's predictor-corrector; `tol` on the scaled residuals and the mean
    complementarity."""
    nx = qp.nx
    n, nt, nz = qp.G.shape
    lo = _mask_last(qp.lo, nx, -np.inf)
    hi = _mask_last(qp.hi, nx, np.inf)
    lo[0, :nx][qp.fixed0] = -np.inf
    hi[0, :nx][qp.fixed0] = np.inf
    has_lo, has_hi = np.isfinite(lo), np.isfinite(hi)
    width = np.where(has_lo & has_hi, hi - lo, np.inf)
    # a strictly interior start for the bounds (the equalities may be violated: an infeasible start)
    margin = np.minimum(0.01 * width, 1e-2)
    d = np.clip(np.zeros_like(lo), np.where(has_lo, lo + margin, -np.inf), np.where(has_hi, hi - margin, np.inf))
    d[-1, nx:] = 0.0
    d[0, :nx][qp.fixed0] = 0.0
    row = qp.t + np.einsum("kti,ki->kt", qp.G, d[:-1])
    # each pair on the central path: p - m = row, p pi_p = m pi_m = mu0, pi_p + pi_m = 2, i.e.
    # y = (sqrt(mu0^2 + row^2) - mu0) / row, the root of row y^2 + 2 mu0 y - row = 0 in (-1, 1)
    safe = np.where(row == 0.0, 1.0, row)
    y = np.where(row == 0.0, 0.0, (np.sqrt(mu0 ** 2 + row ** 2) - mu0) / safe)
    # the duals of p and m are kept as variables of their own: as 1 -+ y they lose every digit near y = +-1
    pi_p = 1.0 - y
    pi_m = 1.0 + y
    p = mu0 / pi_p
    m = mu0 / pi_m
    sl = np.where(has_lo, d - lo, 1.0)
    su = np.where(has_hi, hi - d, 1.0)
    # duals that absorb the dual residual of this start: costates by the adjoint recursion (state rows),
    # then the bound duals for what is left (input rows); a start with all duals at mu0 / slack makes
    # the first steps of length 1e-3 (the residual is of order |G' y| ~ 1e3 on a period problem)
    grad = np.einsum("kij,kj->ki", qp.H, d)
    grad[:-1] += np.einsum("kti,kt->ki", qp.G, y)
    lam = stage_kernels.adjoint(grad, qp.A, nx)
    rest = grad.copy()
    rest[:-1, :nx] += np.einsum("kji,kj->ki", qp.A, lam[1:])
    rest[:-1, nx:] += np.einsum("kji,kj->ki", qp.B, lam[1:])
    rest[1:, :nx] -= lam[1:]
    zl = np.where(has_lo, np.maximum(rest, 0.0) + mu0 / sl, 0.0)
    zu = np.where(has_hi, np.maximum(-rest, 0.0) + mu0 / su, 0.0)
    n_comp = 2 * p.size + int(has_lo.sum()) + int(has_hi.sum())
    reg = np.zeros((n + 1, nz, nz))
    reg[:, np.arange(nz), np.arange(nz)] = REGULARIZATION
    H = qp.H + reg
    free_var = np.ones((n + 1, nz), dtype=bool)
    free_var[-1, nx:] = False
    free_var[0, :nx][qp.fixed0] = False
    converged = False
    it = 0
    res_tol = tol * (1.0 + max(np.abs(qp.t).max(initial=0.0), np.abs(qp.b).max(initial=0.0),
                               np.abs(qp.h).max(initial=0.0)))
    for it in range(1, max_iter + 1):
        # residuals
        r_d = np.einsum("kij,kj->ki", H, d) + qp.h
        r_d[:-1] += np.einsum("kti,kt->ki", qp.G, y)
        r_d[:-1, :nx] += np.einsum("kji,kj->ki", qp.A, lam[1:])
        r_d[:-1, nx:] += np.einsum("kji,kj->ki", qp.B, lam[1:])
        r_d[1:, :nx] -= lam[1:]
        r_d -= zl - zu
        r_d[~free_var] = 0.0
        r_row = qp.t + np.einsum("kti,ki->kt", qp.G, d[:-1]) - p + m
        r_dyn = (np.einsum("kij,kj->ki", qp.A, d[:-1, :nx]) + np.einsum("kij,kj->ki", qp.B, d[:-1, nx:])
                 + qp.b - d[1:, :nx])
        comp = float((p * pi_p).sum() + (m * pi_m).sum() + (sl * zl)[has_lo].sum() + (su * zu)[has_hi].sum())
        mu = comp / n_comp
        res = max(np.abs(r_d).max(), np.abs(r_row).max(), np.abs(r_dyn).max(),
                  np.abs(1.0 - y - pi_p).max(), np.abs(1.0 + y - pi_m).max())
        if verbose:
            print(f"{it:3d} res {res:.2e} mu {mu:.2e} (d {np.abs(r_d).max():.1e} row {np.abs(r_row).max():.1e} "
                  f"dyn {np.abs(r_dyn).max():.1e})")
        if res < res_tol and mu < tol:
            converged = True
            break
        kkt = Barrier(p=p, m=m, pi_p=pi_p, pi_m=pi_m, sl=sl, su=su, zl=zl, zu=zu, has_lo=has_lo, has_hi=has_hi,
                      free=free_var, G=qp.G, A=qp.A, B=qp.B, r_d=r_d, r_row=r_row, r_dyn=r_dyn,
                      r_p=1.0 - y - pi_p, r_m=1.0 + y - pi_m)
        Ht = kkt.hessian(H)
        if not np.all(np.isfinite(Ht)):
            raise NotConvex(f"non-finite Hessian at iteration {it} (the iterates diverged)")
        P, K, Rinv, Rm, P0inv, convex = stage_kernels.factor(Ht, qp.A, qp.B, nx, qp.fixed0)
        if not convex:
            raise NotConvex(f"the reduced Hessian is not positive definite (iteration {it})")

        def direction(c_p, c_m, c_l, c_u):
            return kkt.step((P, K, Rinv, Rm, P0inv), qp.fixed0, c_p, c_m, c_l, c_u)

        def steps(dd, dp, dm, dpi_p, dpi_m, dzl, dzu):
            alpha_p = min(_step_to_boundary(p, dp), _step_to_boundary(m, dm),
                          _step_to_boundary(sl[has_lo], dd[has_lo]), _step_to_boundary(su[has_hi], -dd[has_hi]))
            alpha_d = min(_step_to_boundary(pi_p, dpi_p), _step_to_boundary(pi_m, dpi_m),
                          _step_to_boundary(zl[has_lo], dzl[has_lo]), _step_to_boundary(zu[has_hi], dzu[has_hi]))
            return alpha_p, alpha_d

        # predictor (affine scaling)
        aff = direction(-p * pi_p, -m * pi_m, np.where(has_lo, -sl * zl, 0.0), np.where(has_hi, -su * zu, 0.0))
        dd, _, _, dp, dm, dpi_p, dpi_m, dzl, dzu = aff
        ap, ad = steps(dd, dp, dm, dpi_p, dpi_m, dzl, dzu)
        comp_aff = float(((p + ap * dp) * (pi_p + ad * dpi_p)).sum() + ((m + ap * dm) * (pi_m + ad * dpi_m)).sum()
                         + ((sl + ap * dd) * (zl + ad * dzl))[has_lo].sum()
                         + ((su - ap * dd) * (zu + ad * dzu))[has_hi].sum())
        sigma = min(1.0, (comp_aff / comp) ** 3)
        smu = sigma * mu
        # corrector
        c_p = smu - p * pi_p - dp * dpi_p
        c_m = smu - m * pi_m - dm * dpi_m
        c_l = np.where(has_lo, smu - sl * zl - dd * dzl, 0.0)
        c_u = np.where(has_hi, smu - su * zu + dd * dzu, 0.0)
        dd, dlam, dy, dp, dm, dpi_p, dpi_m, dzl, dzu = direction(c_p, c_m, c_l, c_u)
        ap, ad = steps(dd, dp, dm, dpi_p, dpi_m, dzl, dzu)
        ap = ad = min(ap, ad)  # one step: with H != 0 the dual residual is linear in both
        d = d + ap * dd
        p = p + ap * dp
        m = m + ap * dm
        sl = np.where(has_lo, d - lo, 1.0)
        su = np.where(has_hi, hi - d, 1.0)
        lam = lam + ad * dlam
        y = y + ad * dy
        pi_p = pi_p + ad * dpi_p
        pi_m = pi_m + ad * dpi_m
        zl = zl + ad * dzl
        zu = zu + ad * dzu
    row = qp.t + np.einsum("kti,ki->kt", qp.G, d[:-1])
    obj = float(0.5 * np.einsum("ki,kij,kj->", d, H, d) + (qp.h * d).sum() + np.abs(row).sum())
    return QPResult(d=d, y=y, lam=lam, zeta=zl - zu, iterations=it, converged=converged, objective=obj)
