"""The one place actions are encoded and decoded: stiffness [Nm/rad] <-> action in [-1, 1].

Compiled scalar functions that also work on numpy arrays (the env kernel calls them per copy,
the baseline on whole batches).
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def stiffness_from_action(a, k_min, k_max):
    """Stiffness command [Nm/rad] of an action a in [-1, 1]: k_min + (a + 1)/2 (k_max - k_min)."""
    return k_min + 0.5 * (a + 1.0) * (k_max - k_min)


def action_from_stiffness(k_nm_per_rad, k_min, k_max):
    """The action in [-1, 1] that commands stiffness k [Nm/rad] (clipped), numpy: the inverse of
    `stiffness_from_action`."""
    import numpy as np

    return np.clip(2.0 * (np.asarray(k_nm_per_rad, dtype=float) - k_min) / (k_max - k_min) - 1.0, -1.0, 1.0)


def residual_stiffness_action(k_nm_per_rad, law_nm_per_rad, residual_range_nm_per_rad):
    """The residual action that turns the env's law stiffness into k [Nm/rad] (clipped to [-1, 1]):
    the inverse of the kernel's k = law + a * residual_stiffness_nm_per_rad."""
    import numpy as np

    return np.clip((np.asarray(k_nm_per_rad, dtype=float) - law_nm_per_rad) / residual_range_nm_per_rad, -1.0, 1.0)
