"""Sequential quadratic programming on the env's period map, with `stage_qp` for each subproblem.

The problem is `transcription.PeriodNLP`'s, stage by stage: per control period k the state
X_k = (q_o, dq_o, q_i, dq_i [rad, rad/s], bearing position x [m], e) and the inputs
U_k = (tau [Nm], dx [m]); X_{k+1} = F(X_k, U_k) is the env's period map (`model.period_function`)
and e accumulates the squared tracking error, e_{k+1} = e_k + (q_o,k+1 - q_d,k+1)^2 / (N b^2), so
that the RMS bound b is the state bound e_N <= 1 (one row per period instead of a dense one). The
objective is the sum of the absolute values of the period's 60 signed energy terms, exactly
(no smoothing): each QP keeps them as L1 terms of the linearized terms.

Each iteration linearizes F and the terms around the current trajectory (multiple shooting: the
dynamics may be violated until convergence), takes the exact Hessian of the Lagrangian per stage
(the duals of the term rows are the signs of the terms, those of the dynamics the costates),
projects each stage block onto the positive semidefinite cone (the problem is not convex), solves
the QP and steps along its direction with a backtracking line search on the exact L1 merit
function (energy + rho |defects|_1, rho above the largest costate).

Variables are scaled to order one (`X_SCALE`, `U_SCALE`) and the terms to units of
TERM_SCALE_J, as for IPOPT.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from vts_rl.optimal import stage_qp
from vts_rl.optimal.stage_problem import NX, NZ, Z_SCALE, StageProblem, evaluate
from vts_rl.optimal.stage_problem import blocks as _blocks
from vts_rl.optimal.stage_problem import mapped as _mapped
from vts_rl.optimal.stage_problem import stage_inputs as _stage_inputs
from vts_rl.optimal.transcription import TERM_SCALE_J

MIN_CURVATURE = 1e-8
DELTA_MIN = 1e-6  # first Hessian regularization tried when the QP is not convex (scaled units)
ACCEPT_RATIO = 1e-4  # a step is taken when the merit falls by this fraction of the QP's prediction
MAX_RADIUS, MIN_RADIUS = 1e3, 1e-10  # box trust region on the scaled inputs


@dataclass
class SQPResult:
    z: np.ndarray  # (N+1, NZ) physical units (stage N: NX entries, inputs 0)
    y: np.ndarray  # (N, n_terms) term duals
    lam: np.ndarray  # (N+1, NX) costates (scaled)
    energy_j: float  # sum of |terms| at z
    defect: float  # largest dynamics defect (scaled)
    iterations: int
    qp_iterations: int
    converged: bool
    status: str
    time_s: float
    history: list = field(default_factory=list)


def accumulate(prob: StageProblem, zs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(zs, F~, T~) with the accumulator e recomputed along the trajectory from e_0 = 0.

    e is a function of the link angles alone and enters nothing else, so it is kept consistent rather
    than left to the Newton steps: linearized, the squared errors of a start that tracks 2x worse
    than the bound left defects of order one and the trust region collapsed (measured). Its bound
    e_N <= 1 is then the only place where the RMS constraint can be violated (`merit`)."""
    zs = zs.copy()
    zs[0, 5] = 0.0
    f, t = evaluate(prob, zs)
    gain = f[:, 5] - zs[:-1, 5]
    zs[1:, 5] = np.cumsum(gain)
    f[:, 5] = zs[:-1, 5] + gain
    return zs, f, t


def merit(prob: StageProblem, f: np.ndarray, t: np.ndarray, zs: np.ndarray, rho: float) -> tuple[float, float]:
    """(L1 merit, largest violation): energy in TERM_SCALE_J units + rho (|defects|_1 + max(0, e_N - 1))."""
    defects = f[:, :5] - zs[1:, :5]
    rms_excess = max(0.0, float(zs[-1, 5]) - 1.0) if prob.rms_bound_rad is not None else 0.0
    return (float(np.abs(t).sum() + rho * (np.abs(defects).sum() + rms_excess)),
            max(float(np.abs(defects).max()), rms_excess))


def _project_psd(H: np.ndarray, floor: float) -> np.ndarray:
    w, v = np.linalg.eigh(0.5 * (H + np.swapaxes(H, 1, 2)))
    w = np.maximum(np.abs(w), floor)  # mirrored: a clipped negative curvature lets the QP step too far
    return np.einsum("kij,kj,klj->kil", v, w, v)


