"""Hyperparameter search spaces per algorithm, as Optuna suggestions of SB3 keyword arguments.

Each sampler returns `key=value` overrides of a training config (the keys `vts-rl train` takes),
so a trial's config is the base config with those applied and validated, and the best trial's
config file trains unchanged with `vts-rl train`. Choices are categorical where SB3 users pick
from a few values (rl-baselines3-zoo's habit), log-uniform for learning rates.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import optuna


def _net(trial) -> list:
    width = trial.suggest_categorical("net_width", [64, 128, 256])
    return [width, width]


def sample_ppo(trial: optuna.Trial) -> dict[str, Any]:
    n_steps = trial.suggest_categorical("n_steps", [64, 128, 256, 512])
    return {
        "model_kwargs.learning_rate": {"linear": [trial.suggest_float("learning_rate", 1e-4, 1e-3, log=True), 0.0]},
        "model_kwargs.n_steps": n_steps,
        "model_kwargs.batch_size": trial.suggest_categorical("batch_size", [128, 256, 512, 1024]),
        "model_kwargs.n_epochs": trial.suggest_categorical("n_epochs", [3, 5, 10]),
        "model_kwargs.gamma": trial.suggest_categorical("gamma", [0.98, 0.99, 0.995]),
        "model_kwargs.gae_lambda": trial.suggest_categorical("gae_lambda", [0.9, 0.95, 0.98]),
        "model_kwargs.clip_range": trial.suggest_categorical("clip_range", [0.1, 0.2, 0.3]),
        "model_kwargs.policy_kwargs.net_arch": _net(trial),
        "model_kwargs.policy_kwargs.log_std_init": trial.suggest_float("log_std_init", -3.0, -0.5),
        "model_kwargs.temporal_smoothness": trial.suggest_categorical("temporal_smoothness", [0.0, 0.3, 1.0, 3.0]),
    }


def _off_policy(trial) -> dict:
    return {
        "model_kwargs.learning_rate": trial.suggest_float("learning_rate", 1e-4, 3e-3, log=True),
        "model_kwargs.batch_size": trial.suggest_categorical("batch_size", [128, 256, 512]),
        "model_kwargs.gamma": trial.suggest_categorical("gamma", [0.98, 0.99, 0.995]),
        "model_kwargs.tau": trial.suggest_categorical("tau", [0.005, 0.01, 0.02]),
        "model_kwargs.train_freq": trial.suggest_categorical("train_freq", [1, 4, 16]),
        "model_kwargs.gradient_steps": trial.suggest_categorical("gradient_steps", [1, 2, 4]),
        "model_kwargs.learning_starts": trial.suggest_categorical("learning_starts", [1000, 5000, 10000]),
        "model_kwargs.policy_kwargs.net_arch": _net(trial),
    }


def sample_sac(trial: optuna.Trial) -> dict[str, Any]:
    return _off_policy(trial)


def sample_td3(trial: optuna.Trial) -> dict[str, Any]:
    params = _off_policy(trial)
    params["model_kwargs.action_noise"] = {"type": "normal", "sigma": trial.suggest_categorical("noise_sigma",
                                                                                               [0.05, 0.1, 0.2])}
    return params


def sample_tqc(trial: optuna.Trial) -> dict[str, Any]:
    params = _off_policy(trial)
    params["model_kwargs.top_quantiles_to_drop_per_net"] = trial.suggest_categorical("top_quantiles_to_drop", [0, 2, 5])
    return params


SAMPLERS = {"ppo": sample_ppo, "sac": sample_sac, "td3": sample_td3, "tqc": sample_tqc}


def trial_overrides(trial: optuna.Trial, algo: str) -> list[str]:
    """The trial's suggestions as `key=value` override strings (values as JSON, which YAML reads)."""
    import json

    return [f"{key}={json.dumps(value)}" for key, value in SAMPLERS[algo](trial).items()]
