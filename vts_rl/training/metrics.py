"""Per-episode benchmark scalars for TensorBoard, recorded during training.

For every finished training episode: RMS tracking error [deg], motion,
setting and stiffness-change energy [J], and mean stiffness [Nm/rad], under
`vts/` (averaged over the episodes that end between two log dumps).
"""

from __future__ import annotations

import math

import numpy as np

FIELDS = ("tracking_error_rad", "motion_energy_j", "setting_energy_j", "stiffness_work_j", "stiffness_nm_per_rad")


def _base():
    from stable_baselines3.common.callbacks import BaseCallback

    return BaseCallback


class EpisodeMetricsCallback(_base()):  # type: ignore[misc]  # SB3 imported lazily
    def __init__(self, n_envs: int) -> None:
        super().__init__()
        self._sums = np.zeros((n_envs, len(FIELDS)))
        self._steps = np.zeros(n_envs, dtype=np.int64)

    def get_state(self) -> dict[str, np.ndarray]:
        return {"sums": self._sums.copy(), "steps": self._steps.copy()}

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        self._sums = state["sums"].copy()
        self._steps = state["steps"].copy()

    def _on_step(self) -> bool:
        infos = self.locals["infos"]
        dones = self.locals["dones"]
        for i, info in enumerate(infos):
            err = info["tracking_error_rad"]
            self._sums[i] += (err * err, info["motion_energy_j"], info["setting_energy_j"],
                              info["stiffness_work_j"], info["stiffness_nm_per_rad"])
            self._steps[i] += 1
            if dones[i]:
                n = max(int(self._steps[i]), 1)
                s = self._sums[i]
                self.logger.record_mean("vts/rms_tracking_error_deg", math.degrees(math.sqrt(s[0] / n)))
                self.logger.record_mean("vts/motion_energy_j", s[1])
                self.logger.record_mean("vts/setting_energy_j", s[2])
                self.logger.record_mean("vts/stiffness_work_j", s[3])
                self.logger.record_mean("vts/total_energy_j", s[1] + s[2] + s[3])
                self.logger.record_mean("vts/mean_stiffness_nm_per_rad", s[4] / n)
                self.logger.record_mean("vts/episode_steps", n)
                self._sums[i] = 0.0
                self._steps[i] = 0
        return True
