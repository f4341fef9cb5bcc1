"""Named scenarios: presets of env arguments (plain dicts of `EnvConfig` keywords), merged under
the explicit arguments by `EnvConfig.from_kwargs`."""

from __future__ import annotations

import math
from typing import Any

SCENARIOS: dict[str, dict[str, Any]] = {
    "nominal": {},
    "friction": {"friction": True},
    "mismatch": {"mismatch": {"pendulum_mass": 0.2, "pendulum_inertia": 0.2,
                              "spring_stiffness": 0.1, "drive_inertia": 0.1}},
    "noise": {"sensor_noise": {"angle_rad": math.radians(0.05), "velocity_rad_per_s": 0.02}},
    "delay": {"action_delay_steps": 1},
    "weak_motor": {"params": {"torque_limit_nm": 60.0}},
    "slow_bearing": {"params": {"bearing_speed_max_m_per_s": 0.02}},
    # domain randomization over the robustness ladders' perturbations that vary per episode: drive friction
    # 0-150 % of Table I, every plant parameter up to 30 % off the model, the noise scenario's sensor noise
    "randomized": {"friction": True, "friction_scale_range": [0.0, 1.5],
                   "mismatch": {"pendulum_mass": 0.3, "pendulum_inertia": 0.3, "spring_stiffness": 0.3,
                                "drive_inertia": 0.3},
                   "sensor_noise": {"angle_rad": math.radians(0.05), "velocity_rad_per_s": 0.02}},
    "wide_band": {"reference_family": {"kinds": ["sine", "multisine", "chirp", "steps"],
                                       "frequency_hz": [0.5, 3.5], "amplitude_deg": [5.0, 15.0]}},
    # the agents-with-preview issue's training family: wide_band's kinds plus random Fourier series (1-6
    # harmonics, the shape of periodic motions such as gait), amplitudes over the range the test sets use
    # (3-20 deg); the band stays 0.5-3.5 Hz so that the out-of-distribution references (an octave outside
    # it) stay outside. Chosen from the issue's text and the test sets' declared ranges, not from any result.
    "broad_band": {"reference_family": {"kinds": ["sine", "multisine", "chirp", "steps", "fourier"],
                                        "frequency_hz": [0.5, 3.5], "amplitude_deg": [3.0, 20.0]}},
}
MISMATCH_KEYS = ("pendulum_mass", "pendulum_inertia", "spring_stiffness", "drive_inertia")
NOISE_KEYS = ("angle_rad", "velocity_rad_per_s")
