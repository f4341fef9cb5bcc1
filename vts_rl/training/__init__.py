"""Training from YAML configs (stable-baselines3 PPO, SAC, TD3) with checkpoints and resume."""

from .config import ConfigError, load_config, validate_config
from .runner import Interrupted, train
from .smooth_ppo import SmoothPPO

__all__ = ["ConfigError", "load_config", "validate_config", "train", "Interrupted", "SmoothPPO"]
