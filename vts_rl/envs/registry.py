"""The registered ids: one per task and version, and their lookups."""

from types import MappingProxyType
from typing import Any

from .config import MAX_EPISODE_STEPS

# v1 differs from v0 only in its default preview: 10 angles over 0.5 s (v0: 5 over 0.1 s). Chosen by
# measurement on validation references (studies/distillation/README.md, "Full-task students of the
# torque-rate teachers", where the numbers and seeds are): the full-task clone of the MPC teacher tracks
# with either preview and spends less energy with 0.5 s. Both stay arguments of either version.
V1_PREVIEW = MappingProxyType({"preview_steps": 10, "preview_horizon_s": 0.5})
ENV_VERSIONS = MappingProxyType({"v0": MappingProxyType({}), "v1": V1_PREVIEW})  # version -> registry kwargs
_TASKS = {"VTS": "full", "VTSStiffness": "stiffness", "VTSResidual": "residual"}
ENV_IDS = MappingProxyType({f"vts_rl/{task}-{version}": mode
                            for version in ENV_VERSIONS for task, mode in _TASKS.items()})  # id -> mode


def env_version_kwargs(env_id: str) -> dict[str, Any]:
    """The registry kwargs an id adds to its task's mode (v1: its preview), e.g. for docs and tests."""
    return dict(ENV_VERSIONS[env_id.rsplit("-", 1)[1]])


def registered_spec(env_id: str) -> Any:
    """`gym.spec(env_id)` without Gymnasium's "a newer version exists" warning, for the package's own
    lookups: the baselines, the optimum and the shipped v0 agents act in v0 ids on purpose. Pass the
    spec to `gym.make` for the same reason. Unknown ids get Gymnasium's own error.

    :param env_id: a registered id, e.g. "vts_rl/VTS-v0"
    """
    import gymnasium as gym

    return gym.registry.get(env_id) or gym.spec(env_id)


def register_envs() -> None:
    """Register every id (idempotent); called on `import vts_rl`."""
    import gymnasium as gym

    for env_id, mode in ENV_IDS.items():
        if env_id in gym.registry:
            continue
        gym.register(id=env_id, entry_point="vts_rl.envs.vts_env:VTSEnv",
                     vector_entry_point="vts_rl.envs.vector:VTSVectorEnv",
                     max_episode_steps=MAX_EPISODE_STEPS, kwargs={"mode": mode, **env_version_kwargs(env_id)})

