"""Native batched environments: all N copies stepped as arrays by one compiled kernel.

- `VTSVectorEnv`: a `gymnasium.vector.VectorEnv`, the `vector_entry_point` of
  every registered id (`gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`).
  Same-step autoreset: a copy that ends is reset within the same `step`; its
  last observation and info are in `info["final_obs"]` / `info["final_info"]`.
- `VTSSB3VecEnv`: a stable-baselines3 `VecEnv` over the same batch, so SB3
  trains on it directly.

Copy i seeded with `seed + i` equals a single `VTSEnv` reset with that seed.
"""

from __future__ import annotations

from typing import Any, Iterable

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .batch import VTSBatch
from .config import EnvConfig
from .kernel import INFO_FIELDS
from .observation import OBS_CLIP
from .registry import registered_spec


class _BatchCore:
    """Seeding, action checks and time limit shared by both vector flavours."""

    def _init_core(self, num_envs, max_episode_steps, kwargs):
        if max_episode_steps is not None:
            kwargs["max_episode_steps"] = max_episode_steps
        self.config = EnvConfig.from_kwargs(**kwargs)
        self.batch = VTSBatch(self.config, num_envs)
        self.max_episode_steps = self.config.max_episode_steps
        self.single_observation_space = spaces.Box(-OBS_CLIP, OBS_CLIP, (self.config.obs_dim,), np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, (self.config.action_dim,), np.float32)
        self._actions = np.zeros((num_envs, 2))
        self._has_reset = False

    def _seed_all(self, seed):
        n = self.batch.n
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed list must have {n} entries, got {len(seeds)}")
        for i, s in enumerate(seeds):
            self.batch.rngs[i] = seeding.np_random(s)[0]

    def _reset_all(self):
        self.batch.reset(np.arange(self.batch.n, dtype=np.int64))
        self._has_reset = True

    def _checked_actions(self, actions):
        a = np.asarray(actions, dtype=np.float64)
        dim = self.config.action_dim
        if a.shape != (self.batch.n, dim):
            a = a.reshape(self.batch.n, dim) if a.size == self.batch.n * dim else None
            if a is None:
                raise ValueError(f"actions must have shape ({self.batch.n}, {dim}), got {np.shape(actions)}")
        if not np.isfinite(a).all():
            bad = int(np.nonzero(~np.isfinite(a).all(axis=1))[0][0])
            raise ValueError(f"actions must be finite; copy {bad} got {a[bad].tolist()}")
        self._actions[:, :dim] = a
        return self._actions

    def controller_inputs(self):
        """What a controller may read now, per copy (`envs.batch.ControllerInputs`)."""
        return self.batch.controller_inputs()

    def _advance(self, actions):
        if not self._has_reset:
            raise RuntimeError("call reset() before step()")
        b = self.batch
        b.step(self._checked_actions(actions))
        terminated = b.terminated.copy()
        if self.max_episode_steps is not None:
            truncated = (b.steps >= self.max_episode_steps) & ~terminated
        else:
            truncated = np.zeros(b.n, dtype=bool)
        return terminated, truncated


class VTSVectorEnv(_BatchCore, VectorEnv):
    """gymnasium VectorEnv of N VTS copies (arguments as `VTSEnv`, plus num_envs, max_episode_steps)."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = None, **kwargs: Any) -> None:
        self._init_core(num_envs, max_episode_steps, kwargs)
        self.num_envs = num_envs
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.render_mode = None
        self._mask = np.ones(num_envs, dtype=bool)

    def reset(self, *, seed: int | list[int] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None or not self._has_reset:
            self._seed_all(seed)
        self._reset_all()
        return self.batch.obs.copy(), {}

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        terminated, truncated = self._advance(actions)
        b = self.batch
        info = {}
        for j, key in enumerate(INFO_FIELDS):
            info[key] = b.info[:, j].copy()
            info["_" + key] = self._mask
        done = terminated | truncated
        obs = b.obs.copy()
        if done.any():
            final_obs = np.full(self.num_envs, None, dtype=object)
            final_info = {}
            for j, key in enumerate(INFO_FIELDS):
                final_info[key] = np.where(done, b.info[:, j], 0.0)
                final_info["_" + key] = done
            ended = np.nonzero(done)[0]
            for i in ended:
                final_obs[i] = obs[i].copy()
            b.reset(ended)
            obs[ended] = b.obs[ended]
            info.update({"final_obs": final_obs, "_final_obs": done, "final_info": final_info,
                         "_final_info": done})
        return obs, b.rewards.copy(), terminated, truncated, info


def _sb3_vec_env_base():
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv

    return VecEnv


class VTSSB3VecEnv(_BatchCore, _sb3_vec_env_base()):  # type: ignore[misc]  # SB3 imported lazily
    """stable-baselines3 VecEnv of N VTS copies. Use `make_sb3_vec_env(env_id, n, seed, **kwargs)`."""

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = None, **kwargs: Any) -> None:
        self._init_core(num_envs, max_episode_steps, kwargs)
        self.render_mode = None
        super().__init__(num_envs, self.single_observation_space, self.single_action_space)
        self._pending: np.ndarray | None = None

    # SB3 API
    def reset(self) -> np.ndarray:
        seeded = any(s is not None for s in self._seeds)
        if seeded or not self._has_reset:
            self._seed_all(self._seeds if seeded else None)
        self._reset_all()
        self._reset_seeds()
        self._reset_options()
        return self.batch.obs.copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._pending = actions

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        terminated, truncated = self._advance(self._pending)
        b = self.batch
        done = terminated | truncated
        obs = b.obs.copy()
        rows = b.info.tolist()
        infos = []
        for i in range(b.n):
            info = dict(zip(INFO_FIELDS, rows[i]))
            info["TimeLimit.truncated"] = bool(truncated[i])
            if done[i]:
                info["terminal_observation"] = obs[i].copy()
            infos.append(info)
        rewards = b.rewards.copy()
        if done.any():
            ended = np.nonzero(done)[0]
            b.reset(ended)
            obs[ended] = b.obs[ended]
        return obs, rewards, done, infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices: int | Iterable[int] | None = None) -> list[Any]:
        if attr_name == "render_mode":
            return [None] * self.num_envs if indices is None else [None] * len(self._indices(indices))
        value = getattr(self, attr_name)
        return [value] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: int | Iterable[int] | None = None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: int | Iterable[int] | None = None,
                   **method_kwargs: Any) -> list[Any]:
        result = getattr(self, method_name)(*method_args, **method_kwargs)
        return [result] * len(self._indices(indices))

    def env_is_wrapped(self, wrapper_class: type, indices: int | Iterable[int] | None = None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def _indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else list(indices)


def make_sb3_vec_env(env_id: str, num_envs: int, seed: int | None = None, **kwargs: Any) -> VTSSB3VecEnv:
    """An SB3 VecEnv for a registered vts_rl id, with the registry's mode and time limit.

    :param env_id: a registered id, e.g. "vts_rl/VTSStiffness-v0"
    :param num_envs: copies in the compiled batch
    :param seed: seed of copy 0 (copy i gets seed + i), or None
    :param kwargs: env arguments (`VTSEnv`'s table), over the registry's
    """

    spec = registered_spec(env_id)
    merged = {**spec.kwargs, **kwargs}
    merged.setdefault("max_episode_steps", spec.max_episode_steps)
    env = VTSSB3VecEnv(num_envs, **merged)
    if seed is not None:
        env.seed(seed)
    return env
