"""A primal-dual interior point for the episode problem, with condensed Newton steps (`stage_qp`).

The problem (`stage_problem.StageProblem`): the env's period map as multiple-shooting dynamics, the
60 signed energy terms T of each period with their absolute values split exactly (T = p - m,
p, m >= 0, objective sum(p + m) in units of TERM_SCALE_J), bounds on states and inputs, and the RMS
bound as e_N <= 1 on the error accumulator. This is `transcription.PeriodNLP`'s problem.

Each iteration is IPOPT's (Waechter and Biegler 2006): one Newton step on the KKT conditions of the
barrier problem at the current point with the exact Hessian of the Lagrangian, + delta I where the
condensed system is not positive definite (IPOPT's inertia correction), the fraction-to-the-boundary
rule, a backtracking line search that accepts a point lowering either the infeasibility or the
barrier objective (IPOPT's filter test, without the filter's memory; Armijo on the barrier
objective once nearly feasible), and the monotone (Fiacco-McCormick) decrease of mu. The start is
IPOPT's too: the split parts and the slacks pushed 1e-2 off their bounds, bound duals 1, equality
duals 0 (starting the term duals at their central values, +-1 for every large term, made the
Hessian strongly indefinite from the first iteration: measured).

What differs is the linear algebra: each split pair and its row are eliminated per period (they add
G' W^-1 G to the period's 8x8 block) and the rest is solved by a Riccati recursion in O(N)
(`stage_kernels.factor` / `solve`), about 25 ms per iteration for a 10 s episode (1000 periods) where
MUMPS inside IPOPT takes 450-570 ms.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from . import stage_kernels, stage_qp
from .stage_eval import derivatives
from .stage_eval import values as evaluate
from .stage_problem import NX, NZ, Z_SCALE, StageProblem
from .transcription import TERM_SCALE_J

KAPPA_EPS = 10.0  # the barrier problem is solved to KAPPA_EPS * mu before mu decreases
MU_INIT = 0.1
BOUND_PUSH = 1e-2
DELTA_MIN = 1e-8  # inertia correction: first delta after a successful one, then x8 (IPOPT's rule)
DELTA_FIRST = 1e-4
DELTA_MAX = 1e40  # IPOPT's max_hessian_perturbation: beyond it the step cannot be computed
KAPPA_SIGMA = 1e10  # bound duals are kept within [mu / (k s), k mu / s]
CONVERGED = "Converged"
# IPOPT's default acceptable_tol, 100 x stage_ipm's tol as the IPOPT path's 1e-7 is 100 x its tol 1e-9.
# IPOPT stops at an acceptable point when its line search would need the restoration phase; stage_ipm has
# no restoration phase and stops after LINE_SEARCH_FAILURES line searches in a row that accept nothing
# (IPOPT's watchdog trigger count) at a feasible iterate (an infeasible one is left to the stall test
# below, which reports infeasibility), keeping the best acceptable iterate of the run. Seen on the 3.245 Hz
# sine at RMS <= 1 deg (problem 778e7abe...): KKT error 1.5e-7 at iteration 31 of its last round, then 566
# rejected line searches (alpha 9e-13) until the iteration limit with the iterate unchanged.
ACCEPTABLE = "Solved_To_Acceptable_Level"
ACCEPTABLE_TOL = 1e-6
LINE_SEARCH_FAILED = "Line_Search_Failed"
LINE_SEARCH_FAILURES = 10
INFEASIBLE = "Infeasible_Problem_Detected"  # IPOPT's wording for the same finding
# the step could not be computed (IPOPT's wording): seen with the barrier begun at mu 10, where a slack
# reached 0 and its bound dual became infinite (problem 065ff7d6..., the 0.5 Hz sine at RMS <= 0.01 deg);
# the attempt stops there, not the solve
STEP_FAILED = "Error_In_Step_Computation"
# infeasibility detection (IPOPT finds it in its restoration phase, which this solver does not have):
# the smallest infeasibility seen has not fallen by STALL_FRACTION over STALL_ITERATIONS iterations,
# in which the median step was below STALL_ALPHA (the line search finds nothing). Without the step
# condition a feasible mismatch problem (3.5 Hz sine, seed 1) was declared infeasible while its
# infeasibility sat at a plateau and the objective improved.
STALL_ITERATIONS, STALL_FRACTION, STALL_ALPHA = 100, 0.01, 1e-6
PINNED_CURVATURE = 1e12  # scaled units: a pinned variable moves by 1e-12 of its gradient


@dataclass
class IPMResult:
    """The last iterate in physical units, its energy [J] and the run's statistics."""

    z: np.ndarray  # (N+1, NZ); stage N: the state, inputs 0
    energy_j: float
    defect: float  # largest dynamics defect, scaled
    iterations: int
    converged: bool
    status: str
    time_s: float
    history: list = field(default_factory=list)


