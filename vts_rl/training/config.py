"""Training configs: one YAML file per experiment, validated with one-line errors.

Schema (top-level keys; `model_kwargs` are stable-baselines3 constructor
keyword arguments, verbatim, with `policy_kwargs` nested as YAML):

    env_id: vts_rl/VTSStiffness-v0
    env_kwargs: {scenario: nominal}      # any VTSEnv argument
    algo: ppo                            # ppo | sac | td3 | tqc (sb3-contrib)
    n_envs: 8                            # copies in the native SB3 VecEnv
    total_timesteps: 200000
    seed: 0
    normalize: {norm_obs: true, norm_reward: true}   # VecNormalize kwargs, or false
    eval: {freq: 20000, episodes: 5, env_kwargs: {}}
    checkpoint_freq: 20000
    torch_threads: 1
    model_kwargs: {policy: MlpPolicy, learning_rate: 0.0003, policy_kwargs: {net_arch: [64, 64]}}

`action_noise: {type: normal, sigma: 0.1}` inside model_kwargs builds SB3's
NormalActionNoise; `activation_fn: tanh` inside policy_kwargs names a torch
activation; `temporal_smoothness: [0.0, 1.0]` (PPO only) weights a penalty
on the policy mean's change between consecutive steps, per action dimension
(see `smooth_ppo.py`); `learning_rate: {linear: [0.0003, 0.0]}` (also `clip_range`) anneals
linearly from the first value at the start to the second at the end of
training (SB3's LinearSchedule). No Python in strings.
"""

from __future__ import annotations

import copy
import inspect
from pathlib import Path
from typing import Any

import yaml

from ..yaml_files import read_yaml

ALGOS = ("ppo", "sac", "td3", "tqc")
# where each algorithm's class lives (for configs, saved models and their detection)
ALGO_MODULES = {"ppo": "stable_baselines3.ppo", "sac": "stable_baselines3.sac", "td3": "stable_baselines3.td3",
                "tqc": "sb3_contrib.tqc"}
TOP_LEVEL: dict[str, Any] = {
    "env_id": str, "env_kwargs": dict, "algo": str, "n_envs": int, "total_timesteps": int, "seed": int,
    "normalize": (dict, bool), "eval": dict, "checkpoint_freq": int, "torch_threads": int, "model_kwargs": dict,
}
DEFAULTS: dict[str, Any] = {"env_kwargs": {}, "n_envs": 1, "seed": 0, "normalize": False,
            "eval": {"freq": 10000, "episodes": 5, "env_kwargs": {}}, "checkpoint_freq": 10000,
            "torch_threads": 1}
EVAL_KEYS = {"freq": int, "episodes": int, "env_kwargs": dict}
NORMALIZE_KEYS = {"norm_obs": bool, "norm_reward": bool, "clip_obs": float, "clip_reward": float,
                  "gamma": float, "epsilon": float}
SCHEDULE_KEYS = ("learning_rate", "clip_range")  # may be {linear: [start, end]}
ACTIVATIONS = {"tanh": "Tanh", "relu": "ReLU", "elu": "ELU", "leaky_relu": "LeakyReLU", "gelu": "GELU",
               "silu": "SiLU"}


class ConfigError(ValueError):
    """A bad config: the message names the file and the key."""


def algo_class(name: str):
    """The class that trains `algo`; PPO is `SmoothPPO`, which is SB3's PPO unless
    `model_kwargs.temporal_smoothness` is set; TQC is sb3-contrib's."""
    from sb3_contrib import TQC
    from stable_baselines3 import SAC, TD3

    from .smooth_ppo import SmoothPPO

    return {"ppo": SmoothPPO, "sac": SAC, "td3": TD3, "tqc": TQC}[name]


# keys this package adds to an algorithm's SB3 constructor kwargs
EXTRA_MODEL_KEYS = {"ppo": ("temporal_smoothness",)}


def _type_name(t):
    return " or ".join(x.__name__ for x in t) if isinstance(t, tuple) else t.__name__


