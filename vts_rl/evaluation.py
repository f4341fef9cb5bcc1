"""The one evaluation loop: any object with SB3's `predict` runs through it.

Trained agents (SB3 models) and the model-based baseline are both evaluated
by `run_episode`, on the same environment, under the same seed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from .envs.kernel import INFO_FIELDS

if TYPE_CHECKING:
    import gymnasium as gym


class Policy(Protocol):
    """What the evaluation loop runs: SB3's `predict` (trained agents, `baselines.ControllerPolicy`)."""

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        ...


@dataclass(frozen=True)
class Episode:
    """Per-step records of one episode (arrays of length `steps`)."""

    time_s: np.ndarray
    info: dict            # INFO_FIELDS and NONFINITE_ACTION -> array
    reward: np.ndarray
    terminated: bool
    truncated: bool
    reference_rad: np.ndarray
    link_angle_rad: np.ndarray
    drive_angle_rad: np.ndarray
    period_s: float

    @property
    def steps(self) -> int:
        return len(self.reward)

    def window(self, t_from_s: float) -> np.ndarray:
        """Boolean mask of steps at or after t_from_s."""
        return self.time_s >= t_from_s - 1e-12


NONFINITE_ACTION = "nonfinite_action"  # Episode.info key: 1.0 on steps whose action had NaN/inf entries


def finite_action(action: np.ndarray) -> tuple[np.ndarray, bool]:
    """(action with non-finite entries set to 0, whether there were any): an agent or law that
    diverges keeps the episode going at zero command, and the episode records each such step."""
    a = np.asarray(action, dtype=np.float64)
    ok = np.isfinite(a)
    if ok.all():
        return action, False
    return np.where(ok, a, 0.0).astype(np.asarray(action).dtype), True


def run_episode(env: gym.Env, policy: Policy, seed: int | None = None, deterministic: bool = True,
                max_steps: int | None = None, reset_options: dict[str, Any] | None = None) -> Episode:
    """Roll out `policy.predict` on a single gymnasium env until it ends.

    :param env: a vts_rl env (wrapped or not)
    :param policy: anything with SB3's `predict` (agents, `ControllerPolicy`)
    :param seed: the reset seed
    :param deterministic: passed to `predict`
    :param max_steps: stop after this many steps (truncated)
    :param reset_options: see `VTSEnv.reset`
    :returns: the per-step records; non-finite actions are applied as 0 and recorded (NONFINITE_ACTION)
    """
    from .baselines import find_batch

    batch = find_batch(env)
    obs, _ = env.reset(seed=seed, options=reset_options)
    records: dict[str, list] = {key: [] for key in (*INFO_FIELDS, NONFINITE_ACTION)}
    rewards, times, refs, q_o, q_i = [], [], [], [], []
    state, start = None, np.ones((1,), dtype=bool)
    terminated = truncated = False
    period = batch.config.period_s
    while not (terminated or truncated):
        action, state = policy.predict(obs, state=state, episode_start=start, deterministic=deterministic)
        start = np.zeros((1,), dtype=bool)
        action, bad = finite_action(action)
        records[NONFINITE_ACTION].append(float(bad))
        obs, reward, terminated, truncated, info = env.step(action)
        for key in INFO_FIELDS:
            records[key].append(info[key])
        rewards.append(reward)
        times.append(batch.steps[0] * period)
        refs.append(batch.reference_now()[0, 0])
        q_o.append(batch.states[0, 0])
        q_i.append(batch.states[0, 2])
        if max_steps is not None and len(rewards) >= max_steps:
            truncated = True
    return Episode(np.array(times), {k: np.array(v) for k, v in records.items()}, np.array(rewards),
                   bool(terminated), bool(truncated), np.array(refs), np.array(q_o), np.array(q_i), period)
