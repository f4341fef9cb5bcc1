"""Find a layer in a stack of wrappers: gymnasium's `.env`, stable-baselines3's `.venv`, `.unwrapped`.

One walk for every place that needs what sits under the wrappers (the env batch, the time limit,
VecNormalize statistics, the VecMonitor).
"""

from __future__ import annotations

from typing import Any, Callable

MAX_DEPTH = 50


def find_layer(env: Any, predicate: Callable[[Any], bool]) -> Any | None:
    """The first of `env` and the objects it wraps for which `predicate` holds, else None.

    :param env: a gymnasium env or vector env, an SB3 VecEnv, or a wrapper of either
    :param predicate: test applied to each layer, outermost first
    """
    layer = env
    for _ in range(MAX_DEPTH):
        if layer is None:
            return None
        if predicate(layer):
            return layer
        inner = getattr(layer, "venv", None)
        if inner is None:
            inner = getattr(layer, "env", None)
        if inner is None:
            unwrapped = getattr(layer, "unwrapped", None)
            inner = unwrapped if unwrapped is not layer else None
        layer = inner
    return None
