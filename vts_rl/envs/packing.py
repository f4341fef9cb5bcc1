"""The scalars of an `EnvConfig` that the compiled kernel reads, packed in C_* order."""

from __future__ import annotations

import numpy as np

from .config import REWARD_SHAPES, EnvConfig


def config_vector(config: EnvConfig) -> np.ndarray:
    """Scalars the step kernel reads, in C_* order."""
    p = config.params
    return np.array([
        p.torque_limit_nm, p.stiffness_min_nm_per_rad, p.stiffness_max_nm_per_rad,
        config.tracking_weight, config.energy_weight, config.tracking_scale_rad,
        config.energy_scale_w * config.period_s, config.max_link_angle_rad, config.max_torsion_rad,
        config.max_velocity_rad_per_s, config.termination_penalty, config.residual_torque_nm,
        config.residual_stiffness_nm_per_rad, config.dt_sub_s, config.period_s,
        float(REWARD_SHAPES.index(config.reward_shape)),
    ], dtype=np.float64)


(C_TAU_MAX, C_K_MIN, C_K_MAX, C_W_TRACK, C_W_ENERGY, C_TRACK_SCALE, C_ENERGY_SCALE, C_MAX_ANGLE,
 C_MAX_TORSION, C_MAX_VEL, C_PENALTY, C_RES_TAU, C_RES_K, C_DT_SUB, C_PERIOD, C_LOG_REWARD) = range(16)