def _check_type(value, expected, where, origin):
    ok_types = expected if isinstance(expected, tuple) else (expected,)
    if float in ok_types and isinstance(value, int) and not isinstance(value, bool):
        return
    if int in ok_types and bool not in ok_types and isinstance(value, bool):
        raise ConfigError(f"{origin}: {where} must be {_type_name(expected)}, got {value!r}")
    if not isinstance(value, ok_types):
        raise ConfigError(f"{origin}: {where} must be {_type_name(expected)}, got {value!r}")


def parse_value(text: str):
    """A command-line override value, read as YAML (numbers, booleans, lists, dicts)."""
    return yaml.safe_load(text)


def apply_overrides(config: dict, overrides, origin="command line") -> dict:
    """Apply `key.sub=value` overrides (values read as YAML)."""
    config = copy.deepcopy(config)
    for item in overrides or []:
        if "=" not in item:
            raise ConfigError(f"{origin}: override {item!r} must look like key=value")
        key, text = item.split("=", 1)
        parts = key.strip().split(".")
        node = config
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(f"{origin}: override {key!r}: {part!r} is not a mapping")
        node[parts[-1]] = parse_value(text)
    return config


def load_config(path, overrides=None) -> dict:
    """Read, override and validate a config file; returns the resolved dict."""
    path = Path(path)
    raw = read_yaml(path, "config", missing_error=ConfigError, invalid_error=ConfigError)
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: a config must be a mapping of keys, got {type(raw).__name__}")
    config = apply_overrides(raw, overrides, origin=str(path))
    return validate_config(config, origin=str(path))


def validate_config(config: dict, origin="config") -> dict:
    """Check keys and types, fill defaults; errors name the key and `origin`."""
    for key in config:
        if key not in TOP_LEVEL:
            raise ConfigError(f"{origin}: unknown key {key!r}; known: {', '.join(TOP_LEVEL)}")
    for key in ("env_id", "algo", "total_timesteps", "model_kwargs"):
        if key not in config:
            raise ConfigError(f"{origin}: missing key {key!r}")
    resolved: dict[str, Any] = copy.deepcopy(DEFAULTS)
    resolved.update(copy.deepcopy(config))
    for key, expected in TOP_LEVEL.items():
        _check_type(resolved[key], expected, key, origin)
    if resolved["algo"] not in ALGOS:
        raise ConfigError(f"{origin}: algo must be one of {', '.join(ALGOS)}, got {resolved['algo']!r}")
    for key in ("n_envs", "total_timesteps", "checkpoint_freq", "torch_threads"):
        if resolved[key] < 1:
            raise ConfigError(f"{origin}: {key} must be >= 1, got {resolved[key]!r}")
    ev: dict[str, Any] = {**DEFAULTS["eval"], **resolved["eval"]}
    for key, value in ev.items():
        if key not in EVAL_KEYS:
            raise ConfigError(f"{origin}: unknown key 'eval.{key}'; known: {', '.join(EVAL_KEYS)}")
        _check_type(value, EVAL_KEYS[key], f"eval.{key}", origin)
    resolved["eval"] = ev
    norm = resolved["normalize"]
    if norm is True:
        resolved["normalize"] = norm = {}
    if isinstance(norm, dict):
        for key, value in norm.items():
            if key not in NORMALIZE_KEYS:
                raise ConfigError(f"{origin}: unknown key 'normalize.{key}'; known: {', '.join(NORMALIZE_KEYS)}")
            _check_type(value, NORMALIZE_KEYS[key], f"normalize.{key}", origin)
    _validate_model_kwargs(resolved["algo"], resolved["model_kwargs"], origin)
    _validate_env(resolved, origin)
    return resolved


def _non_negative_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and value >= 0


