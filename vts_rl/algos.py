"""The algorithms a config may name, and the modules their classes live in (no heavy imports here:
the CLI's argument parser reads them)."""

from __future__ import annotations

from typing import Any

ALGOS = ("ppo", "sac", "td3", "tqc")
# where each algorithm's class lives (for configs, saved models and their detection)
ALGO_MODULES = {"ppo": "stable_baselines3.ppo", "sac": "stable_baselines3.sac", "td3": "stable_baselines3.td3",
                "tqc": "sb3_contrib.tqc"}


def algo_class(name: str) -> type[Any]:
    """The class that trains and loads `name`; PPO is `SmoothPPO`, which is SB3's PPO unless
    `model_kwargs.temporal_smoothness` is set; TQC is sb3-contrib's."""
    from sb3_contrib import TQC
    from stable_baselines3 import SAC, TD3

    from .training.smooth_ppo import SmoothPPO

    return {"ppo": SmoothPPO, "sac": SAC, "td3": TD3, "tqc": TQC}[name]
