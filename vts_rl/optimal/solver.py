"""`solve`: the least energy any controller could spend on one episode, by trajectory optimization.

Solved by `stage_ipm` (a structured interior point, the default for RMS and max tracking) or IPOPT on
`transcription.PeriodNLP` (exact tracking, or `method="ipopt"`); the same problem either way.

The problem is the env's own discrete plant (`transcription.PeriodNLP`): torque held for each
control period, the counter bearing within its speed limit and its range, the torque limit, the
three energy terms the env reports with their absolute values split exactly. Tracking is a
constraint on the link angle at the period ends, where the env measures its error:

- ``tracking="exact"``: q_o = q_d at every period end;
- ``{"rms_deg": x}``: RMS error over the episode at most x;
- ``{"max_deg": x}``: every error at most x.

Why not the flat reduction of the continuous model for ``exact`` (q_o = q_d exactly, everything a
function of the compliance c(t)): its torque is continuous, the env holds torque for 10 ms and the
plant has no damping, so a continuous solution does not replay. Measured for the 2 Hz sine at its
best constant stiffness (0.107 J by inverse dynamics): sampled at the period starts and replayed
open loop it spends 6.7 J at 0.55 deg RMS error, sampled at the period middles 0.171 J (+59 %) at
0.009 deg. Exact tracking at the period ends of the env's own map replays to rounding. The flat
inverse dynamics is what `analysis.best_constant_stiffness` (the oracle, one of the starts) uses.

Each start is solved in two stages. The env moves the bearing at full speed until it reaches its
target, so where it is after each 1 ms substep has corners where a move fills whole substeps;
IPOPT stalls on them. Stage one spreads each period's move evenly over its substeps (smooth);
stage two imposes the env's exact motion with the number of full substeps of each move fixed
from stage one, and widens that pattern wherever a move presses on its bounds (`PATTERN_ROUNDS`).
Only stage-two solutions are returned: they are the env's dynamics exactly.

The problem is not convex (the antiresonance and second-mode valleys): it is solved from several
starts, rollouts of the feedback-linearization baseline in the same env with the antiresonance
law, the best constant stiffness for this reference and a mid-range constant, and the best
converged solution is kept. A solve where IPOPT converged from no start says so in
`solver_status` / `converged`; its numbers are the last iterate's, never reported as optimal.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from ..errors import UserError
from ..layout import M_VMAX
from ..params import VTSParams
from ..typing_aliases import PathLike
from . import checkpoint, ipopt_solve, stage_solve
from .episode_env import make_env
from .model import model_vector, term_groups
from .start_trajectories import baseline_start, solution_trajectory
from .starts import IF_NOT_CONVERGED, STARTS, solution_key, split_barrier
from .transcription import max_bearing_move_m, period_nlp

if TYPE_CHECKING:

    from ..references import Reference


SAME_START_NM_PER_RAD = 1.0  # two starts whose stiffness stays this close are one start
PATTERN_ROUNDS = 4  # re-solves that let moves fill one more (or one fewer) substep
CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level", "Converged")  # IPOPT's, stage_ipm's
METHODS = ("auto", "stage_ipm", "ipopt")


@dataclass
class OptimalSolution:
    """An optimal-control solution for one episode, in physical units.

    Per control period n = 0..N-1 (arrays of N): `time_s` (start of the period [s]),
    `input_torque_nm` [Nm] and `bearing_target_m` [m] (what the env is commanded). At the period
    boundaries (arrays of N + 1): `state` (q_o, dq_o, q_i, dq_i) [rad, rad/s], `link_angle_rad`,
    `bearing_position_m` [m] and `stiffness_nm_per_rad` (true mechanism) [Nm/rad]. Energies [J]
    over the episode as the optimizer computes them; `rms_error_deg` / `max_error_deg` over the
    period ends 1..N, as the benchmark measures them.
    """

    time_s: np.ndarray
    input_torque_nm: np.ndarray
    bearing_target_m: np.ndarray
    state: np.ndarray
    link_angle_rad: np.ndarray
    bearing_position_m: np.ndarray
    stiffness_nm_per_rad: np.ndarray
    reference_rad: np.ndarray
    motion_energy_j: float
    setting_energy_j: float
    stiffness_work_j: float
    total_energy_j: float
    rms_error_deg: float
    max_error_deg: float
    solver_status: str
    converged: bool
    solve_time_s: float
    start: str
    attempts: list = field(default_factory=list)
    problem: dict = field(default_factory=dict)

    def actions(self, params: VTSParams) -> np.ndarray:
        """(N, 2) float64 actions of `vts_rl/VTS-v0` that command this solution (nominal mechanism)."""
        p = params
        k_cmd = p.torsional_rigidity_nm2 / (self.bearing_target_m + p.length_offset_m)
        span = p.stiffness_max_nm_per_rad - p.stiffness_min_nm_per_rad
        a_k = np.clip(2.0 * (k_cmd - p.stiffness_min_nm_per_rad) / span - 1.0, -1.0, 1.0)
        a_tau = np.clip(self.input_torque_nm / p.torque_limit_nm, -1.0, 1.0)
        return np.stack([a_tau, a_k], axis=-1)

    ARRAYS = ("time_s", "input_torque_nm", "bearing_target_m", "state", "link_angle_rad",
              "bearing_position_m", "stiffness_nm_per_rad", "reference_rad")

    def scalars(self) -> dict:
        return {k: getattr(self, k) for k in ("motion_energy_j", "setting_energy_j", "stiffness_work_j",
                                              "total_energy_j", "rms_error_deg", "max_error_deg",
                                              "solver_status", "converged", "solve_time_s", "start")}


def tracking_spec(tracking: str | dict[str, float]) -> tuple[str, float]:
    """('exact', 0.0) | ('rms', tol [rad]) | ('max', tol [rad]) from the public `tracking` argument."""
    if tracking == "exact":
        return "exact", 0.0
    if isinstance(tracking, dict) and len(tracking) == 1:
        (key, value), = tracking.items()
        if key in ("rms_deg", "max_deg") and not isinstance(value, bool) and isinstance(value, (int, float)) \
                and math.isfinite(value) and value > 0:
            return key[:3], math.radians(float(value))
    raise UserError(f"optimal: tracking must be 'exact', {{'rms_deg': x}} or {{'max_deg': x}} with x > 0, "
                     f"got {tracking!r}")


def solve(reference: dict[str, Any] | Reference, duration_s: float = 10.0, control_hz: float = 100.0,
          tracking: str | dict[str, float] = "exact", initial_state: str = "free",
          env_kwargs: dict[str, Any] | None = None, seed: int | None = None,
          params: VTSParams | dict[str, Any] | None = None, stiffness: str = "free",
          starts: Sequence[str] = STARTS, checkpoint_dir: PathLike | None = None,
          start_solutions: Mapping[str, OptimalSolution] | None = None, method: str = "auto") -> OptimalSolution:
    """Least-energy controls for one episode of `vts_rl/VTS-v0`.

    :param reference: a reference spec dict (`references.make_reference`) or object.
    :param duration_s: episode length [s].
    :param control_hz: control rate [Hz] (torque held for 1 / control_hz).
    :param tracking: "exact", {"rms_deg": x} or {"max_deg": x} (error at the period ends).
    :param initial_state: "free" (the optimizer chooses the start: steady operation, the least energy
        the reference needs) or "episode" (the env's start for `seed`).
    :param env_kwargs: further env arguments (e.g. {"scenario": "friction"}); the optimizer knows the
        episode's true plant (mismatch draws included) and the env's friction model exactly.
    :param seed: the env seed (start, mismatch draw).
    :param params: `VTSParams` or a dict of fields (nominal model of the env).
    :param stiffness: "free" (any trajectory within the bearing's limits) or "constant" (no bearing
        motion: the best constant stiffness in the same discretization).
    :param starts: which baseline rollouts to start from (of STARTS), or "solution:KEY"
        (`solution_start`): the trajectory of that solved problem, which must have this problem's
        start state, horizon and plant (e.g. the same episode at a tighter RMS bound). Either with
        "@mu=X" (`with_barrier`, stage_ipm only): stage_ipm's barrier begun at X. Every start is
        solved and the best kept (converged first, then the least energy); the starts after an
        IF_NOT_CONVERGED entry only where none before it converged.
    :param checkpoint_dir: folder for each finished start (`checkpoint`): a start found there is
        not solved again, so an interrupted solve resumes at its next start; same solution. One
        folder per problem (`checkpoint.partial_dir` names it by the problem's cache key): a
        checkpoint found there is taken as this problem's.
    :param start_solutions: {key: solution} for the "solution:KEY" starts (not part of the problem:
        its key names them).
    :param method: "stage_ipm" (`stage_ipm`: IPOPT's algorithm with the split pairs condensed per period
        and a Riccati recursion; RMS and max tracking), "ipopt" (IPOPT on `transcription.PeriodNLP`)
        or "auto" (stage_ipm where it applies, IPOPT for exact tracking). The same problem either way,
        so not part of its cache key; each attempt records its solver.
    """
    problem = {"reference": reference if isinstance(reference, dict) else repr(reference),
               "duration_s": duration_s, "control_hz": control_hz, "tracking": tracking,
               "initial_state": initial_state, "env_kwargs": dict(env_kwargs or {}), "seed": seed,
               "params": _params_dict(params), "stiffness": stiffness, "starts": list(starts)}
    ep = _episode_problem(reference, duration_s, control_hz, tracking, initial_state, env_kwargs, seed, params,
                          stiffness, method)
    attempts: list = []
    best = None
    seen: list = []
    resumed_s = 0.0  # solve time of the starts taken from checkpoints
    t_start = time.perf_counter()
    for name in starts:
        if name == IF_NOT_CONVERGED:
            if best is not None and best[0]:
                break
            continue
        base, mu_init = split_barrier(name)
        if mu_init is not None and ep.sprob is None:
            raise UserError(f"optimal: start {name!r}: a barrier mu applies to stage_ipm (RMS or max tracking)")
        key = solution_key(base)
        start = (solution_trajectory(name, key, start_solutions, ep.steps, ep.s0, ep.x0) if key is not None else
                 baseline_start(base, reference, duration_s, control_hz, env_kwargs, params, initial_state, seed,
                                ep.steps, ep.ref, ep.config))
        k_path = ep.p.torsional_rigidity_nm2 / (start[1] + ep.p.length_offset_m)
        if any(np.max(np.abs(k_path - other)) < SAME_START_NM_PER_RAD and mu_init == other_mu
               for other, other_mu in seen):
            continue
        seen.append((k_path, mu_init))
        done = None if checkpoint_dir is None else checkpoint.load_start(checkpoint_dir, name)
        if done is None:
            w, pattern, attempt = _attempt(ep, name, start, mu_init)
            if checkpoint_dir is not None:
                checkpoint.save_start(checkpoint_dir, name, w, pattern, attempt)
        else:
            w, pattern, attempt = done
            resumed_s += attempt["solve_time_s"]
        attempts.append(attempt)
        ok, f = attempt["converged"], attempt["total_energy_j"]
        if best is None or (ok, -f) > (best[0], -best[1]):
            best = (ok, f, w, name, attempt["solver_status"], pattern, attempt.get("solver", ipopt_solve.SOLVER))
    assert best is not None  # the first start is never a duplicate
    return _solution(ep, best, attempts, time.perf_counter() - t_start + resumed_s, problem)


@dataclass
class _EpisodeProblem:
    """One solve's problem as the env poses it: plant, reference, limits, and the stage_ipm problem (RMS
    or max tracking) or the IPOPT NLP with its bounds."""

    kind: str
    tol: float
    config: Any
    p: VTSParams
    steps: int
    model: np.ndarray
    ref: Any
    q_d_all: np.ndarray  # (steps + 1,) the reference at the period ends [rad]
    s0: np.ndarray | None  # the fixed start (initial_state "episode"), else None
    x0: float | None
    reach: float  # bearing travel of one substep [m]
    dx_max: float
    sprob: Any  # stage_solve's problem, or None
    nlp: Any  # IPOPT's PeriodNLP, or None
    bounds: Any


def _episode_problem(reference, duration_s, control_hz, tracking, initial_state, env_kwargs, seed, params,
                     stiffness, method) -> _EpisodeProblem:
    from ..baselines import find_batch

    kind, tol = tracking_spec(tracking)
    if initial_state not in ("free", "episode"):
        raise UserError(f"optimal: initial_state must be 'free' or 'episode', got {initial_state!r}")
    if stiffness not in ("free", "constant"):
        raise UserError(f"optimal: stiffness must be 'free' or 'constant', got {stiffness!r}")
    env = make_env(reference, duration_s, control_hz, env_kwargs, params)
    batch = find_batch(env)
    env.reset(seed=seed)
    config = batch.config
    p = config.params
    steps = int(round(duration_s * control_hz))
    model = model_vector(batch.plants[0], batch.mechs[0])
    ref = batch.references[0]
    q_d_all = ref.sample(np.arange(steps + 1) * config.period_s)[:, 0]
    s0 = batch.states[0].copy() if initial_state == "episode" else None
    x0 = float(batch.xs[0]) if initial_state == "episode" else None
    use_stage = _uses_stage_ipm(method, kind)
    reach = batch.mechs[0][M_VMAX] * config.dt_sub_s
    dx_max = 0.0 if stiffness == "constant" else max_bearing_move_m(
        config.n_substeps, config.dt_sub_s, batch.mechs[0][M_VMAX])
    limits = stage_solve.Limits(tau_max=p.torque_limit_nm, x_range=(p.active_length_min_m, p.active_length_max_m),
                                dx_max=dx_max, max_link_angle=config.max_link_angle_rad,
                                max_velocity=config.max_velocity_rad_per_s)
    nlp = bounds = sprob = None
    if use_stage:
        sprob = stage_solve.stage_problem(model, q_d_all[1:], limits, kind, tol, config.n_substeps, config.dt_sub_s,
                                          fixed_start=s0 is not None)
    else:
        nlp = period_nlp(steps, config.n_substeps, config.dt_sub_s, kind == "rms")
        bounds = nlp.bounds(q_d=q_d_all[1:], tau_max=p.torque_limit_nm, x_range=limits.x_range, dx_max=dx_max,
                            tracking=kind, tolerance_rad=tol, s0=s0, x0=x0, max_link_angle=limits.max_link_angle,
                            max_velocity=limits.max_velocity)
    env.close()
    return _EpisodeProblem(kind=kind, tol=tol, config=config, p=p, steps=steps, model=model, ref=ref, q_d_all=q_d_all,
                           s0=s0, x0=x0, reach=reach, dx_max=dx_max, sprob=sprob, nlp=nlp, bounds=bounds)


def _attempt(ep: _EpisodeProblem, name: str, start: tuple, mu_init: float | None) -> tuple[Any, Any, dict[str, Any]]:
    """(solution vector, bearing pattern, attempt record) of one start, by stage_ipm or IPOPT."""
    t0 = time.perf_counter()
    if ep.sprob is not None:
        w, f, status, iterations, rounds, pattern = stage_solve.solve_from(
            ep.sprob, start, ep.reach, ep.dx_max, PATTERN_ROUNDS, mu_init=mu_init)
    else:
        w, f, status, iterations, rounds, pattern = ipopt_solve.solve_from(
            ep.nlp, ep.model, ep.q_d_all[1:], ep.bounds, start, ep.reach, ep.dx_max,
            ep.tol if ep.kind == "rms" else 1.0, PATTERN_ROUNDS)
    attempt: dict[str, Any] = {"start": name, "solver_status": status, "converged": status in CONVERGED,
                               "total_energy_j": f, "iterations": iterations, "pattern_rounds": rounds,
                               "solve_time_s": time.perf_counter() - t0,
                               "solver": stage_solve.SOLVER if ep.sprob is not None else ipopt_solve.SOLVER}
    return w, pattern, attempt


def _solution(ep: _EpisodeProblem, best: tuple, attempts: list, solve_time_s: float,
              problem: dict[str, Any]) -> OptimalSolution:
    """The best start's trajectory, energies and errors as the solution of `problem`."""
    ok, f, w, name, status, pattern, used = best
    config, model, steps = ep.config, ep.model, ep.steps
    if used == stage_solve.SOLVER:
        w = np.asarray(w).reshape(steps + 1, -1)
        states, xs, taus, dxs = stage_solve.trajectory(w)
        terms = stage_solve.signed_terms(model, pattern, w, config.n_substeps, config.dt_sub_s)
    else:
        nlp = ep.nlp or period_nlp(steps, config.n_substeps, config.dt_sub_s, ep.kind == "rms")
        states, xs, taus, dxs = nlp.unpack(w)
        terms = nlp.signed_terms(w, model, pattern)
    energies = {key: float(np.abs(terms[sl]).sum()) for key, sl in term_groups(config.n_substeps).items()}
    err = ep.q_d_all[1:] - states[1:, 0]
    if ep.s0 is not None:  # a fixed start is the episode's to the bit (the interior point returns it to ~1e-17)
        states[0], xs[0] = ep.s0, ep.x0
    return OptimalSolution(
        time_s=np.arange(steps) * config.period_s, input_torque_nm=taus, bearing_target_m=xs[:-1] + dxs,
        state=states, link_angle_rad=states[:, 0], bearing_position_m=xs,
        stiffness_nm_per_rad=model[6] / (xs + model[7]), reference_rad=ep.q_d_all,
        total_energy_j=sum(energies.values()), **energies,
        rms_error_deg=math.degrees(float(np.sqrt(np.mean(err ** 2)))),
        max_error_deg=math.degrees(float(np.max(np.abs(err)))),
        solver_status=status, converged=ok, solve_time_s=solve_time_s, start=name, attempts=attempts,
        problem=problem)


def _uses_stage_ipm(method: str, kind: str) -> bool:
    """Whether `method` solves tracking `kind` with stage_ipm (else IPOPT); a UserError for a bad pair."""
    if method not in METHODS:
        raise UserError(f"optimal: method must be one of {', '.join(METHODS)}, got {method!r}")
    if method == "stage_ipm" and kind == "exact":
        raise UserError("optimal: method 'stage_ipm' needs an RMS or max tracking bound (exact tracking: 'ipopt')")
    return method == "stage_ipm" or (method == "auto" and kind != "exact")


def _params_dict(params):
    if params is None:
        return None
    if isinstance(params, VTSParams):
        import dataclasses

        return {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}
    return dict(params)