def _validate_model_kwargs(algo: str, kwargs: dict, origin: str) -> None:
    cls = algo_class(algo)
    sb3_class = cls.__base__ if algo in EXTRA_MODEL_KEYS else cls  # SmoothPPO -> PPO's own arguments
    params = set(inspect.signature(sb3_class.__init__).parameters) | set(EXTRA_MODEL_KEYS.get(algo, ()))
    for key in kwargs:
        if key in ("env", "seed", "tensorboard_log", "verbose", "device", "_init_setup_model"):
            raise ConfigError(f"{origin}: model_kwargs.{key} is set by the trainer, remove it")
        if key not in params:
            raise ConfigError(f"{origin}: unknown key 'model_kwargs.{key}' for {sb3_class.__name__}")
    smooth = kwargs.get("temporal_smoothness", 0.0)
    values = smooth if isinstance(smooth, list) else [smooth]
    if not values or not all(_non_negative_number(v) for v in values):
        raise ConfigError(f"{origin}: model_kwargs.temporal_smoothness must be a number >= 0 or a list of them "
                          f"(one per action dimension), got {smooth!r}")
    if "policy" not in kwargs:
        raise ConfigError(f"{origin}: missing key 'model_kwargs.policy' (e.g. MlpPolicy)")
    pk = kwargs.get("policy_kwargs", {})
    if not isinstance(pk, dict):
        raise ConfigError(f"{origin}: model_kwargs.policy_kwargs must be a mapping, got {pk!r}")
    act = pk.get("activation_fn")
    if act is not None and act not in ACTIVATIONS:
        raise ConfigError(f"{origin}: model_kwargs.policy_kwargs.activation_fn must be one of "
                          f"{', '.join(ACTIVATIONS)}, got {act!r}")
    noise = kwargs.get("action_noise")
    if noise is not None:
        if (not isinstance(noise, dict) or noise.get("type") != "normal" or set(noise) - {"type", "sigma"}
                or not isinstance(noise.get("sigma", 0.1), (int, float))):
            raise ConfigError(f"{origin}: model_kwargs.action_noise must be {{type: normal, sigma: S}}, got {noise!r}")
    for key in SCHEDULE_KEYS:
        value = kwargs.get(key)
        if isinstance(value, dict):
            ends = value.get("linear")
            if (set(value) != {"linear"} or not isinstance(ends, list) or len(ends) != 2
                    or not all(_non_negative_number(v) for v in ends)):
                raise ConfigError(f"{origin}: model_kwargs.{key} must be a number or {{linear: [start, end]}} "
                                  f"with start, end >= 0, got {value!r}")
    for key, value in kwargs.items():
        if isinstance(value, str) and ("lambda" in value or "(" in value):
            raise ConfigError(f"{origin}: model_kwargs.{key} looks like Python code; use plain values")


def _validate_env(resolved: dict, origin: str) -> None:
    import gymnasium as gym

    import vts_rl  # noqa: F401  (registers the ids)

    env_id = resolved["env_id"]
    if env_id not in gym.registry:
        raise ConfigError(f"{origin}: env_id {env_id!r} is not registered")
    from ..envs.config import EnvConfig

    spec = gym.spec(env_id)
    for where, kwargs in (("env_kwargs", resolved["env_kwargs"]), ("eval.env_kwargs", resolved["eval"]["env_kwargs"])):
        merged = {**spec.kwargs, **resolved["env_kwargs"], **(kwargs if where != "env_kwargs" else {})}
        try:
            EnvConfig.from_kwargs(**merged)
        except ValueError as exc:
            raise ConfigError(f"{origin}: {where}: {exc}") from None


def build_model_kwargs(resolved: dict) -> dict:
    """model_kwargs with YAML names turned into the objects SB3 expects."""
    import numpy as np
    import torch.nn as nn

    kwargs = copy.deepcopy(resolved["model_kwargs"])
    pk = kwargs.get("policy_kwargs")
    if pk and "activation_fn" in pk:
        pk["activation_fn"] = getattr(nn, ACTIVATIONS[pk["activation_fn"]])
    for key in SCHEDULE_KEYS:
        if isinstance(kwargs.get(key), dict):
            from stable_baselines3.common.utils import LinearSchedule

            start, end = kwargs[key]["linear"]
            kwargs[key] = LinearSchedule(float(start), float(end), 1.0)
    noise = kwargs.pop("action_noise", None)
    if noise is not None:
        import gymnasium as gym
        from stable_baselines3.common.noise import NormalActionNoise

        dim = 1 if gym.spec(resolved["env_id"]).kwargs.get("mode") == "stiffness" else 2
        kwargs["action_noise"] = NormalActionNoise(np.zeros(dim), np.full(dim, float(noise.get("sigma", 0.1))))
    return kwargs
