"""Batched evaluation: many episodes of one policy as copies of one compiled batch.

`run_batch(env_id, references, seeds, make_policy, episode_steps)` runs episode i with
`references[i]` and reset seed `seeds[i]` for every i at once: one `VTSBatch` holds a copy per
episode (each with its own fixed reference), and each control step makes one policy call for all
copies. Copy i draws exactly what a single env with that reference and seed draws at its reset
(plant mismatch, sensor noise, start), and its step is the single env's compiled step, so its
`Episode` is the one `evaluation.run_episode` records for that env and seed, provided the policy's
action for a copy does not depend on the other copies (model-based controllers act per copy; agents
go through `compiled_actor`). A copy whose episode ends (terminated, or at `episode_steps`) is
masked: never stepped again, never reset, its records cut where it ended.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np
from gymnasium.utils import seeding

from .envs.batch import VTSBatch
from .envs.config import EnvConfig
from .envs.kernel import INFO_FIELDS
from .envs.registry import registered_spec
from .evaluation import NONFINITE_ACTION, Episode, Policy
from .params import VTSParams


class BatchEnv:
    """The batch as a policy factory sees it: `batch` (found by `baselines.find_batch`), the time limit
    `_max_episode_steps` (the episode horizon of `ControllerPolicy`) and the nominal `params`, like a
    `gym.make` env's `unwrapped.params`."""

    def __init__(self, batch: VTSBatch, episode_steps: int) -> None:
        self.batch = batch
        self._max_episode_steps = int(episode_steps)
        self.params = batch.config.params
        self.num_envs = batch.n

    @property
    def unwrapped(self) -> BatchEnv:
        return self


def env_params(env_kwargs: dict[str, Any]) -> VTSParams:
    """The nominal `VTSParams` of an env with these arguments (e.g. the torque limit of its metrics)."""
    return EnvConfig.from_kwargs(**env_kwargs).params


def make_batch(env_id: str, references: Sequence[Any], env_kwargs: dict[str, Any] | None = None) -> VTSBatch:
    """A `VTSBatch` of a registered id with one fixed reference per copy (other arguments as `gym.make`)."""

    kwargs = {**registered_spec(env_id).kwargs, **(env_kwargs or {})}
    kwargs.pop("reference", None)
    config = EnvConfig.from_kwargs(reference=references[0], **kwargs)
    return VTSBatch(config, len(references), references=list(references))


def run_batch(env_id: str, references: Sequence[Any], seeds: Sequence[int], make_policy: Callable[[Any], Policy],
              episode_steps: int, env_kwargs: dict[str, Any] | None = None, deterministic: bool = True,
              starts: Sequence[dict[str, Any] | None] | None = None) -> list[Episode]:
    """Run one episode per (reference, seed) pair, all as copies of one batch.

    :param env_id: a registered vts_rl id (its registry kwargs, then `env_kwargs`, configure every copy)
    :param references: the reference of each episode (a spec or a reference object)
    :param seeds: the reset seed of each episode (same length)
    :param make_policy: builds the policy from a `BatchEnv` (e.g. `Method.batch_policy`)
    :param episode_steps: the time limit (the episode is truncated after this many steps)
    :param env_kwargs: env arguments beside the reference (scenario, perturbations, ...)
    :param deterministic: passed to `predict`
    :param starts: per episode, None or the reset options of `VTSEnv.reset` (`state`, `bearing_position_m`:
        a start imposed after the seeded draws, as an optimal-control replay needs)
    :returns: the `Episode` of each pair, in order
    """
    if len(references) != len(seeds) or not references:
        raise ValueError(f"run_batch: need one seed per reference, got {len(references)} references and "
                         f"{len(seeds)} seeds")
    batch = make_batch(env_id, references, env_kwargs)
    n, steps = batch.n, int(episode_steps)
    for i, seed in enumerate(seeds):
        batch.rngs[i] = seeding.np_random(int(seed))[0]
    batch.reset(np.arange(n, dtype=np.int64))
    for i, options in enumerate(starts or ()):
        if options:
            batch.set_start(i, options.get("state"), options.get("bearing_position_m"))
    policy = make_policy(BatchEnv(batch, steps))
    dim = batch.config.action_dim
    records = _Records(n, steps)
    terminated = np.zeros(n, dtype=bool)
    active = np.ones(n, dtype=bool)
    everyone = True  # no copy has ended yet
    state, start = None, np.ones((n,), dtype=bool)
    for t in range(steps):
        action, state = policy.predict(batch.obs.copy(), state=state, episode_start=start,
                                       deterministic=deterministic)
        start = np.zeros((n,), dtype=bool)
        a = np.asarray(action).reshape(n, dim)
        ok = np.isfinite(a)
        bad = ~ok.all(axis=1)
        if bad.any():  # applied as 0 and recorded, as `evaluation.finite_action` does
            a = np.where(ok, a, 0.0).astype(a.dtype)
        batch.actions[:, :dim] = a
        batch.advance_active(active)
        records.add(batch, t, slice(None) if everyone else np.nonzero(active)[0], bad)
        if batch.terminated.any():
            ended = batch.terminated & active
            terminated |= ended
            active &= ~ended
            everyone = bool(active.all())
            if not active.any():
                break
    return records.episodes(terminated, batch.config.period_s)


class _Records:
    """The per-step records of N copies (steps preallocated), cut per copy into `Episode`s."""

    def __init__(self, n: int, steps: int) -> None:
        self.steps = steps
        self.info = np.zeros((n, steps, len(INFO_FIELDS)))
        self.nonfinite, self.rewards, self.times = np.zeros((n, steps)), np.zeros((n, steps)), np.zeros((n, steps))
        self.refs, self.q_o, self.q_i = np.zeros((n, steps)), np.zeros((n, steps)), np.zeros((n, steps))
        self.length = np.zeros(n, dtype=np.int64)

    def add(self, batch: VTSBatch, t: int, rows: Any, bad: np.ndarray) -> None:
        """Step t of the copies `rows` (a slice copies without gathering while every copy runs)."""
        self.info[rows, t] = batch.info[rows]
        self.nonfinite[rows, t] = bad[rows]
        self.rewards[rows, t] = batch.rewards[rows]
        self.times[rows, t] = batch.steps[rows] * batch.config.period_s
        self.refs[rows, t] = batch.arrays.ref_now[rows, 0]
        self.q_o[rows, t] = batch.states[rows, 0]
        self.q_i[rows, t] = batch.states[rows, 2]
        self.length[rows] = t + 1

    def episodes(self, terminated: np.ndarray, period_s: float) -> list[Episode]:
        out = []
        for i, m in enumerate(self.length.tolist()):
            info = {key: self.info[i, :m, j].copy() for j, key in enumerate(INFO_FIELDS)}
            info[NONFINITE_ACTION] = self.nonfinite[i, :m].copy()
            out.append(Episode(self.times[i, :m].copy(), info, self.rewards[i, :m].copy(), bool(terminated[i]),
                               m >= self.steps, self.refs[i, :m].copy(), self.q_o[i, :m].copy(),
                               self.q_i[i, :m].copy(), period_s))
        return out
