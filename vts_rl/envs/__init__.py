"""Gymnasium environments of the VTS benchmark and their registration."""

from .config import MAX_EPISODE_STEPS, MODES, EnvConfig
from .registry import ENV_IDS, ENV_VERSIONS, V1_PREVIEW, env_version_kwargs, register_envs, registered_spec
from .scenarios import SCENARIOS
from .vts_env import VTSEnv

__all__ = ["VTSEnv", "EnvConfig", "SCENARIOS", "MODES", "MAX_EPISODE_STEPS", "ENV_IDS", "ENV_VERSIONS", "V1_PREVIEW",
           "env_version_kwargs", "register_envs", "registered_spec"]
