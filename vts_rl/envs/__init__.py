"""Gymnasium environments of the VTS benchmark and their registration."""

from .config import MAX_EPISODE_STEPS, MODES, EnvConfig
from .scenarios import SCENARIOS
from .vts_env import VTSEnv

# v1's preview: the reference angle at V1_PREVIEW["preview_steps"] times evenly spaced over the next
# V1_PREVIEW["preview_horizon_s"] seconds (v0: 5 angles over 0.1 s). To be set by the measurement of
# studies/preview_horizon/run.py (its rule is stated there); until its results land this is the middle of
# the MPC baselines' horizons (0.25-1 s), not a measured choice.
V1_PREVIEW = {"preview_steps": 10, "preview_horizon_s": 0.5}
VERSION_KWARGS = {"v0": {}, "v1": V1_PREVIEW}
ENV_IDS = {f"vts_rl/{name}-{version}": mode for version in VERSION_KWARGS
           for name, mode in (("VTS", "full"), ("VTSStiffness", "stiffness"), ("VTSResidual", "residual"))}


def register_envs() -> None:
    """Register every id (idempotent); called on `import vts_rl`."""
    import warnings

    import gymnasium as gym

    # gym.make warns that a v0 id "is out of date" once v1 exists; here v1 is another observation, not a
    # fix: the v0 ids stay the benchmark's and the shipped agents' (only this message is silenced)
    warnings.filterwarnings("ignore", message=r".*The environment vts_rl/VTS[A-Za-z]*-v0 is out of date",
                            category=DeprecationWarning)
    for env_id, mode in ENV_IDS.items():
        if env_id in gym.registry:
            continue
        version = env_id.rsplit("-", 1)[1]
        gym.register(id=env_id, entry_point="vts_rl.envs.vts_env:VTSEnv",
                     vector_entry_point="vts_rl.envs.vector:VTSVectorEnv",
                     max_episode_steps=MAX_EPISODE_STEPS, kwargs={"mode": mode, **VERSION_KWARGS[version]})


__all__ = ["VTSEnv", "EnvConfig", "SCENARIOS", "MODES", "ENV_IDS", "V1_PREVIEW", "register_envs"]
