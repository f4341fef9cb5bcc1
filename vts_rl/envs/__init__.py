"""Gymnasium environments of the VTS benchmark and their registration."""

from .config import MAX_EPISODE_STEPS, MODES, EnvConfig
from .scenarios import SCENARIOS
from .vts_env import VTSEnv

# One version: the preview (5 angles over 0.1 s by default) is an argument (`preview_steps`,
# `preview_horizon_s`). studies/preview_horizon measured whether a longer default pays: for students
# distilled from the oracle and from the MPC baseline it did not (README there), so there is no v1 with
# another observation. A changed default observation would be a new id here, v0 kept as it is.
ENV_IDS = {"vts_rl/VTS-v0": "full", "vts_rl/VTSStiffness-v0": "stiffness", "vts_rl/VTSResidual-v0": "residual"}


def register_envs() -> None:
    """Register every id (idempotent); called on `import vts_rl`."""
    import gymnasium as gym

    for env_id, mode in ENV_IDS.items():
        if env_id in gym.registry:
            continue
        gym.register(id=env_id, entry_point="vts_rl.envs.vts_env:VTSEnv",
                     vector_entry_point="vts_rl.envs.vector:VTSVectorEnv",
                     max_episode_steps=MAX_EPISODE_STEPS, kwargs={"mode": mode})


__all__ = ["VTSEnv", "EnvConfig", "SCENARIOS", "MODES", "ENV_IDS", "register_envs"]
