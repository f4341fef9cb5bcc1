"""One start of an episode solve with `stage_ipm`: the smooth stage, then the bearing-pattern rounds.

The same two stages as the IPOPT path of `solver` (see there for why): first each period's bearing
move spread evenly over its substeps, then the env's exact front-loaded motion with the number of
full substeps of each move fixed from the previous solution and widened where a move presses on its
pattern's bounds (`solver.PATTERN_ROUNDS`). Only pattern-round solutions are returned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import stage_ipm
from .model import front_loaded_pattern, pattern_move_bounds, widened_pattern
from .stage_eval import values as evaluate
from .stage_problem import NX, NZ, Z_SCALE, StageProblem
from .transcription import TERM_SCALE_J

SOLVER = "stage_ipm"


@dataclass(frozen=True)
class Limits:
    """The env's limits that bound the problem [Nm, m, rad, rad/s]."""

    tau_max: float
    x_range: tuple[float, float]
    dx_max: float  # the largest bearing move of one period (0: constant stiffness)
    max_link_angle: float
    max_velocity: float


def stage_problem(model: np.ndarray, q_d: np.ndarray, limits: Limits, kind: str, tol_rad: float,
                  n_sub: int, dt_sub_s: float, fixed_start: bool) -> StageProblem:
    """The problem for tracking `kind` ("rms": RMS <= tol_rad, "max": every error <= tol_rad) with the
    bearing moving uniformly (the smooth stage; `with_pattern` for the rounds)."""
    n = len(q_d)
    lo, hi = np.full((n + 1, NZ), -np.inf), np.full((n + 1, NZ), np.inf)
    for col, lim in ((0, limits.max_link_angle), (1, limits.max_velocity), (3, limits.max_velocity)):
        lo[:, col], hi[:, col] = -lim, lim
    lo[:, 4], hi[:, 4] = limits.x_range
    lo[:-1, 6], hi[:-1, 6] = -limits.tau_max, limits.tau_max
    lo[:-1, 7], hi[:-1, 7] = -limits.dx_max, limits.dx_max
    if kind == "max":
        lo[1:, 0] = np.maximum(q_d - tol_rad, -limits.max_link_angle)
        hi[1:, 0] = np.minimum(q_d + tol_rad, limits.max_link_angle)
    elif kind != "rms":
        raise ValueError(f"stage_solve: tracking {kind!r} is not an interior-point problem (use IPOPT)")
    return StageProblem(model=np.asarray(model, dtype=float), q_d=np.asarray(q_d, dtype=float), lo=lo, hi=hi,
                        fixed0=np.full(NX, fixed_start), rms_bound_rad=tol_rad if kind == "rms" else None,
                        n_sub=n_sub, dt_sub_s=dt_sub_s, pattern=np.zeros((n_sub, n)), uniform=True)


def with_pattern(prob: StageProblem, pattern: np.ndarray, reach: float, dx_max: float,
                 base_lo: np.ndarray, base_hi: np.ndarray) -> StageProblem:
    """The exact bearing motion of `pattern`, each move kept inside it (`model.pattern_move_bounds`)."""
    lo, hi = prob.lo.copy(), prob.hi.copy()
    lo[:-1, 7], hi[:-1, 7] = pattern_move_bounds(pattern, reach, dx_max, base_lo, base_hi)
    return StageProblem(model=prob.model, q_d=prob.q_d, lo=lo, hi=hi, fixed0=prob.fixed0,
                        rms_bound_rad=prob.rms_bound_rad, n_sub=prob.n_sub, dt_sub_s=prob.dt_sub_s,
                        pattern=np.asarray(pattern, dtype=float), uniform=False)


def start_z(states: np.ndarray, xs: np.ndarray, taus: np.ndarray, dxs: np.ndarray, q_d: np.ndarray,
            rms_bound_rad: float | None) -> np.ndarray:
    """(N+1, NZ) stage layout of a trajectory, with its error accumulator."""
    n = len(taus)
    z = np.zeros((n + 1, NZ))
    z[:, 0:4] = states
    z[:, 4] = xs
    z[:-1, 6] = taus
    z[:-1, 7] = dxs
    if rms_bound_rad is not None:
        z[1:, 5] = np.cumsum((states[1:, 0] - q_d) ** 2) / (n * rms_bound_rad ** 2)
    return z