def solve(prob: StageProblem, z0: np.ndarray, y0: np.ndarray | None = None, lam0: np.ndarray | None = None,
          tol: float = 1e-8, feas_tol: float = 1e-9, max_iter: int = 200, verbose: bool = False) -> SQPResult:
    """SQP from the trajectory z0 (N+1, NZ) [physical units]; returns the last iterate with its status."""
    t_start = time.perf_counter()
    n = prob.n
    zs = np.asarray(z0, dtype=float) / Z_SCALE
    zs[-1, NX:] = 0.0
    lo = prob.lo / Z_SCALE
    hi = prob.hi / Z_SCALE
    lo[-1, NX:], hi[-1, NX:] = -np.inf, np.inf
    zs = np.clip(zs, lo, hi)
    if prob.rms_bound_rad is not None:
        lo[:, 5], hi[:, 5] = -np.inf, np.inf
        hi[-1, 5] = 1.0
    else:
        lo[:, 5], hi[:, 5] = -np.inf, np.inf
    zs[0, 5] = 0.0
    fixed0 = np.asarray(prob.fixed0, dtype=bool).copy()
    fixed0[5] = True
    _, derivs = _mapped(prob.n_sub, prob.dt_sub_s, n)
    zs, f, t = accumulate(prob, zs)
    n_terms = t.shape[1]
    y = np.sign(t) if y0 is None else np.asarray(y0, dtype=float)
    lam = np.zeros((n + 1, NX)) if lam0 is None else np.asarray(lam0, dtype=float)
    rho = 1.0
    radius = 1.0
    delta_last = 0.0
    history: list = []
    qp_its = 0
    status = "max_iter"
    converged = False
    it = 0
    for it in range(1, max_iter + 1):
        inputs = _stage_inputs(prob, zs)
        out = derivs(*inputs, lam[1:].T, y.T)
        f = np.array(out[0]).T
        t = np.array(out[1]).T
        jf = _blocks(out[2], n, NX, NZ)
        jt = _blocks(out[3], n, n_terms, NZ)
        hl = _blocks(out[4], n, NZ, NZ)
        H = np.zeros((n + 1, NZ, NZ))
        H[:-1] = hl
        H[-1, :NX, :NX] = MIN_CURVATURE * np.eye(NX)
        A, B = jf[:, :, :NX], jf[:, :, NX:]
        b = f - zs[1:, :NX]
        # a box trust region on the inputs (and a free start): the states follow through the dynamics,
        # so the QP stays feasible; far from the solution its model is poor (a line search along the
        # full QP step took steps of 1/256)
        lo_qp, hi_qp = lo - zs, hi - zs
        lo_qp[:-1, NX:] = np.maximum(lo_qp[:-1, NX:], -radius)
        hi_qp[:-1, NX:] = np.minimum(hi_qp[:-1, NX:], radius)
        lo_qp[0, :NX] = np.where(fixed0, lo_qp[0, :NX], np.maximum(lo_qp[0, :NX], -radius))
        hi_qp[0, :NX] = np.where(fixed0, hi_qp[0, :NX], np.minimum(hi_qp[0, :NX], radius))
        qp = stage_qp.StageQP(H=H, h=np.zeros((n + 1, NZ)), A=A, B=B, b=b, G=jt, t=t,
                              lo=lo_qp, hi=hi_qp, fixed0=fixed0)
        # the exact Hessian where the QP is convex on the null space of the dynamics (the barrier terms of
        # the kinks and bounds make it so almost everywhere); else + delta I, as IPOPT's inertia correction
        delta = 0.0 if delta_last == 0.0 else max(DELTA_MIN, delta_last / 3.0)
        while True:
            qp.H = H + delta * np.eye(NZ)[None] if delta > 0.0 else H
            qp.H[-1, NX:, :] = 0.0
            qp.H[-1, :, NX:] = 0.0
            try:
                res = stage_qp.solve(qp)
                break
            except stage_qp.NotConvex:
                delta = DELTA_MIN if delta == 0.0 else 10.0 * delta
        delta_last = delta
        qp_its += res.iterations
        d = res.d
        rho = max(rho, 2.0 * float(np.abs(res.lam).max(initial=0.0)))
        phi0, defect0 = merit(prob, f, t, zs, rho)
        pred = phi0 - res.objective  # the linearized defects are 0 after the step
        step_norm = float(np.abs(d[:-1, NX:]).max())
        if defect0 < feas_tol and pred <= tol * (1.0 + abs(phi0)):
            converged = True
            status = "converged"
            break
        trial, ft, tt = accumulate(prob, zs + d)
        phi, _ = merit(prob, ft, tt, trial, rho)
        ratio = (phi0 - phi) / max(pred, 1e-300)
        history.append({"merit": phi0, "defect": defect0, "pred": pred, "ratio": ratio, "radius": radius,
                        "step": step_norm, "qp_iterations": res.iterations})
        if verbose:
            print(f"sqp {it:3d} energy {np.abs(t).sum() * TERM_SCALE_J:.8f} J defect {defect0:.2e} "
                  f"pred {pred:.2e} ratio {ratio:.3f} step {step_norm:.2e} radius {radius:.2e} "
                  f"qp {res.iterations}{'' if res.converged else ' (QP not converged)'} delta {delta:.1e}")
        if ratio > 0.5 and step_norm > 0.5 * radius:
            radius = min(4.0 * radius, MAX_RADIUS)
        elif ratio < 0.1:
            radius = max(0.25 * step_norm, MIN_RADIUS)
        if ratio > ACCEPT_RATIO:
            zs = trial
            y, lam = res.y, res.lam
        elif radius <= MIN_RADIUS:
            status = "trust_region_collapsed"
            break
    zs, f, t = accumulate(prob, zs)
    _, defect = merit(prob, f, t, zs, rho)
    z = zs * Z_SCALE
    z[-1, NX:] = 0.0
    return SQPResult(z=z, y=y, lam=lam, energy_j=float(np.abs(t).sum() * TERM_SCALE_J), defect=defect,
                     iterations=it, qp_iterations=qp_its, converged=converged, status=status,
                     time_s=time.perf_counter() - t_start, history=history)
