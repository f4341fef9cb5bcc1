"""The single-copy gymnasium environment `vts_rl/VTS-v1` (and v0) and its task variants."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..errors import UserError
from .batch import VTSBatch
from .config import EnvConfig
from .kernel import INFO_FIELDS
from .observation import OBS_CLIP

if TYPE_CHECKING:
    from ..envs.batch import ControllerInputs
    from ..params import VTSParams
    from .render import Renderer



class VTSEnv(gym.Env):
    """
    ## Description

    A pendulum (Table I of Beckerle et al.) hangs from a torsion spring whose
    other end a geared motor turns: the extended VTS drive-train model,

        I_rp q_o'' + mgla sin(q_o) + k (q_o - q_i) = 0
        I_rm q_i'' - k (q_o - q_i) = tau_i  [- drive friction]

    q_o = 0 is straight down. A second actuator moves the spring's counter
    bearing and so sets the stiffness k between 50 and 350 Nm/rad, at a
    bounded speed. The task: make the link angle q_o track a reference q_d(t)
    with as little energy as possible. The ideal stiff actuator needs 15 W for
    a 10 deg, 2 Hz sine; a drive tuned to the antiresonance needs < 0.1 W.

    Task variants (registered ids, each in two versions that differ only in the default preview,
    see Version History):

    | id | mode | the agent commands |
    |----|------|--------------------|
    | `vts_rl/VTS-v1` | `full` | torque and stiffness |
    | `vts_rl/VTSStiffness-v1` | `stiffness` | stiffness only; the feedback-linearization baseline tracks |
    | `vts_rl/VTSResidual-v1` | `residual` | a residual torque and a stiffness offset on top of the baseline |

    ## Action Space

    `Box(-1, 1, (2,), float32)` (`(1,)` for `VTSStiffness`). Values are
    clipped to [-1, 1]; NaN or infinite actions raise `ValueError`.

    | index | full | residual | unit |
    |-------|------|----------|------|
    | 0 | tau_i = a0 * torque_limit_nm | tau_i = baseline + a0 * residual_torque_nm | Nm |
    | 1 | k_cmd = k_min + (a1 + 1)/2 (k_max - k_min) | k_cmd = k_law(f) + a1 * residual_stiffness_nm_per_rad | Nm/rad |

    In `stiffness` mode action 0 is the stiffness command of the `full` row 1.
    The counter bearing then moves toward k_cmd at `bearing_speed_max_m_per_s`;
    the torque is clipped to `torque_limit_nm` in every mode.

    ## Observation Space

    `Box(-10, 10, (12 + preview_steps,), float32)`: (22,) for v1's preview of
    10 angles over 0.5 s, (17,) for v0's 5 angles over 0.1 s; every row is
    value / scale, clipped to [-10, 10]. Angles and
    velocities are the measured ones (sensor noise where configured).

    | index | observation | unit | scale |
    |-------|-------------|------|-------|
    | 0 | link angle q_o | rad | 0.5 |
    | 1 | link velocity dq_o | rad/s | 5 |
    | 2 | drive angle q_i | rad | 0.5 |
    | 3 | drive velocity dq_i | rad/s | 5 |
    | 4 | stiffness k (nominal map of the bearing position) | Nm/rad | (k - k_mid) / k_half |
    | 5 | tracking error q_d - q_o | rad | 0.05 |
    | 6-10 | q_d and its 1st-4th derivatives | rad/s^n | 0.5, 5, 50, 500, 5000 |
    | 11 .. 10 + P | q_d at t + j * s * period, j = 1..P (P = preview_steps, s = preview_stride, or preview_horizon_s / P periods) | rad | 0.5 |
    | 11 + P | reference's dominant frequency f | Hz | (f - 2) / 2 |

    What the preview tells about the future is the reference's own angle at those times, nothing
    else (the dominant frequency is the current one); the last previewed angle lies P * s periods
    ahead. An online controller with the same knowledge is the MPC baseline of the same horizon.

    ## Rewards

        r = -( tracking_weight * (e / tracking_scale_rad)^2
               + energy_weight * (E_m + E_s + W_k) / (energy_scale_w * period) )
            - termination_penalty * terminated

    e = q_d - q_o after the step (true angle); E_m the drive's motion energy
    integral |tau_i dq_i| dt, E_s the bearing's setting energy (eq. 6), W_k the
    stiffness-change work |1/2 dk theta^2|, all in J over the step. With the
    defaults an error of 1 deg costs as much as the ideal stiff actuator's
    15 W at 2 Hz. `info` carries the raw figures of the step:
    `tracking_error_rad`, `motion_energy_j`, `setting_energy_j`,
    `stiffness_work_j`, `stiffness_nm_per_rad` (true stiffness),
    `input_torque_nm` and `nonfinite_torque` (1.0 on a step whose computed
    torque was not finite and 0 Nm was applied: a diverged baseline law).

    With `reward_shape="log"` the bracket c becomes log(1 + c): the same
    optimum per step, but the costs near a resonance (c up to 10^4) no longer
    drown the small differences between good stiffness choices (c ~ 0.1) in
    the return's scale. A training aid; benchmarks read the raw `info` figures.

    ## Starting State

    The reference is drawn from `reference_family` with `self.np_random`
    (or fixed by `reference`). With `initial_state="reference"` (default) the
    link starts on the reference, q_o = q_d(0), dq_o = dq_d(0), and the drive
    where the inverse dynamics puts it at the initial stiffness (drawn uniformly
    in [k_min, k_max] unless `initial_stiffness_nm_per_rad` is given); both
    angles are then perturbed uniformly by +-`initial_perturbation_rad`
    (0.5 deg). `initial_state="rest"` starts hanging at rest.
    `reset(options={"state": (q_o, dq_o, q_i, dq_i), "bearing_position_m": x})`
    replaces the drawn start (either key alone works; the reference, plant and
    noise draws stay those of the seed): `vts_rl.optimal` replays solutions
    whose start the optimizer chose this way.

    ## Episode End

    Terminated when |q_o| > `max_link_angle_rad` (1 rad), the spring torsion
    |q_o - q_i| > `max_torsion_rad` (1 rad), or a velocity exceeds
    `max_velocity_rad_per_s` (50 rad/s), with the penalty
    `termination_penalty` (100). Truncated by the registry's time limit:
    1000 steps = 10 s at the default 100 Hz (pass `max_episode_steps` to
    `gym.make` for other rates).

    ## Arguments

    Every keyword of `gym.make(id, ...)`; unknown keys and bad values fail with one line naming them.

    | argument | type | default | meaning |
    |----------|------|---------|---------|
    | `mode` | str | per id | `full`, `stiffness` or `residual` (set by the registered id) |
    | `scenario` | str or list of str | None | preset names from `vts_rl.envs.SCENARIOS`, merged under explicit arguments |
    | `params` | dict or VTSParams | Table I | `VTSParams` overrides (torque limit [Nm], stiffness range [Nm/rad], bearing speed [m/s], ...) |
    | `control_hz` | float | 100 | control rate [Hz] (zero-order hold) |
    | `substep_s` | float | 0.001 | RK4 substep [s] (rounded to a whole number per period) |
    | `reference` | dict or reference | None | fixed reference, e.g. `{"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}` |
    | `reference_family` | dict | sines, 1-3 Hz, 10 deg | `{"kinds": [...], "frequency_hz": [lo, hi], "amplitude_deg": [lo, hi]}` (`references.ReferenceFamily`) |
    | `friction` | bool | False | drive friction a [Nm], b [Nm s/rad] of Table I in the plant |
    | `friction_scale_range` | list or None | None | with `friction`: each episode's plant friction is Table I's a, b times a factor drawn uniformly in [low, high] [-] (domain randomization; the baseline keeps Table I's) |
    | `mismatch` | dict | {} | relative half-range [-] per episode of `pendulum_mass`, `pendulum_inertia`, `spring_stiffness`, `drive_inertia` (the baseline keeps the nominal model) |
    | `sensor_noise` | dict | {} | std of `angle_rad` [rad] and `velocity_rad_per_s` [rad/s] on the measurement |
    | `action_delay_steps` | int | 0 | what reaches the actuators (torque, bearing target; the in-env torque law's included) acts this many steps late; before the first arrives: no torque, mid-range stiffness |
    | `initial_state` | str | reference | `reference` (on the reference by inverse dynamics) or `rest` |
    | `initial_perturbation_rad` | float | 0.5 deg | half-range of the uniform start perturbation of q_o and q_i [rad] |
    | `initial_stiffness_nm_per_rad` | float or None | None | start stiffness [Nm/rad]; None draws it uniformly in [k_min, k_max] |
    | `tracking_weight` | float | 1 | reward weight of the tracking term [-] |
    | `energy_weight` | float | 1 | reward weight of the energy term [-] |
    | `tracking_scale_rad` | float | 1 deg | tracking error that costs 1 [rad] |
    | `energy_scale_w` | float | 15 | mean power that costs 1 per step [W] |
    | `reward_shape` | str | quadratic | `quadratic` (r = -c) or `log` (r = -log(1 + c)) |
    | `max_link_angle_rad` | float | 1 | termination bound on abs(q_o) [rad] |
    | `max_torsion_rad` | float | 1 | termination bound on abs(q_o - q_i) [rad] |
    | `max_velocity_rad_per_s` | float | 50 | termination bound on abs(dq_o), abs(dq_i) [rad/s] |
    | `termination_penalty` | float | 100 | reward penalty on termination [-] |
    | `preview_steps` | int | 10 (v0: 5) | future reference angles in the observation |
    | `preview_stride` | int | 2 | steps between previewed angles (used where `preview_horizon_s` is None) |
    | `preview_horizon_s` | float or None | 0.5 (v0: None) | how far ahead the last previewed angle lies [s]; sets the stride to preview_horizon_s / preview_steps periods (a whole number); give it or `preview_stride`, not both |
    | `residual_torque_nm` | float | 20 | residual torque range [Nm] (`VTSResidual`) |
    | `residual_stiffness_nm_per_rad` | float | 50 | residual stiffness range [Nm/rad] (`VTSResidual`) |
    | `baseline_stiffness` | str | antiresonance | law of the residual task's baseline stiffness (`antiresonance`, `second_mode`) |
    | `baseline_friction_compensation` | str | auto | `none`, `measured`, `sampled`; auto = sampled with plant friction, else none |
    | `baseline_dk_terms` | bool | True | the internal baseline adds the dk/dt terms the paper neglects (rates predicted from the bearing's motion) |
    | `max_episode_steps` | int or None | None | time limit inside the env (the registry's 1000-step limit wraps it otherwise) |
    | `render_mode` | str or None | None | `rgb_array` or `human`; frames at `render_fps` = `control_hz` |

    ## Version History

    * v1: the default preview is 10 angles over 0.5 s (`preview_steps=10`, `preview_horizon_s=0.5`),
      observation (22,); nothing else changed. Chosen by measurement (studies/distillation, "Full-task
      students of the torque-rate teachers", with the numbers and seeds): the full-task clone of the
      MPC teacher tracks the validation references with either preview and spends less energy with
      0.5 s. (An
      earlier study, studies/preview_horizon, found no gain for students of teachers that were not
      learnable yet.) On v1, passing `preview_stride` needs `preview_horizon_s=None`.
    * v0: initial version (`reward_shape` added later; its default keeps the original reward;
      `preview_horizon_s` added later, its default None keeps the preview of 5 angles over 0.1 s).
      Kept as it was: every v0 agent and the baselines act in it; `gym.make` by name says v1 exists.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 100}

    def __init__(self, **kwargs: Any) -> None:
        self.config = EnvConfig.from_kwargs(**kwargs)
        # one frame per control step: a recorded video plays in real time at any control rate
        self.metadata = {**type(self).metadata, "render_fps": self.config.control_hz}
        self.batch = VTSBatch(self.config, 1)
        self.render_mode = self.config.render_mode
        self.action_space = spaces.Box(-1.0, 1.0, (self.config.action_dim,), np.float32)
        self.observation_space = spaces.Box(-OBS_CLIP, OBS_CLIP, (self.config.obs_dim,), np.float32)
        self._renderer: Renderer | None = None
        self._has_reset = False

    @property
    def params(self) -> VTSParams:
        """The nominal `VTSParams`."""
        return self.config.params

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.batch.reset_one(0, self.np_random)
        if options:
            unknown = set(options) - {"state", "bearing_position_m"}
            if unknown:
                raise UserError(f"VTSEnv.reset: unknown option {sorted(unknown)[0]!r}; known: "
                                 "bearing_position_m, state")
            self.batch.set_start(0, options.get("state"), options.get("bearing_position_m"))
        self._has_reset = True
        return self.batch.obs[0].copy(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, float]]:
        if not self._has_reset:
            raise RuntimeError("VTSEnv: call reset() before step()")
        # Scalar checks on a plain list: this path runs every step (numpy calls cost microseconds).
        values = action.tolist() if isinstance(action, np.ndarray) else action
        if not isinstance(values, (list, tuple)) or len(values) != self.config.action_dim:
            values = np.asarray(action, dtype=np.float64).reshape(-1).tolist()
            if len(values) != self.config.action_dim:
                raise ValueError(f"VTSEnv: action must have {self.config.action_dim} entries, got shape "
                                 f"{np.shape(action)}")
        b = self.batch
        act = b.actions
        for j, value in enumerate(values):
            value = float(value)
            if not math.isfinite(value):
                raise ValueError(f"VTSEnv: action must be finite, got {list(values)}")
            act[0, j] = value
        b.advance()
        info = dict(zip(INFO_FIELDS, b.info[0].tolist()))
        if self.render_mode == "human":
            self.render()
        return b.obs[0].copy(), float(b.rewards[0]), bool(b.terminated[0]), False, info

    def controller_inputs(self) -> ControllerInputs:
        """What a controller may read now (`envs.batch.ControllerInputs`, one copy): measured state,
        reference row, nominal stiffness, bearing position, time, the residual law, the episode's
        reference and horizon. `baselines.ControllerPolicy` acts on it."""
        return self.batch.controller_inputs()

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("VTSEnv.render() called without render_mode; pass render_mode='rgb_array'")
            return None
        from .render import Renderer

        if self._renderer is None:
            self._renderer = Renderer(self.config.params, human=self.render_mode == "human")
        b = self.batch
        frame = self._renderer.draw(b.states[0], float(b.nominal_stiffness()[0]), float(b.reference_now()[0, 0]),
                                    float(b.time_s()[0]))
        return frame if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