@dataclass
class _Point:
    z: np.ndarray  # (N+1, NZ) scaled
    p: np.ndarray  # (N, nt)
    m: np.ndarray
    y: np.ndarray  # term-row duals
    pi_p: np.ndarray  # duals of p >= 0 and m >= 0
    pi_m: np.ndarray
    zl: np.ndarray  # bound duals (N+1, NZ)
    zu: np.ndarray
    lam: np.ndarray  # costates (N+1, NX)


class _Bounds:
    """Scaled bounds with the fixed entries (the start, stage N's inputs, e_0) removed."""

    def __init__(self, prob: StageProblem) -> None:
        n = prob.n
        lo, hi = prob.lo / Z_SCALE, prob.hi / Z_SCALE
        lo[:, 5], hi[:, 5] = -np.inf, np.inf
        if prob.rms_bound_rad is not None:
            hi[-1, 5] = 1.0
        self.fixed0 = np.asarray(prob.fixed0, dtype=bool).copy()
        self.fixed0[5] = True
        self.free = np.ones((n + 1, NZ), dtype=bool)
        self.free[-1, NX:] = False
        self.free[0, :NX][self.fixed0] = False
        # variables whose bounds coincide (a move that fills every substep of its period): held at that
        # value by a large diagonal in the condensed system (IPOPT treats them as parameters)
        self.pinned = self.free & np.isfinite(lo) & (hi - lo <= 1e-12 * np.maximum(1.0, np.abs(lo)))
        self.pinned_value = np.where(self.pinned, lo, 0.0)
        self.free &= ~self.pinned
        self.lo = np.where(self.free, lo, -np.inf)
        self.hi = np.where(self.free, hi, np.inf)
        self.has_lo, self.has_hi = np.isfinite(self.lo), np.isfinite(self.hi)

    def push_inside(self, zs: np.ndarray) -> np.ndarray:
        width = np.where(self.has_lo & self.has_hi, self.hi - self.lo, np.inf)
        margin = np.minimum(BOUND_PUSH * width, BOUND_PUSH)
        inside = np.clip(zs, np.where(self.has_lo, self.lo + margin, -np.inf),
                         np.where(self.has_hi, self.hi - margin, np.inf))
        return np.where(self.free, inside, zs)

    def slacks(self, zs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.where(self.has_lo, zs - self.lo, 1.0), np.where(self.has_hi, self.hi - zs, 1.0)


def _start(prob: StageProblem, bounds: _Bounds, z0: np.ndarray) -> _Point:
    n = prob.n
    zs = np.asarray(z0, dtype=float) / Z_SCALE
    zs[-1, NX:] = 0.0
    zs[0, 5] = 0.0
    zs = np.where(bounds.pinned, bounds.pinned_value, bounds.push_inside(zs))
    _, t = evaluate(prob, zs)
    nt = t.shape[1]
    return _Point(z=zs, p=np.maximum(t, 0.0) + BOUND_PUSH, m=np.maximum(-t, 0.0) + BOUND_PUSH,
                  y=np.zeros((n, nt)), pi_p=np.ones((n, nt)), pi_m=np.ones((n, nt)),
                  zl=np.where(bounds.has_lo, 1.0, 0.0), zu=np.where(bounds.has_hi, 1.0, 0.0),
                  lam=np.zeros((n + 1, NX)))


def _to_boundary(v: np.ndarray, dv: np.ndarray, tau: float) -> float:
    neg = dv < 0
    return 1.0 if not np.any(neg) else float(min(1.0, tau * np.min(-v[neg] / dv[neg])))


def _log_sum(v: np.ndarray) -> float:
    # a slack that underflowed to 0 at a trial point gives -inf here, so +inf merit: the point is rejected
    with np.errstate(divide="ignore"):
        return float(np.log(v).sum())


class _Linearization:
    """Values and derivatives at a point, and the KKT residuals there."""

    def __init__(self, prob: StageProblem, bounds: _Bounds, pt: _Point) -> None:
        n = prob.n
        self.f, self.t, jf, self.G, self.hess = derivatives(prob, pt.z, pt.lam[1:], pt.y)
        self.A, self.B = np.ascontiguousarray(jf[:, :, :NX]), np.ascontiguousarray(jf[:, :, NX:])
        r_d = np.zeros((n + 1, NZ))
        r_d[:-1] += stage_kernels.transposed_times(self.G, pt.y)
        r_d[:-1, :NX] += stage_kernels.transposed_times(self.A, pt.lam[1:])
        r_d[:-1, NX:] += stage_kernels.transposed_times(self.B, pt.lam[1:])
        r_d[1:, :NX] -= pt.lam[1:]
        r_d -= pt.zl - pt.zu
        r_d[~bounds.free] = 0.0
        self.r_d = r_d
        self.r_row = self.t - pt.p + pt.m
        self.r_dyn = self.f - pt.z[1:, :NX]
        self.r_p, self.r_m = 1.0 - pt.y - pt.pi_p, 1.0 + pt.y - pt.pi_m

    def errors(self, pt: _Point, bounds: _Bounds, target: float) -> tuple[float, float, float]:
        """(infeasibility, dual infeasibility, complementarity error against `target`), max norms."""
        sl, su = bounds.slacks(pt.z)
        feas = max(np.abs(self.r_row).max(), np.abs(self.r_dyn).max())
        dual = max(np.abs(self.r_d).max(), np.abs(self.r_p).max(), np.abs(self.r_m).max())
        comp = max(np.abs(pt.p * pt.pi_p - target).max(), np.abs(pt.m * pt.pi_m - target).max(),
                   np.abs((sl * pt.zl - target)[bounds.has_lo]).max(initial=0.0),
                   np.abs((su * pt.zu - target)[bounds.has_hi]).max(initial=0.0))
        return float(feas), float(dual), float(comp)


def _direction(lin: _Linearization, pt: _Point, bounds: _Bounds, mu: float, delta_last: float):
    """The condensed Newton step for barrier parameter mu (`stage_qp.Barrier`); returns (step, delta used)."""
    n = lin.A.shape[0]
    sl, su = bounds.slacks(pt.z)
    kkt = stage_qp.Barrier(p=pt.p, m=pt.m, pi_p=pt.pi_p, pi_m=pt.pi_m, sl=sl, su=su, zl=pt.zl, zu=pt.zu,
                           has_lo=bounds.has_lo, has_hi=bounds.has_hi, free=bounds.free, G=lin.G, A=lin.A, B=lin.B,
                           r_d=lin.r_d, r_row=lin.r_row, r_dyn=lin.r_dyn, r_p=lin.r_p, r_m=lin.r_m)
    hess = np.zeros((n + 1, NZ, NZ))
    hess[:-1] = lin.hess
    base = kkt.hessian(hess, stage_qp.REGULARIZATION, np.where(bounds.pinned, PINNED_CURVATURE, 0.0))
    if not (np.all(np.isfinite(base)) and np.all(np.isfinite(lin.A)) and np.all(np.isfinite(lin.B))):
        # a slack rounded to 0 (or a derivative overflowed): no shift of the Hessian makes this factorable
        raise np.linalg.LinAlgError("non-finite condensed Newton system")
    delta = 0.0 if delta_last == 0.0 else max(DELTA_MIN, delta_last / 3.0)
    while True:
        Ht = base + delta * np.eye(NZ)[None] if delta > 0.0 else base
        P, K, Rinv, Rm, P0inv, convex = stage_kernels.factor(Ht, lin.A, lin.B, NX, bounds.fixed0)
        if convex:
            break
        delta = DELTA_FIRST if delta == 0.0 else 8.0 * delta
        if delta > DELTA_MAX:
            raise np.linalg.LinAlgError(f"no Hessian shift up to {DELTA_MAX:g} made the Newton system convex")
    c_l = np.where(bounds.has_lo, mu - sl * pt.zl, 0.0)
    c_u = np.where(bounds.has_hi, mu - su * pt.zu, 0.0)
    dd, dlam, dy, dp, dm, dpi_p, dpi_m, dzl, dzu = kkt.step((P, K, Rinv, Rm, P0inv), bounds.fixed0,
                                                            mu - pt.p * pt.pi_p, mu - pt.m * pt.pi_m, c_l, c_u)
    return _Point(z=dd, p=dp, m=dm, y=dy, pi_p=dpi_p, pi_m=dpi_m, zl=dzl, zu=dzu, lam=dlam), delta


def _barrier(pt_z: np.ndarray, p: np.ndarray, m: np.ndarray, bounds: _Bounds, mu: float) -> float:
    sl = (pt_z - bounds.lo)[bounds.has_lo]
    su = (bounds.hi - pt_z)[bounds.has_hi]
    return float((p + m).sum()) - mu * (_log_sum(p) + _log_sum(m) + _log_sum(sl) + _log_sum(su))


def _line_search(prob: StageProblem, bounds: _Bounds, pt: _Point, step: _Point, lin: _Linearization,
                 mu: float, alpha_max: float) -> tuple[float, bool]:
    """The step length along `step` and whether it passed IPOPT's acceptance tests against the current
    point (False: the last of 40 halvings, which passed none)."""
    has_lo, has_hi = bounds.has_lo, bounds.has_hi
    sl, su = bounds.slacks(pt.z)
    dd = step.z
    slope = float(((1.0 - mu / pt.p) * step.p).sum() + ((1.0 - mu / pt.m) * step.m).sum()
                  - mu * (dd[has_lo] / sl[has_lo]).sum() + mu * (dd[has_hi] / su[has_hi]).sum())
    phi0 = _barrier(pt.z, pt.p, pt.m, bounds, mu)
    theta0 = float(np.abs(lin.r_row).sum() + np.abs(lin.r_dyn).sum())
    switching = slope < 0 and theta0 < 1e-4 * max(1.0, abs(phi0))
    alpha = alpha_max
    for _ in range(40):
        z, p, m = pt.z + alpha * dd, pt.p + alpha * step.p, pt.m + alpha * step.m
        f, t = evaluate(prob, z)
        phi = _barrier(z, p, m, bounds, mu)
        theta = float(np.abs(t - p + m).sum() + np.abs(f - z[1:, :NX]).sum())
        if switching:
            if phi <= phi0 + 1e-4 * alpha * slope:
                return alpha, True
        elif theta <= (1.0 - 1e-5) * theta0 or phi <= phi0 - 1e-5 * theta0:
            return alpha, True
        alpha *= 0.5
    return alpha, False


def solve(prob: StageProblem, z0: np.ndarray, tol: float = 1e-8, max_iter: int = 600, mu_init: float = MU_INIT,
          verbose: bool = False, acceptable_tol: float = ACCEPTABLE_TOL) -> IPMResult:
    """Interior point from the trajectory z0 (N+1, NZ) [physical units; the states need not match the
    dynamics]. `tol` on the scaled KKT residuals and the complementarity (IPOPT's tol, unscaled). A run
    that ends without reaching `tol` (iteration limit, failed line searches, a step that cannot be
    computed) returns its iterate of least KKT error if that error is at most `acceptable_tol`, as
    "Solved_To_Acceptable_Level"; otherwise its last iterate, not converged."""
    t_start = time.perf_counter()
    bounds = _Bounds(prob)
    pt = _start(prob, bounds, z0)
    mu = mu_init
    delta = 0.0
    history: list = []
    best_feas: list = []
    status, converged = "Maximum_Iterations_Exceeded", False
    best_error, best_point = acceptable_tol, None  # the least KKT error at or below acceptable_tol, and its iterate
    failed_searches = 0
    it = 0
    for it in range(1, max_iter + 1):
        lin = _Linearization(prob, bounds, pt)
        feas, dual, comp = lin.errors(pt, bounds, 0.0)
        if verbose:
            print(f"ipm {it:4d} energy {np.abs(lin.t).sum() * TERM_SCALE_J:.9f} J feas {feas:.1e} dual {dual:.1e} "
                  f"mu {mu:.1e} delta {delta:.1e}")
        error = max(feas, dual, comp)
        if error <= tol:
            status, converged = CONVERGED, True
            break
        if error <= best_error:
            best_error, best_point = error, pt
        if failed_searches >= LINE_SEARCH_FAILURES and feas <= 1e3 * tol:  # infeasible: the stall test decides
            status = LINE_SEARCH_FAILED
            break
        best_feas.append(min(feas, best_feas[-1]) if best_feas else feas)
        if (len(best_feas) > STALL_ITERATIONS and feas > 1e3 * tol
                and best_feas[-1] > (1.0 - STALL_FRACTION) * best_feas[-1 - STALL_ITERATIONS]
                and np.median([h["alpha"] for h in history[-STALL_ITERATIONS:]]) < STALL_ALPHA):
            status = INFEASIBLE
            break
        while mu > tol / 10.0 and max(feas, dual, lin.errors(pt, bounds, mu)[2]) <= KAPPA_EPS * mu:
            mu = max(tol / 10.0, min(0.2 * mu, mu ** 1.5))
        try:
            step, delta = _direction(lin, pt, bounds, mu, delta)
        except np.linalg.LinAlgError:  # a slack rounded to 0 made the KKT matrix non-finite: this start ends here
            status = STEP_FAILED
            break
        tau = max(0.99, 1.0 - mu)
        sl, su = bounds.slacks(pt.z)
        dd = step.z
        alpha_max = min(_to_boundary(pt.p, step.p, tau), _to_boundary(pt.m, step.m, tau),
                        _to_boundary(sl[bounds.has_lo], dd[bounds.has_lo], tau),
                        _to_boundary(su[bounds.has_hi], -dd[bounds.has_hi], tau))
        alpha_dual = min(_to_boundary(pt.pi_p, step.pi_p, tau), _to_boundary(pt.pi_m, step.pi_m, tau),
                         _to_boundary(pt.zl[bounds.has_lo], step.zl[bounds.has_lo], tau),
                         _to_boundary(pt.zu[bounds.has_hi], step.zu[bounds.has_hi], tau))
        alpha, accepted = _line_search(prob, bounds, pt, step, lin, mu, alpha_max)
        failed_searches = 0 if accepted else failed_searches + 1
        history.append({"alpha": alpha, "accepted": accepted, "alpha_dual": alpha_dual, "mu": mu, "feas": feas,
                        "dual": dual, "delta": delta})
        pt = _advance(pt, step, alpha, alpha_dual, bounds, mu)
    if not converged and best_point is not None:  # IPOPT's "acceptable level": the best such iterate
        pt, status, converged = best_point, ACCEPTABLE, True
    f, t = evaluate(prob, pt.z)
    z = pt.z * Z_SCALE
    z[-1, NX:] = 0.0
    return IPMResult(z=z, energy_j=float(np.abs(t).sum() * TERM_SCALE_J),
                     defect=float(np.abs(f - pt.z[1:, :NX]).max()), iterations=it, converged=converged,
                     status=status, time_s=time.perf_counter() - t_start, history=history)


def _advance(pt: _Point, step: _Point, alpha: float, alpha_dual: float, bounds: _Bounds, mu: float) -> _Point:
    """The next iterate: primal and equality duals by alpha, bound duals by alpha_dual, then IPOPT's
    safeguard that keeps each bound dual within KAPPA_SIGMA of mu / slack."""
    z = pt.z + alpha * step.z
    sl, su = bounds.slacks(z)
    zl = pt.zl + alpha_dual * step.zl
    zu = pt.zu + alpha_dual * step.zu
    zl = np.where(bounds.has_lo, np.clip(zl, mu / (KAPPA_SIGMA * sl), KAPPA_SIGMA * mu / sl), 0.0)
    zu = np.where(bounds.has_hi, np.clip(zu, mu / (KAPPA_SIGMA * su), KAPPA_SIGMA * mu / su), 0.0)
    p, m = pt.p + alpha * step.p, pt.m + alpha * step.m
    pi_p = np.clip(pt.pi_p + alpha_dual * step.pi_p, mu / (KAPPA_SIGMA * p), KAPPA_SIGMA * mu / p)
    pi_m = np.clip(pt.pi_m + alpha_dual * step.pi_m, mu / (KAPPA_SIGMA * m), KAPPA_SIGMA * mu / m)
    return _Point(z=z, p=p, m=m, y=pt.y + alpha * step.y, pi_p=pi_p, pi_m=pi_m, zl=zl, zu=zu,
                  lam=pt.lam + alpha * step.lam)
