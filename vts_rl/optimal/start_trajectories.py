"""The trajectories an optimal-control solve starts from: a baseline rollout in the problem's env (the
antiresonance law, the best constant stiffness, a mid-range constant) or a solved problem's solution
("solution:KEY"), each as (states (N+1, 4), bearing positions (N+1,), torques (N,), bearing moves (N,))."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..errors import UserError
from .episode_env import make_env
from .starts import MID_RANGE

Trajectory = tuple  # (states (N+1, 4), bearing positions (N+1,), torques (N,), bearing moves (N,))
START_ATOL = 1e-12  # [rad, rad/s, m]: a "solution:KEY" start must begin where the problem begins, to this


def rollout(env: Any, stiffness: Any, seed: int | None, steps: int) -> Trajectory:
    """The baseline in `env` from its seeded start: (states, xs, taus, dxs) of the true plant."""
    from ..baselines import FeedbackLinearizationPolicy, find_batch

    policy = FeedbackLinearizationPolicy(env, stiffness=stiffness)
    batch = find_batch(env)
    obs, _ = env.reset(seed=seed)
    state_rows, x_rows, tau_rows = [batch.states[0].copy()], [batch.xs[0]], []
    for _ in range(steps):
        action, _ = policy.predict(obs)
        obs, _, terminated, _, info = env.step(action)
        tau_rows.append(info["input_torque_nm"])
        state_rows.append(batch.states[0].copy())
        x_rows.append(batch.xs[0])
        if terminated:
            break
    n = len(tau_rows)
    states, xs, taus = np.array(state_rows), np.array(x_rows), np.array(tau_rows)
    if n < steps:  # a start must span the horizon: hold the last state (the solver repairs it)
        states = np.vstack([states, np.repeat(states[-1:], steps - n, axis=0)])
        xs = np.concatenate([xs, np.repeat(xs[-1], steps - n)])
        taus = np.concatenate([taus, np.zeros(steps - n)])
    return states, xs, taus, np.diff(xs)


def baseline_start(name: str, reference: Any, duration_s: float, control_hz: float, env_kwargs: dict[str, Any] | None,
                   params: Any, initial_state: str, seed: int | None, steps: int, ref: Any, config: Any) -> Trajectory:
    """(states, xs, taus, dxs) of the baseline rollout a start names, in the problem's env."""
    p = config.params
    stiff = 0.5 * (p.stiffness_min_nm_per_rad + p.stiffness_max_nm_per_rad) if name == MID_RANGE else name
    extra = {}
    if initial_state == "free":  # start the rollout on the reference at its own stiffness
        from ..baselines import command_stiffness, make_stiffness_policy

        t_zero = np.zeros(1)
        k_first = float(command_stiffness(make_stiffness_policy(stiff), t_zero, ref.sample(t_zero)[:, 5], p, [ref],
                                          duration_s, config.friction)[0])
        extra = {"initial_stiffness_nm_per_rad": k_first, "initial_perturbation_rad": 0.0}
    roll_env = make_env(reference, duration_s, control_hz, env_kwargs, params, **extra)
    try:
        return rollout(roll_env, stiff, seed, steps)
    finally:
        roll_env.close()


def solution_trajectory(name: str, key: str, start_solutions: Mapping[str, Any] | None, steps: int,
                        s0: np.ndarray | None, x0: float | None) -> Trajectory:
    """(states, xs, taus, dxs) of the solved problem a "solution:KEY" start names."""
    sol = (start_solutions or {}).get(key)
    if sol is None:
        raise UserError(f"optimal: start {name!r} needs that problem's solution (start_solutions has none)")
    # the same start to rounding: solutions written before the fixed start was returned exactly carry the
    # interior point's copy of it (1.4e-17 rad off on a v2 episode)
    if len(sol.input_torque_nm) != steps or (s0 is not None and not (
            np.allclose(sol.state[0], s0, rtol=0.0, atol=START_ATOL)
            and abs(sol.bearing_position_m[0] - x0) <= START_ATOL)):
        raise UserError(f"optimal: start {name!r}: that solution has another horizon or start state than this "
                        "problem's")
    xs = np.asarray(sol.bearing_position_m, dtype=float)
    return (np.asarray(sol.state, dtype=float), xs, np.asarray(sol.input_torque_nm, dtype=float),
            np.asarray(sol.bearing_target_m, dtype=float) - xs[:-1])
