"""A primal-dual interior point on the episode problem itself, with `stage_qp`'s condensed Newton steps.

The problem is `transcription.PeriodNLP`'s in stage layout (`sqp.StageProblem`): per period the
state X = (q_o, dq_o, q_i, dq_i, x, e), inputs U = (tau, dx), the env's period map F, 60 signed
energy terms T whose absolute values are split exactly (T = p - m, p, m >= 0, objective
sum(p + m)), the RMS bound as the accumulator bound e_N <= 1. Each iteration is IPOPT's: one Newton
step on the barrier problem's KKT conditions at the current point (exact Hessian of the
Lagrangian, + delta I where the condensed system is not positive definite), a fraction-to-boundary
rule, a backtracking line search on the L1 merit of the barrier problem, and Fiacco-McCormick
decrease of the barrier parameter. Only the linear algebra differs: the split pairs and their
rows are eliminated per stage and the rest solved by a Riccati recursion (`stage_qp`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from vts_rl.optimal import stage_qp
from vts_rl.optimal.stage_problem import NX, NZ, Z_SCALE, StageProblem, evaluate, blocks as _blocks, mapped as _mapped, stage_inputs as _stage_inputs
from vts_rl.optimal.transcription import TERM_SCALE_J

KAPPA_EPS = 10.0  # the barrier problem is solved to kappa * mu before mu decreases
MU_INIT = 0.1
DELTA_MIN = 1e-8


@dataclass
class IPMResult:
    z: np.ndarray  # (N+1, NZ) physical units
    energy_j: float
    defect: float
    iterations: int
    converged: bool
    status: str
    time_s: float
    history: list


def _log_sum(v: np.ndarray) -> float:
    return float(np.log(v).sum())


def solve(prob: StageProblem, z0: np.ndarray, tol: float = 1e-8, max_iter: int = 600,
          verbose: bool = False) -> IPMResult:
    """Interior point from the trajectory z0 (N+1, NZ) [physical units]."""
    t_start = time.perf_counter()
    n = prob.n
    lo = prob.lo / Z_SCALE
    hi = prob.hi / Z_SCALE
    lo[-1, NX:], hi[-1, NX:] = -np.inf, np.inf
    lo[:, 5], hi[:, 5] = -np.inf, np.inf
    if prob.rms_bound_rad is not None:
        hi[-1, 5] = 1.0
    fixed0 = np.asarray(prob.fixed0, dtype=bool).copy()
    fixed0[5] = True
    free = np.ones((n + 1, NZ), dtype=bool)
    free[-1, NX:] = False
    free[0, :NX][fixed0] = False
    lo_f = np.where(free, lo, -np.inf)
    hi_f = np.where(free, hi, np.inf)
    has_lo, has_hi = np.isfinite(lo_f), np.isfinite(hi_f)
    zs = np.asarray(z0, dtype=float) / Z_SCALE
    zs[-1, NX:] = 0.0
    zs[0, 5] = 0.0
    # strictly inside every bound (the defects this makes are closed by the Newton steps)
    width = np.where(has_lo & has_hi, hi_f - lo_f, np.inf)
    margin = np.minimum(1e-2 * width, 1e-2)
    zs = np.where(free, np.clip(zs, np.where(has_lo, lo_f + margin, -np.inf), np.where(has_hi, hi_f - margin, np.inf)),
                  zs)
    _, derivs = _mapped(prob.n_sub, prob.dt_sub_s, n)
    mu = MU_INIT
    f, t = evaluate(prob, zs)
    nt = t.shape[1]
    # IPOPT's start: parts pushed off zero (bound_push), bound duals 1, equality duals 0 (its least-squares
    # estimate with bound duals 1 gives y = 0 for the term rows). Starting the term duals at their central
    # values (+-1 for every large term) made the Hessian strongly indefinite from the first iteration.
    push = 1e-2
    p = np.maximum(t, 0.0) + push
    m = np.maximum(-t, 0.0) + push
    y = np.zeros((n, nt))
    pi_p, pi_m = np.ones((n, nt)), np.ones((n, nt))
    sl = np.where(has_lo, zs - lo_f, 1.0)
    su = np.where(has_hi, hi_f - zs, 1.0)
    zl = np.where(has_lo, 1.0, 0.0)
    zu = np.where(has_hi, 1.0, 0.0)
    lam = np.zeros((n + 1, NX))
    rho = 1.0
    delta_last = 0.0
    history: list = []
    status, converged = "max_iter", False
    it = 0
    for it in range(1, max_iter + 1):
        out = derivs(*_stage_inputs(prob, zs), lam[1:].T, y.T)
        f, t = np.array(out[0]).T, np.array(out[1]).T
        jf = _blocks(out[2], n, NX, NZ)
        G = _blocks(out[3], n, nt, NZ)
        hl = _blocks(out[4], n, NZ, NZ)
        A, B = jf[:, :, :NX], jf[:, :, NX:]
        r_d = np.zeros((n + 1, NZ))
        r_d[:-1] += np.einsum("kti,kt->ki", G, y)
        r_d[:-1, :NX] += np.einsum("kji,kj->ki", A, lam[1:])
        r_d[:-1, NX:] += np.einsum("kji,kj->ki", B, lam[1:])
        r_d[1:, :NX] -= lam[1:]
        r_d -= zl - zu
        r_d[~free] = 0.0
        r_row = t - p + m
        r_dyn = f - zs[1:, :NX]
        r_p, r_m = 1.0 - y - pi_p, 1.0 + y - pi_m
        feas = max(np.abs(r_row).max(), np.abs(r_dyn).max())
        dual = max(np.abs(r_d).max(), np.abs(r_p).max(), np.abs(r_m).max())

        def comp_err(target: float) -> float:
            return max(np.abs(p * pi_p - target).max(), np.abs(m * pi_m - target).max(),
                       np.abs((sl * zl - target)[has_lo]).max(initial=0.0),
                       np.abs((su * zu - target)[has_hi]).max(initial=0.0))

        err0 = max(feas, dual, comp_err(0.0))
        if verbose:
            print(f"ipm {it:3d} energy {np.abs(t).sum() * TERM_SCALE_J:.8f} J feas {feas:.1e} dual {dual:.1e} "
                  f"mu {mu:.1e} delta {delta_last:.1e}")
        if err0 <= tol:
            converged, status = True, "converged"
            break
        while max(feas, dual, comp_err(mu)) <= KAPPA_EPS * mu and mu > tol / 10.0:
            mu = max(tol / 10.0, min(0.2 * mu, mu ** 1.5))
        # Newton step on the barrier KKT conditions (targets mu), condensed as in stage_qp
        c_p, c_m = mu - p * pi_p, mu - m * pi_m
        c_l = np.where(has_lo, mu - sl * zl, 0.0)
        c_u = np.where(has_hi, mu - su * zu, 0.0)
        W = p / pi_p + m / pi_m
        winv = 1.0 / W
        Gw = G * winv[:, :, None]
        a = (c_p - p * r_p) / pi_p - (c_m - m * r_m) / pi_m
        g = r_d.copy()
        g[:-1] += np.einsum("kti,kt->ki", Gw, r_row - a)
        g -= np.where(has_lo, c_l / sl, 0.0) - np.where(has_hi, c_u / su, 0.0)
        g[~free] = 0.0
        base = np.zeros((n + 1, NZ, NZ))
        base[:-1] = hl + np.einsum("kti,ktj->kij", Gw, G)
        base[:, np.arange(NZ), np.arange(NZ)] += (np.where(has_lo, zl / sl, 0.0) + np.where(has_hi, zu / su, 0.0)
                                                  + stage_qp.REGULARIZATION)
        base[-1, NX:, :] = 0.0
        base[-1, :, NX:] = 0.0
        base[-1, NX:, NX:] = np.eye(NZ - NX)
        delta = 0.0 if delta_last == 0.0 else max(DELTA_MIN, delta_last / 3.0)
        while True:
            Ht = base + delta * np.eye(NZ)[None] if delta > 0.0 else base
            P, K, Rinv, Rm, P0inv, convex = stage_qp._factor(Ht, A, B, NX, fixed0)
            if convex:
                break
            delta = 1e-4 if delta == 0.0 else 8.0 * delta
        delta_last = delta
        dd, dlam = stage_qp._solve(P, K, Rinv, Rm, P0inv, A, B, r_dyn, g, NX, fixed0)
        dd[~free] = 0.0
        dy = winv * (np.einsum("kti,ki->kt", G, dd[:-1]) + r_row - a)
        dpi_p, dpi_m = r_p - dy, r_m + dy
        dp = (c_p - p * dpi_p) / pi_p
        dm = (c_m - m * dpi_m) / pi_m
        dzl = np.where(has_lo, (c_l - zl * dd) / sl, 0.0)
        dzu = np.where(has_hi, (c_u + zu * dd) / su, 0.0)
        if verbose:
            lin_row = r_row + np.einsum("kti,ki->kt", G, dd[:-1]) - dp + dm
            lin_dyn = (r_dyn + np.einsum("kij,kj->ki", A, dd[:-1, :NX]) + np.einsum("kij,kj->ki", B, dd[:-1, NX:])
                       - dd[1:, :NX])
            Hd = np.einsum("kij,kj->ki", np.where(np.isfinite(Ht), Ht, 0.0), dd) * 0
            lin_d = r_d.copy()
            lin_d[:-1] += np.einsum("kij,kj->ki", hl + delta * np.eye(NZ)[None], dd[:-1]) + np.einsum("kti,kt->ki", G, dy)
            lin_d[:-1, :NX] += np.einsum("kji,kj->ki", A, dlam[1:])
            lin_d[:-1, NX:] += np.einsum("kji,kj->ki", B, dlam[1:])
            lin_d[1:, :NX] -= dlam[1:]
            lin_d -= dzl - dzu
            lin_d[~free] = 0.0
            lin_p = r_p - dy - dpi_p
            lin_cp = p * pi_p + pi_p * dp + p * dpi_p - mu
            lin_cl = np.where(has_lo, sl * zl + zl * dd + sl * dzl - mu, 0.0)
            print("   newton residuals", np.abs(lin_row).max(), np.abs(lin_dyn).max(), np.abs(lin_d).max(),
                  np.abs(lin_p).max(), np.abs(lin_cp).max(), np.abs(lin_cl).max())
        tau = max(0.99, 1.0 - mu)

        def to_boundary(v, dv):
            neg = dv < 0
            return 1.0 if not np.any(neg) else float(min(1.0, tau * np.min(-v[neg] / dv[neg])))

        alpha_max = min(to_boundary(p, dp), to_boundary(m, dm), to_boundary(sl[has_lo], dd[has_lo]),
                        to_boundary(su[has_hi], -dd[has_hi]))
        alpha_dual = min(to_boundary(pi_p, dpi_p), to_boundary(pi_m, dpi_m), to_boundary(zl[has_lo], dzl[has_lo]),
                         to_boundary(zu[has_hi], dzu[has_hi]))
        # L1 merit of the barrier problem; its slope along the Newton step
        violation = float(np.abs(r_row).sum() + np.abs(r_dyn).sum())
        slope_barrier = float(((1.0 - mu / p) * dp).sum() + ((1.0 - mu / m) * dm).sum()
                              - mu * (dd[has_lo] / sl[has_lo]).sum() + mu * (dd[has_hi] / su[has_hi]).sum())
        rho = max(rho, 1.1 * max(np.abs(lam + dlam).max(initial=0.0), np.abs(y + dy).max(initial=0.0)))
        if violation > 0 and slope_barrier - rho * violation > -0.1 * rho * violation:
            rho = max(rho, 2.0 * slope_barrier / violation)

        def barrier(zv, pv, mv):
            slv = (zv - lo_f)[has_lo]
            suv = (hi_f - zv)[has_hi]
            return float((pv + mv).sum()) - mu * (_log_sum(pv) + _log_sum(mv) + _log_sum(slv) + _log_sum(suv))

        def infeasibility(zv, pv, mv, fv, tv):
            return float(np.abs(tv - pv + mv).sum() + np.abs(fv - zv[1:, :NX]).sum())

        # IPOPT's acceptance without its filter memory: a trial point is taken when it lowers the
        # infeasibility or the barrier objective enough (Waechter and Biegler 2006, eq. 18), or, once
        # nearly feasible with a descent direction, by Armijo on the barrier objective
        phi0 = barrier(zs, p, m)
        theta0 = violation
        slope_phi = slope_barrier
        switching = slope_phi < 0 and theta0 < 1e-4 * max(1.0, abs(phi0))
        alpha = alpha_max
        for _ in range(40):
            z_try, p_try, m_try = zs + alpha * dd, p + alpha * dp, m + alpha * dm
            f_try, t_try = evaluate(prob, z_try)
            phi_t, theta_t = barrier(z_try, p_try, m_try), infeasibility(z_try, p_try, m_try, f_try, t_try)
            if switching:
                if phi_t <= phi0 + 1e-4 * alpha * slope_phi:
                    break
            elif theta_t <= (1.0 - 1e-5) * theta0 or phi_t <= phi0 - 1e-5 * theta0:
                break
            alpha *= 0.5
        slope = slope_phi
        if verbose:
            print(f"        alpha {alpha:.2e} (max {alpha_max:.2e}, dual {alpha_dual:.2e}) rho {rho:.1e} slope {slope:.2e}")
        history.append({"alpha": alpha, "mu": mu, "feas": feas, "dual": dual, "delta": delta})
        zs, p, m = z_try, p_try, m_try
        sl = np.where(has_lo, zs - lo_f, 1.0)
        su = np.where(has_hi, hi_f - zs, 1.0)
        y, lam = y + alpha * dy, lam + alpha * dlam
        pi_p, pi_m = pi_p + alpha_dual * dpi_p, pi_m + alpha_dual * dpi_m
        zl, zu = zl + alpha_dual * dzl, zu + alpha_dual * dzu
        # keep the bound duals within IPOPT's kappa_sigma of mu / slack (primal-dual safeguard)
        zl = np.where(has_lo, np.clip(zl, mu / (1e10 * sl), 1e10 * mu / sl), 0.0)
        zu = np.where(has_hi, np.clip(zu, mu / (1e10 * su), 1e10 * mu / su), 0.0)
    f, t = evaluate(prob, zs)
    z = zs * Z_SCALE
    z[-1, NX:] = 0.0
    return IPMResult(z=z, energy_j=float(np.abs(t).sum() * TERM_SCALE_J),
                     defect=float(np.abs(f - zs[1:, :NX]).max()), iterations=it, converged=converged,
                     status=status, time_s=time.perf_counter() - t_start, history=history)
