"""A model-based teacher's advice in the student's own task: its physical commands as that task's actions.

A baseline's `ControllerPolicy` already speaks every task for the laws: in the stiffness and residual
tasks the env's own torque law is the baseline's, so only its stiffness command becomes an action. The
MPC plans torque and stiffness together, and its torque is not the env's law, so in those tasks:

- stiffness task: the action commands the MPC's stiffness; the env's feedback-linearization law sends
  the torque. The label is the MPC's stiffness advice from the visited state, not a plan of the
  closed loop it then runs in (the MPC assumed its own torque).
- residual task: the stiffness offset from the env's law that gives the MPC's stiffness, and the
  residual torque that turns the env's torque law (computed here as the env computes it: the same
  feedback linearization, friction compensation and stiffness-rate terms) into the MPC's torque, each
  clipped to the task's residual range (`residual_torque_nm`, `residual_stiffness_nm_per_rad`). Where
  nothing clips, the residual task run by this teacher is the MPC's own closed loop.
- full task: the MPC's own policy.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..baselines import ControllerPolicy, FeedbackLinearizationController, find_batch
from ..envs.actions import residual_stiffness_action, stiffness_from_residual_action


class TaskTeacher(ControllerPolicy):
    """A controller that commands torque and stiffness, advising in any of the three tasks.

    :param env: a vts_rl env (wrapped or not), native vector env or SB3 VecEnv, any mode
    :param controller: the teacher (e.g. `mpc.MPCController`); its torque is its own, not the env's law
    """

    def __init__(self, env: Any, controller: Any) -> None:
        super().__init__(env, controller)
        config = find_batch(env).config
        # the env's own torque law (residual task): what the kernel adds the residual torque to
        self.env_law = FeedbackLinearizationController(config.params, config.period_s, "antiresonance",
                                                       config.friction_mode, config.baseline_dk_terms,
                                                       plant_friction=config.friction)

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, None]:
        if self.config.mode != "residual":
            return super().predict(observation, state, episode_start, deterministic)
        obs = np.asarray(observation)
        single = obs.ndim == 1
        p, cfg = self.params, self.config
        inputs = self.inputs()
        k_cmd = self.controller.stiffness_command(inputs)
        tau = self.controller.torque(inputs, k_cmd)
        offset = residual_stiffness_action(k_cmd, inputs.residual_law_nm_per_rad,
                                           cfg.residual_stiffness_nm_per_rad).astype(np.float32)
        # the stiffness the env commands from that (float32) offset
        k_sent = stiffness_from_residual_action(offset.astype(np.float64), inputs.residual_law_nm_per_rad,
                                                cfg.residual_stiffness_nm_per_rad, p.stiffness_min_nm_per_rad,
                                                p.stiffness_max_nm_per_rad)
        tau_law = self.env_law.torque(inputs, k_sent)
        a_tau = np.clip((tau - tau_law) / cfg.residual_torque_nm, -1.0, 1.0)
        action = np.stack([a_tau, offset], axis=-1).astype(np.float32)
        return (action[0] if single else action), state


def mpc_teacher(name: str, env: Any, **overrides: Any) -> TaskTeacher:
    """The MPC baseline `name` (`methods.MPC_METHODS`) advising in `env`'s task.

    :param overrides: `MPCSettings` fields that differ from the baseline's (studies of other teachers)
    """
    from ..methods import MPC_METHODS
    from ..mpc import MPCController, MPCSettings

    return TaskTeacher(env, MPCController.for_env(env, MPCSettings(**{**MPC_METHODS[name], **overrides})))


__all__ = ["TaskTeacher", "mpc_teacher"]
