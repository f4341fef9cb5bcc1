"""Checks that do not trust the optimizer: replay in the env, and an independent integrator.

`replay(solution)` commands the solution's torques and bearing targets open loop in the env it was
solved for (same scenario, same seed; the optimizer's start where it chose one) and measures the
episode with the benchmark's own metrics. `integrate_independently(solution)` integrates the
continuous drive-train equations with scipy's DOP853 at tight tolerances under the same held
torque and the same bearing positions, substep by substep, and returns the link angle at the
period ends.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ..evaluation import run_episode
from .episode_env import ENV_ID, make_env
from .solver import OptimalSolution

if TYPE_CHECKING:
    import gymnasium as gym

    from ..evaluation import Episode



class OpenLoopPolicy:
    """SB3's `predict` over fixed action sequences: (steps, dim) for one env, or (N, steps, dim), one per
    copy of a batch; step by step, restarting at every episode start."""

    def __init__(self, actions: np.ndarray) -> None:
        self.actions = np.asarray(actions, dtype=np.float64)
        self._n = 0

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        if episode_start is not None and np.any(episode_start):
            self._n = 0
        step = min(self._n, self.actions.shape[-2] - 1)
        self._n += 1
        return self.actions[..., step, :], state


def replay_env(solution: OptimalSolution) -> gym.Env:
    pr = solution.problem
    return make_env(pr["reference"], pr["duration_s"], pr["control_hz"], pr["env_kwargs"], pr["params"])


def reset_options(solution: OptimalSolution) -> dict[str, Any] | None:
    """The start to impose on the env: the optimizer's, where it chose the start."""
    if solution.problem["initial_state"] != "free":
        return None
    return {"state": solution.state[0].tolist(), "bearing_position_m": float(solution.bearing_position_m[0])}


def replay(solution: OptimalSolution) -> tuple[Episode, dict[str, Any]]:
    """(episode, metrics) of the solution's controls replayed open loop in its env.

    :param solution: what `optimal.solve` returned (its problem names the env, seed and start)
    :returns: the `evaluation.Episode` and its benchmark metrics (`benchmark.metrics.episode_metrics`)
    """
    from ..benchmark.metrics import episode_metrics

    env = replay_env(solution)
    params = env.get_wrapper_attr("params")
    episode = run_episode(env, OpenLoopPolicy(solution.actions(params)), seed=solution.problem["seed"],
                          reset_options=reset_options(solution))
    env.close()
    return episode, episode_metrics(episode, params.torque_limit_nm)


def replay_many(solutions: Sequence[OptimalSolution]) -> list[tuple[Episode, dict[str, Any]]]:
    """`replay` of every solution, those of one env configuration (scenario, plant, rate, horizon) as
    copies of one batch (`evaluation_batch.run_batch`): the same episodes, in one compiled loop each."""
    from ..benchmark.metrics import episode_metrics
    from ..evaluation_batch import env_params, run_batch

    groups: dict[str, list[int]] = {}
    for j, sol in enumerate(solutions):
        pr = sol.problem
        key = json.dumps([pr["duration_s"], pr["control_hz"], pr["env_kwargs"], pr["params"]], sort_keys=True,
                         default=str)
        groups.setdefault(key, []).append(j)
    out: list[Any] = [None] * len(solutions)
    for members in groups.values():
        first = solutions[members[0]].problem
        kwargs = dict(first["env_kwargs"] or {}, control_hz=first["control_hz"])
        if first["params"] is not None:
            kwargs["params"] = first["params"]
        params = env_params(kwargs)
        steps = int(round(first["duration_s"] * first["control_hz"]))
        actions = np.stack([solutions[j].actions(params) for j in members])
        episodes = run_batch(ENV_ID, [solutions[j].problem["reference"] for j in members],
                             [solutions[j].problem["seed"] for j in members], lambda env: OpenLoopPolicy(actions),
                             steps, kwargs, starts=[reset_options(solutions[j]) for j in members])
        for j, ep in zip(members, episodes):
            out[j] = (ep, episode_metrics(ep, params.torque_limit_nm))
    return out


