"""The one place actions are encoded and decoded: stiffness [Nm/rad] <-> action in [-1, 1].

Compiled scalar functions that also work on numpy arrays (the env kernel calls them per copy,
the baseline on whole batches).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..typing_aliases import ArrayLike, FloatOrArray


@njit(cache=True, inline="always")
def stiffness_from_action(a: FloatOrArray, k_min: float, k_max: float) -> FloatOrArray:
    """Stiffness command [Nm/rad] of an action a in [-1, 1]: k_min + (a + 1)/2 (k_max - k_min)."""
    return k_min + 0.5 * (a + 1.0) * (k_max - k_min)


def action_from_stiffness(k_nm_per_rad: ArrayLike, k_min: float, k_max: float) -> np.ndarray:
    """The action in [-1, 1] that commands stiffness k [Nm/rad] (clipped), numpy: the inverse of
    `stiffness_from_action`."""
    return np.clip(2.0 * (np.asarray(k_nm_per_rad, dtype=float) - k_min) / (k_max - k_min) - 1.0, -1.0, 1.0)


@njit(cache=True, inline="always")
def stiffness_from_residual_action(a: FloatOrArray, law_nm_per_rad: FloatOrArray, residual_range_nm_per_rad: float,
                                   k_min: float, k_max: float) -> FloatOrArray:
    """Stiffness command [Nm/rad] of a residual action a in [-1, 1]: the law's stiffness (raised to k_min)
    plus a * residual_range, clipped to [k_min, k_max] (what the env kernel commands)."""
    return np.minimum(np.maximum(np.maximum(law_nm_per_rad, k_min) + a * residual_range_nm_per_rad, k_min), k_max)


def residual_stiffness_action(k_nm_per_rad: ArrayLike, law_nm_per_rad: ArrayLike,
                              residual_range_nm_per_rad: float) -> np.ndarray:
    """The residual action that turns the env's law stiffness into k [Nm/rad] (clipped to [-1, 1]):
    the inverse of `stiffness_from_residual_action` where nothing clips."""
    return np.clip((np.asarray(k_nm_per_rad, dtype=float) - law_nm_per_rad) / residual_range_nm_per_rad, -1.0, 1.0)