def trajectory(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(states (N+1, 4), xs (N+1,), taus (N,), dxs (N,)) of a stage-layout solution."""
    return z[:, 0:4].copy(), z[:, 4].copy(), z[:-1, 6].copy(), z[:-1, 7].copy()


def signed_terms(model: np.ndarray, pattern: np.ndarray, z: np.ndarray, n_sub: int, dt_sub_s: float) -> np.ndarray:
    """(n_terms, N) signed energy terms [J] of a stage-layout solution z (N+1, NZ) with the env's exact
    bearing motion of `pattern` (n_sub, N)."""
    n = len(z) - 1
    prob = StageProblem(model=np.asarray(model, dtype=float), q_d=np.zeros(n), lo=np.zeros((n + 1, NZ)),
                        hi=np.zeros((n + 1, NZ)), fixed0=np.ones(NX, dtype=bool), rms_bound_rad=None, n_sub=n_sub,
                        dt_sub_s=dt_sub_s, pattern=np.asarray(pattern, dtype=float), uniform=False)
    zs = z / Z_SCALE
    zs[-1, NX:] = 0.0
    _, t = evaluate(prob, zs)
    return t.T * TERM_SCALE_J


Trajectory = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def solve_from(prob: StageProblem, start: Trajectory, reach: float, dx_max: float, rounds_max: int,
               mu_init: float | None = None) -> tuple[np.ndarray, float, str, int, int, np.ndarray]:
    """Smooth stage from the trajectory `start`, then the pattern rounds, each interior point begun at
    barrier `mu_init` (None: `stage_ipm.MU_INIT`). Returns (z, energy [J], status, iterations, rounds, pattern)."""
    mu = stage_ipm.MU_INIT if mu_init is None else mu_init
    z0 = start_z(*start, prob.q_d, prob.rms_bound_rad)
    res = stage_ipm.solve(prob, z0, mu_init=mu)
    pattern = front_loaded_pattern(res.z[:-1, 7], reach, prob.n_sub)
    z, energy, status, iterations, rounds, pattern = pattern_rounds(prob, res.z, pattern, reach, dx_max, rounds_max,
                                                                    mu)
    return z, energy, status if rounds else res.status, res.iterations + iterations, rounds, pattern


def pattern_rounds(prob: StageProblem, z: np.ndarray, pattern: np.ndarray, reach: float, dx_max: float,
                   rounds_max: int, mu_init: float) -> tuple[np.ndarray, float, str, int, int, np.ndarray]:
    """The pattern rounds from iterate `z` and bearing pattern `pattern`: each round solves with the bearing
    moves split by the pattern, then widens the pattern where a move presses on its bound, until none
    does or `rounds_max` rounds. Returns (z, energy [J], status, iterations, rounds, pattern)."""
    base_lo, base_hi = prob.lo[:-1, 7].copy(), prob.hi[:-1, 7].copy()
    iterations = rounds = 0
    status = ""
    for rounds in range(1, rounds_max + 1):
        patterned = with_pattern(prob, pattern, reach, dx_max, base_lo, base_hi)
        z = z.copy()
        z[:-1, 7] = np.clip(z[:-1, 7], patterned.lo[:-1, 7], patterned.hi[:-1, 7])
        res = stage_ipm.solve(patterned, z, mu_init=mu_init)
        iterations += res.iterations
        z, status = res.z, res.status
        # an interior point stops within about mu / dual of a bound: "pressing" is within 1e-6 of a substep
        widened = widened_pattern(z[:-1, 7], patterned.lo[:-1, 7], patterned.hi[:-1, 7], base_lo, base_hi, reach,
                                  prob.n_sub, 1e-6 * reach)
        if widened is None:
            break
        pattern = widened
    energy = float(np.abs(signed_terms(prob.model, pattern, z, prob.n_sub, prob.dt_sub_s)).sum())
    return z, energy, status, iterations, rounds, pattern