def _episode_plant(problem: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, Any, Any]:
    """(plant, mechanism, env config, reference) of a problem's episode: its env reset to the problem's seed,
    so a mismatch draw is the episode's true plant."""
    from ..baselines import find_batch

    env = make_env(problem["reference"], problem["duration_s"], problem["control_hz"], problem["env_kwargs"],
                   problem["params"])
    batch = find_batch(env)
    env.reset(seed=problem["seed"])
    out = batch.plants[0].copy(), batch.mechs[0].copy(), batch.config, batch.references[0]
    env.close()
    return out


def env_trajectory(problem: dict[str, Any], start_state: np.ndarray, start_bearing_m: float, torques_nm: np.ndarray,
                   bearing_targets_m: np.ndarray) -> dict[str, np.ndarray]:
    """The period-end trajectory the env runs under held torques [Nm] and bearing targets [m] from a start
    (`sim.control_step`, the env's own period on the episode's true plant): `state` (N + 1, 4)
    [rad, rad/s], `bearing_position_m` (N + 1,), `stiffness_nm_per_rad` (N + 1,) and `reference_rad` (N + 1,).
    A stored solution keeps only its controls and start (`cache`); this restores the rest. It is the optimizer's
    own trajectory up to the residual of its dynamics constraints: on the 293 solutions shipped before the
    change, within 2.5e-5 rad (state) and 5e-3 Nm/rad where the solver converged, up to 0.018 rad where it
    stopped at its iteration limit (an iterate that violates the dynamics; the env's trajectory is the one run)."""
    from ..mechanism import stiffness_from_length
    from ..sim import control_step

    plant, mech, config, ref = _episode_plant(problem)
    steps = len(torques_nm)
    reference = ref.sample(np.arange(steps + 1) * config.period_s)[:, 0]
    states = np.empty((steps + 1, 4))
    xs = np.empty(steps + 1)
    states[0], xs[0] = np.asarray(start_state, dtype=float), float(start_bearing_m)
    for n in range(steps):
        states[n + 1], xs[n + 1], _ = control_step(states[n], xs[n], float(torques_nm[n]), float(bearing_targets_m[n]),
                                                   plant, mech, config.dt_sub_s, config.n_substeps)
    return {"state": states, "bearing_position_m": xs, "stiffness_nm_per_rad": stiffness_from_length(xs, mech),
            "reference_rad": reference}


def integrate_independently(solution: OptimalSolution, rtol: float = 1e-10, atol: float = 1e-12) -> np.ndarray:
    """Link angle [rad] at the period ends 1..N by `scipy.integrate.solve_ivp` (DOP853).

    The plant, the held torque and the stiffness of each substep (the bearing moves at substep
    starts, as in the env) are those of the solution's episode; no RK4 and no CasADi involved.

    :param solution: what `optimal.solve` returned
    :param rtol: relative tolerance of the integrator
    :param atol: absolute tolerance of the integrator
    """
    from scipy.integrate import solve_ivp

    from ..dynamics import accelerations

    plant, mech, config, _ = _episode_plant(solution.problem)
    n_sub, h = config.n_substeps, config.dt_sub_s
    reach = mech[4] * h
    state = solution.state[0].astype(float).copy()
    x = float(solution.bearing_position_m[0])
    out = np.empty(len(solution.input_torque_nm))
    for n, tau in enumerate(solution.input_torque_nm):
        dx = solution.bearing_target_m[n] - x
        x_start = x
        for j in range(n_sub):
            x = x_start + float(np.clip(dx, -(j + 1) * reach, (j + 1) * reach))
            k = mech[0] / (x + mech[1])

            def rhs(_t, s, tau=float(tau), k=k):
                ddq_o, ddq_i = accelerations(s[0], s[1], s[2], s[3], tau, k, plant)
                return [s[1], ddq_o, s[3], ddq_i]

            state = solve_ivp(rhs, (0.0, h), state, method="DOP853", rtol=rtol, atol=atol).y[:, -1]
        out[n] = state[0]
    return out
