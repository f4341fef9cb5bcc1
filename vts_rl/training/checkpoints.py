"""A training run's checkpoints: the full state at a rollout boundary (model and optimizer, replay buffer,
VecNormalize statistics and running returns, the env batch with its per-copy generators, the monitor's
episode records, the callbacks' state and every random state), written atomically into
checkpoints/step_N with latest.json pointing at the newest; `runner` restores them on resume."""

from __future__ import annotations

import json
import os
import pickle
import random
import shutil
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..atomic import write_text
from ..unwrap import find_layer

KEEP_CHECKPOINTS = int(os.environ.get("VTS_RL_KEEP_CHECKPOINTS", "2"))


def write_json(path: Path, data: Any) -> None:
    """`data` as sorted, indented JSON, written atomically."""
    write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


def rng_state(model: Any) -> dict[str, Any]:
    """The global Python, numpy and torch random states and the action space's generator state."""
    import torch

    space_rng = getattr(model.action_space, "_np_random", None)
    return {"python": random.getstate(), "numpy": np.random.get_state(), "torch": torch.get_rng_state(),
            "action_space": None if space_rng is None else space_rng.bit_generator.state}


def set_rng_state(model: Any, rng: dict[str, Any]) -> None:
    """`rng_state` restored."""
    import torch

    random.setstate(rng["python"])
    np.random.set_state(rng["numpy"])
    torch.set_rng_state(rng["torch"])
    if rng["action_space"] is not None:
        model.action_space.seed(0)  # creates the generator, then its exact state is restored
        model.action_space._np_random.bit_generator.state = rng["action_space"]


def base_env(env: Any) -> Any:
    """The VTSSB3VecEnv under the VecMonitor / VecNormalize wrappers."""
    return find_layer(env, lambda e: not hasattr(e, "venv"))


def monitor_layer(env: Any) -> Any:
    from stable_baselines3.common.vec_env import VecMonitor

    return find_layer(env, lambda e: isinstance(e, VecMonitor))


def is_normalized(env: Any) -> bool:
    from stable_baselines3.common.vec_env import VecNormalize

    return isinstance(env, VecNormalize)


def save_checkpoint(run_dir: Path, model: Any, env: Any, callbacks: Sequence[Any]) -> Path:
    """Write the full training state into checkpoints/step_N and point latest.json at it."""
    ckpt_root = run_dir / "checkpoints"
    ckpt_root.mkdir(parents=True, exist_ok=True)
    steps = int(model.num_timesteps)
    final = ckpt_root / f"step_{steps:09d}"
    tmp = ckpt_root / f".tmp_step_{steps:09d}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    model.save(tmp / "model.zip")
    if hasattr(model, "replay_buffer") and model.replay_buffer is not None:
        model.save_replay_buffer(tmp / "replay_buffer.pkl")
    if is_normalized(env):
        env.save(str(tmp / "vecnormalize.pkl"))
    metrics, evaluation = callbacks
    monitor = monitor_layer(env)
    state = {"env_batch": base_env(env).batch, "env_has_reset": base_env(env)._has_reset,
             "monitor": {"returns": monitor.episode_returns.copy(), "lengths": monitor.episode_lengths.copy(),
                         "count": monitor.episode_count},
             # VecNormalize does not pickle its running discounted returns; they shape future rewards
             "vecnormalize_returns": env.returns.copy() if is_normalized(env) else None,
             "rng": rng_state(model), "metrics": metrics.get_state(),
             "eval": {"n_calls": evaluation.n_calls, "best_mean_reward": evaluation.best_mean_reward,
                      "last_mean_reward": evaluation.last_mean_reward}}
    with open(tmp / "state.pkl", "wb") as fh:
        pickle.dump(state, fh)
    shutil.rmtree(final, ignore_errors=True)
    os.replace(tmp, final)
    write_json(ckpt_root / "latest.json", {"checkpoint": final.name, "timesteps": steps})
    for old in sorted(ckpt_root.glob("step_*"))[:-KEEP_CHECKPOINTS]:
        shutil.rmtree(old, ignore_errors=True)
    return final
