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
    init_from: runs/bc_stiffness          # optional: start from this agent's policy and observation statistics
                                          # (fine-tuning a distilled agent, `vts-rl distill`; same network)

`action_noise: {type: normal, sigma: 0.1}` inside model_kwargs builds SB3's
NormalActionNoise; `activation_fn: tanh` inside policy_kwargs names a torch
activation; `temporal_smoothness: [0.0, 1.0]` (PPO only) weights a penalty
on the policy mean's change between consecutive steps, per action dimension
(see `smooth_ppo.py`); `critic_warmup_steps: 500000` (PPO only) trains the value
function alone over the first env steps (fine-tuning a cloned policy, `init_from`);
`learning_rate: {linear: [0.0003, 0.0]}` (also `clip_range`) anneals
linearly from the first value at the start to the second at the end of
training (SB3's LinearSchedule). No Python in strings.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any, Iterable

import yaml

from ..algos import ALGO_MODULES, ALGOS, algo_class  # noqa: F401  (re-exported)
from ..envs.registry import registered_spec
from ..errors import UserError, check_number, is_number
from ..typing_aliases import PathLike
from ..yaml_files import read_yaml
from .model_kwargs import (
    RANGES,
    SPECIAL_KEYS,
    TRAINER_KEYS,
    check_by_annotation,
    check_policy_kwargs,
    check_range,
    init_annotations,
)

TOP_LEVEL: dict[str, Any] = {
    "env_id": str, "env_kwargs": dict, "algo": str, "n_envs": int, "total_timesteps": int, "seed": int,
    "normalize": (dict, bool), "eval": dict, "checkpoint_freq": int, "torch_threads": int, "model_kwargs": dict,
}
OPTIONAL: dict[str, Any] = {"init_from": str}  # keys without a default: absent unless given
DEFAULTS: dict[str, Any] = {"env_kwargs": {}, "n_envs": 1, "seed": 0, "normalize": False,
            "eval": {"freq": 10000, "episodes": 5, "env_kwargs": {}}, "checkpoint_freq": 10000,
            "torch_threads": 1}
# upper bounds that keep a typo from allocating the machine away (copies, threads)
UPPER = {"n_envs": 65536, "torch_threads": 1024}
EVAL_KEYS = {"freq": int, "episodes": int, "env_kwargs": dict}
NORMALIZE_KEYS = {"norm_obs": bool, "norm_reward": bool, "clip_obs": float, "clip_reward": float,
                  "gamma": float, "epsilon": float}
SCHEDULE_KEYS = ("learning_rate", "clip_range")  # may be {linear: [start, end]}
ACTIVATIONS = {"tanh": "Tanh", "relu": "ReLU", "elu": "ELU", "leaky_relu": "LeakyReLU", "gelu": "GELU",
               "silu": "SiLU"}


class ConfigError(UserError):
    """A bad config: the message names the file and the key."""


# keys this package adds to an algorithm's SB3 constructor kwargs
EXTRA_MODEL_KEYS = {"ppo": ("temporal_smoothness", "critic_warmup_steps")}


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


def parse_value(text: str) -> Any:
    """A command-line override value, read as YAML (numbers, booleans, lists, dicts)."""
    return yaml.safe_load(text)


def apply_overrides(config: dict[str, Any], overrides: Iterable[str],
                    origin: str = "command line") -> dict[str, Any]:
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
        try:
            node[parts[-1]] = parse_value(text)
        except yaml.YAMLError as exc:  # e.g. an unclosed list: one line, not the parser's traceback
            problem = getattr(exc, "problem", None) or type(exc).__name__
            raise ConfigError(f"{origin}: override {key.strip()!r}: value {text!r} is not valid YAML "
                              f"({problem})") from None
    return config


def load_config(path: PathLike, overrides: Iterable[str] | None = None) -> dict[str, Any]:
    """Read, override and validate a config file.

    :param path: the config YAML
    :param overrides: ``key.sub=value`` strings, values read as YAML
    :returns: the resolved config (defaults filled in)
    :raises ConfigError: one line naming the file, key and value
    """
    path = Path(path)
    raw = read_yaml(path, "config", error=ConfigError)
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: a config must be a mapping of keys, got {type(raw).__name__}")
    config = apply_overrides(raw, overrides or (), origin=str(path))
    return validate_config(config, origin=str(path))


def validate_config(config: dict[str, Any], origin: str = "config") -> dict[str, Any]:
    """Check keys, types and ranges (SB3's own signatures for model_kwargs) and fill defaults.

    :param config: the raw config mapping
    :param origin: what error messages name first (the file)
    :returns: the resolved config
    :raises ConfigError: one line naming `origin`, the key and the value
    """
    for key in config:
        if key not in TOP_LEVEL and key not in OPTIONAL:
            raise ConfigError(f"{origin}: unknown key {key!r}; known: {', '.join([*TOP_LEVEL, *OPTIONAL])}")
    for key in ("env_id", "algo", "total_timesteps", "model_kwargs"):
        if key not in config:
            raise ConfigError(f"{origin}: missing key {key!r}")
    resolved: dict[str, Any] = copy.deepcopy(DEFAULTS)
    resolved.update(copy.deepcopy(config))
    for key, expected in TOP_LEVEL.items():
        _check_type(resolved[key], expected, key, origin)
    if "init_from" in resolved:
        _check_type(resolved["init_from"], str, "init_from", origin)
        if resolved["algo"] != "ppo":
            raise ConfigError(f"{origin}: init_from starts from a distilled PPO policy; algo must be ppo, got "
                              f"{resolved['algo']!r}")
    if resolved["algo"] not in ALGOS:
        raise ConfigError(f"{origin}: algo must be one of {', '.join(ALGOS)}, got {resolved['algo']!r}")
    for key in ("n_envs", "total_timesteps", "checkpoint_freq", "torch_threads"):
        check_number(resolved[key], f"{origin}: {key}", integer=True, low=1, high=UPPER.get(key), error=ConfigError)
    check_number(resolved["seed"], f"{origin}: seed", integer=True, low=0, high=2**32 - 1, error=ConfigError)
    resolved["eval"] = _validate_eval(resolved["eval"], origin)
    resolved["normalize"] = _validate_normalize(resolved["normalize"], origin)
    action_dim = _validate_env(resolved, origin)
    _validate_model_kwargs(resolved["algo"], resolved["model_kwargs"], origin, action_dim, resolved["n_envs"])
    return resolved


def _validate_eval(section: dict, origin: str) -> dict:
    ev: dict[str, Any] = {**DEFAULTS["eval"], **section}
    for key, value in ev.items():
        if key not in EVAL_KEYS:
            raise ConfigError(f"{origin}: unknown key 'eval.{key}'; known: {', '.join(EVAL_KEYS)}")
        _check_type(value, EVAL_KEYS[key], f"eval.{key}", origin)
    for key in ("freq", "episodes"):
        check_number(ev[key], f"{origin}: eval.{key}", integer=True, low=1, error=ConfigError)
    return ev


# bounds of the VecNormalize arguments: (low, low_open, high)
NORMALIZE_RANGES = {"clip_obs": (0, True, None), "clip_reward": (0, True, None), "gamma": (0, False, 1),
                    "epsilon": (0, True, None)}


def _validate_normalize(norm, origin: str):
    if norm is True:
        norm = {}
    if isinstance(norm, dict):
        for key, value in norm.items():
            if key not in NORMALIZE_KEYS:
                raise ConfigError(f"{origin}: unknown key 'normalize.{key}'; known: {', '.join(NORMALIZE_KEYS)}")
            _check_type(value, NORMALIZE_KEYS[key], f"normalize.{key}", origin)
            if key in NORMALIZE_RANGES:
                low, low_open, high = NORMALIZE_RANGES[key]
                check_number(value, f"{origin}: normalize.{key}", low=low, low_open=low_open, high=high,
                             error=ConfigError)
    return norm


def _non_negative_number(value) -> bool:
    return is_number(value) and math.isfinite(value) and value >= 0


def _validate_model_kwargs(algo: str, kwargs: dict, origin: str, action_dim: int, n_envs: int) -> None:
    cls = algo_class(algo)
    sb3_class: Any = cls.__base__ if algo in EXTRA_MODEL_KEYS else cls  # SmoothPPO -> PPO's own arguments
    params = init_annotations(sb3_class)
    for key, value in kwargs.items():
        where = f"{origin}: model_kwargs.{key}"
        if key in TRAINER_KEYS:
            raise ConfigError(f"{where} is set by the trainer, remove it")
        if key not in params and key not in EXTRA_MODEL_KEYS.get(algo, ()):
            raise ConfigError(f"{origin}: unknown key 'model_kwargs.{key}' for {sb3_class.__name__}")
        if isinstance(value, str) and ("lambda" in value or "(" in value):
            raise ConfigError(f"{where} looks like Python code; use plain values, got {value!r}")
        if key in SPECIAL_KEYS or (key in SCHEDULE_KEYS and isinstance(value, dict)):
            continue
        check_by_annotation(key, value, params[key], where, ConfigError)
        check_range(key, value, RANGES, where, ConfigError)
    if kwargs.get("policy") != "MlpPolicy":
        raise ConfigError(f"{origin}: model_kwargs.policy must be MlpPolicy (the observation is a vector), "
                          f"got {kwargs.get('policy')!r}")
    pk = kwargs.get("policy_kwargs", {})
    if not isinstance(pk, dict):
        raise ConfigError(f"{origin}: model_kwargs.policy_kwargs must be a mapping, got {pk!r}")
    check_policy_kwargs(sb3_class.policy_aliases["MlpPolicy"], pk, f"{origin}: model_kwargs.policy_kwargs",
                        ConfigError, tuple(ACTIVATIONS))
    _validate_per_action(kwargs, origin, algo, action_dim)
    _validate_critic_warmup(kwargs, origin)
    _validate_schedules(kwargs, origin)
    _validate_sizes(algo, kwargs, origin, n_envs)


def _per_action(value, dim: int) -> bool:
    values = value if isinstance(value, list) else [value]
    return len(values) in ((1, dim) if isinstance(value, list) else (1,)) and all(
        _non_negative_number(v) for v in values)


def _validate_critic_warmup(kwargs: dict, origin: str) -> None:
    warmup = kwargs.get("critic_warmup_steps", 0)
    if isinstance(warmup, bool) or not isinstance(warmup, int) or warmup < 0:
        raise ConfigError(f"{origin}: model_kwargs.critic_warmup_steps must be a whole number of env steps >= 0, "
                          f"got {warmup!r}")


def _validate_per_action(kwargs: dict, origin: str, algo: str, action_dim: int) -> None:
    smooth = kwargs.get("temporal_smoothness", 0.0)
    if not _per_action(smooth, action_dim):
        raise ConfigError(f"{origin}: model_kwargs.temporal_smoothness must be a number >= 0 or a list of "
                          f"{action_dim} (one per action dimension), got {smooth!r}")
    noise = kwargs.get("action_noise")
    if noise is not None:
        if algo == "ppo":
            raise ConfigError(f"{origin}: model_kwargs.action_noise is for off-policy algorithms, not ppo")
        if not isinstance(noise, dict) or noise.get("type") != "normal" or set(noise) - {"type", "sigma"}:
            raise ConfigError(f"{origin}: model_kwargs.action_noise must be {{type: normal, sigma: S}}, got {noise!r}")
        if not _per_action(noise.get("sigma", 0.1), action_dim):
            raise ConfigError(f"{origin}: model_kwargs.action_noise.sigma must be a finite number >= 0 or a list of "
                              f"{action_dim}, got {noise.get('sigma')!r}")


def _validate_schedules(kwargs: dict, origin: str) -> None:
    for key in SCHEDULE_KEYS:
        value = kwargs.get(key)
        if isinstance(value, dict):
            ends = value.get("linear")
            if (set(value) != {"linear"} or not isinstance(ends, list) or len(ends) != 2
                    or not all(_non_negative_number(v) for v in ends) or ends[0] <= 0):
                raise ConfigError(f"{origin}: model_kwargs.{key} must be a number or {{linear: [start, end]}} "
                                  f"with start > 0 and end >= 0, got {value!r}")


def _validate_sizes(algo: str, kwargs: dict, origin: str, n_envs: int) -> None:
    """What SB3 asserts about sizes, said before anything is built."""
    if algo == "ppo":
        if kwargs.get("batch_size", 64) < 2:
            raise ConfigError(f"{origin}: model_kwargs.batch_size must be >= 2 for ppo, got {kwargs['batch_size']!r}")
        if kwargs.get("n_steps", 2048) * n_envs < 2:
            raise ConfigError(f"{origin}: model_kwargs.n_steps x n_envs must be >= 2, got {kwargs.get('n_steps')} x "
                              f"{n_envs}")
    ent = kwargs.get("ent_coef")
    if isinstance(ent, str) and algo in ("sac", "tqc") and not (
            ent == "auto" or (ent.startswith("auto_") and _is_float(ent[5:]) and float(ent[5:]) > 0)):
        raise ConfigError(f"{origin}: model_kwargs.ent_coef must be a number >= 0, 'auto' or 'auto_X' (X > 0), "
                          f"got {ent!r}")
    target = kwargs.get("target_entropy")
    if isinstance(target, str) and target != "auto":
        raise ConfigError(f"{origin}: model_kwargs.target_entropy must be a number or 'auto', got {target!r}")
    freq = kwargs.get("train_freq")
    if isinstance(freq, list) and not (len(freq) == 2 and isinstance(freq[0], int) and not isinstance(freq[0], bool)
                                       and freq[0] >= 1 and freq[1] in ("step", "episode")):
        raise ConfigError(f"{origin}: model_kwargs.train_freq must be an integer >= 1 or [N, step|episode], "
                          f"got {freq!r}")
    if isinstance(freq, int) and freq < 1:
        raise ConfigError(f"{origin}: model_kwargs.train_freq must be >= 1, got {freq!r}")


def _is_float(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def action_dim(resolved: dict) -> int:
    """Action dimension of the config's env (1 for the stiffness task, 2 otherwise)."""
    from ..envs.config import EnvConfig

    return EnvConfig.from_kwargs(**{**registered_spec(resolved["env_id"]).kwargs, **resolved["env_kwargs"]}).action_dim


def _validate_env(resolved: dict, origin: str) -> int:
    import gymnasium as gym

    import vts_rl  # noqa: F401  (registers the ids)

    env_id = resolved["env_id"]
    if env_id not in gym.registry:
        raise ConfigError(f"{origin}: env_id {env_id!r} is not registered")
    from ..envs.config import EnvConfig

    spec = registered_spec(env_id)
    for where, kwargs in (("env_kwargs", resolved["env_kwargs"]), ("eval.env_kwargs", resolved["eval"]["env_kwargs"])):
        merged = {**spec.kwargs, **resolved["env_kwargs"], **(kwargs if where != "env_kwargs" else {})}
        try:
            EnvConfig.from_kwargs(**merged)
        except UserError as exc:
            raise ConfigError(f"{origin}: {where}: {exc}") from None
    return action_dim(resolved)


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
        from stable_baselines3.common.noise import NormalActionNoise

        dim = action_dim(resolved)
        sigma = np.broadcast_to(np.asarray(noise.get("sigma", 0.1), dtype=float), (dim,)).copy()
        kwargs["action_noise"] = NormalActionNoise(np.zeros(dim), sigma)
    return kwargs
