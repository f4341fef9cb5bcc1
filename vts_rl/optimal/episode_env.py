"""The env an optimal-control problem is posed on and replayed in: `vts_rl/VTS-v0` with the problem's
reference, rate, horizon, scenario and parameters."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..envs.registry import registered_spec
from ..params import VTSParams

if TYPE_CHECKING:
    import gymnasium as gym

    from ..references import Reference

ENV_ID = "vts_rl/VTS-v0"


def make_env(reference: dict[str, Any] | Reference, duration_s: float, control_hz: float,
             env_kwargs: dict[str, Any] | None, params: VTSParams | dict[str, Any] | None, **extra: Any) -> gym.Env:
    """The `vts_rl/VTS-v0` env of this problem (the plant the solution is replayed in)."""
    import gymnasium as gym

    import vts_rl  # noqa: F401  (registers the ids)

    kwargs = dict(env_kwargs or {})
    if params is not None:
        kwargs["params"] = params
    kwargs.update(extra)
    steps = int(round(duration_s * control_hz))
    return gym.make(registered_spec(ENV_ID), reference=reference, control_hz=control_hz, max_episode_steps=steps,
                    **kwargs)
