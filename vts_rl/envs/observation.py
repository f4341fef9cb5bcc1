"""The observation layout, written once: what each entry is, its unit and its scale.

obs = value / scale, clipped to [-OBS_CLIP, OBS_CLIP]; the stiffness entry is (k - k_mid) / k_half.
The table in `VTSEnv`'s docstring lists the same rows.
"""

from __future__ import annotations

OBS_CLIP = 10.0
ANGLE_SCALE_RAD = 0.5
VELOCITY_SCALE_RAD_PER_S = 5.0
ERROR_SCALE_RAD = 0.05
REF_SCALES = (0.5, 5.0, 50.0, 500.0, 5000.0)  # q_d and derivatives 1-4 [rad/s^n]
FREQ_OFFSET_HZ, FREQ_SCALE_HZ = 2.0, 2.0
O_Q_O, O_DQ_O, O_Q_I, O_DQ_I, O_K, O_ERR, O_REF = 0, 1, 2, 3, 4, 5, 6  # O_REF..O_REF+4: q_d..d4q_d
O_PREVIEW = 11
