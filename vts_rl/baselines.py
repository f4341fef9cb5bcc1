"""The model-based baseline: feedback linearization with stiffness adaptation (Section V).

`FeedbackLinearizationPolicy(env, stiffness=...)` has stable-baselines3's
`predict(observation, state=None, episode_start=None, deterministic=True)`
and acts through the environment's own action interface (same torque limit,
same stiffness command and bearing rate limit), so agents and baseline share
one evaluation loop.

What it reads from the environment is the env's documented `controller_inputs()`
(`envs.batch.ControllerInputs`), through the one adapter `ControllerPolicy`:
- the measured state (q_o, dq_o, q_i, dq_i): exactly what the observation
  shows, unscaled and unclipped (sensor noise included where configured);
- the reference's q_d and 1st-4th derivatives and its dominant frequency at
  the current step, and the current time;
- the bearing position, and the stiffness it gives with the *nominal* mechanism;
- the nominal `VTSParams` (model mismatch is not known to it) and, for
  friction compensation, Table I's identified a, b;
- for the "oracle" stiffness only: the episode's whole reference (its
  definition) and the episode length, to pick the best constant stiffness.
The observation argument fixes the batch shape only. Other controllers in physical units
implement `Controller` (stiffness command [Nm/rad], torque [Nm]) and run through
`ControllerPolicy` the same way.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, Sequence

import numpy as np

from . import analysis
from .controller import FRICTION_MODES, fl_torque_batch
from .envs.actions import action_from_stiffness, residual_stiffness_action, stiffness_from_action
from .envs.batch import ControllerInputs
from .mechanism import length_from_stiffness, stiffness_rates_batch
from .params import VTSParams
from .reference_packing import R_FREQ, smoothstep
from .unwrap import find_layer

if TYPE_CHECKING:
    from .envs.batch import VTSBatch
    from .references import Reference


# ----- stiffness policies: (time_s (N,), frequency_hz (N,)) -> stiffness command (N,) [Nm/rad] -----

# policy(time_s, freq_hz, params) -> (N,) stiffness [Nm/rad]; those with `needs_reference` also take
# references=, duration_s= and friction= (see `command_stiffness`)
StiffnessPolicy = Callable[..., np.ndarray]

@dataclass(frozen=True)
class ConstantStiffness:
    """Hold stiffness_nm_per_rad (clipped to the admissible range)."""

    stiffness_nm_per_rad: float

    def __call__(self, time_s: np.ndarray, freq_hz: np.ndarray, params: VTSParams) -> np.ndarray:
        return analysis.clamp_stiffness(np.full(np.shape(time_s), float(self.stiffness_nm_per_rad)), params)


@dataclass(frozen=True)
class AntiresonanceLaw:
    """k_a(f) of eq. (14), clamped to the admissible range (k_min where it has no solution)."""

    def __call__(self, time_s: np.ndarray, freq_hz: np.ndarray, params: VTSParams) -> np.ndarray:
        return analysis.clamp_stiffness(analysis.antiresonance_stiffness(freq_hz, params), params)


@dataclass(frozen=True)
class SecondModeLaw:
    """k_02(f) of eq. (15), clamped to the admissible range (k_min where it has no solution)."""

    def __call__(self, time_s: np.ndarray, freq_hz: np.ndarray, params: VTSParams) -> np.ndarray:
        return analysis.clamp_stiffness(analysis.second_mode_stiffness(freq_hz, params), params)


_SINE_STEP_HZ = 0.005
_sine_cache: dict = {}


def _dominant_sine_lookup(params: VTSParams, amplitude_rad: float, freq_hz) -> np.ndarray:
    """Best constant stiffness of a steady sine on a 0.005 Hz grid, computed lazily for the points needed."""
    table = _sine_cache.setdefault((params, amplitude_rad), {})
    keys = np.rint(np.asarray(freq_hz, dtype=float) / _SINE_STEP_HZ).astype(np.int64)
    missing = sorted(set(np.unique(keys).tolist()) - table.keys())
    if missing:
        grid = np.maximum(np.array(missing) * _SINE_STEP_HZ, _SINE_STEP_HZ)
        # 1201 points (0.25 Nm/rad): a coarser grid misses the ~1 Nm/rad wide antiresonance valley
        k, _ = analysis.optimal_stiffness(grid, amplitude_rad=amplitude_rad, params=params, n_grid=1201)
        table.update(zip(missing, np.atleast_1d(k).tolist()))
    return np.array([table[key] for key in keys.reshape(-1)]).reshape(keys.shape)


@dataclass(frozen=True)
class DominantSineStiffness:
    """Not an oracle: the constant stiffness of least motion power for a steady sine at the current
    *dominant* frequency (amplitude_rad, default 10 deg), looked up on a 0.005 Hz grid (nearest point:
    the optimum jumps between the two valleys, so it is not interpolated). It ignores the rest of the
    reference (other components of a multi-sine, the sweep of a chirp); kept to reproduce v1 reports."""

    amplitude_rad: float = math.radians(10.0)

    def __call__(self, time_s: np.ndarray, freq_hz: np.ndarray, params: VTSParams) -> np.ndarray:
        return _dominant_sine_lookup(params, float(self.amplitude_rad), freq_hz)


_oracle_cache: dict = {}


@dataclass(frozen=True)
class OracleStiffness:
    """The best constant stiffness for the episode's actual reference: least motion energy of exact
    tracking over the episode horizon by inverse dynamics of the nominal model (with the identified
    drive friction where the plant has friction), `analysis.best_constant_stiffness`. Computed once
    per (reference, horizon, model) and held for the whole episode."""

    needs_reference = True

    def __call__(self, time_s: np.ndarray, freq_hz: np.ndarray, params: VTSParams, references: Sequence[Reference] = (),
                 duration_s: float = 10.0, friction: bool = False) -> np.ndarray:
        out = []
        for ref in references:
            key = (ref, float(duration_s), params, bool(friction))
            if key not in _oracle_cache:
                _oracle_cache[key] = analysis.best_constant_stiffness(ref, duration_s, params, friction)[0]
            out.append(_oracle_cache[key])
        return np.asarray(out, dtype=float).reshape(np.shape(time_s))


@dataclass(frozen=True)
class PolynomialSchedule:
    """k(t) from start to end by a fifth-order polynomial over [t_start_s, t_start_s + duration_s]
    (zero rate and acceleration at both ends), held before and after (Fig. 6)."""

    start_nm_per_rad: float = 160.0
    end_nm_per_rad: float = 60.0
    t_start_s: float = 3.0
    duration_s: float = 4.0

    def __call__(self, time_s: np.ndarray, freq_hz: np.ndarray, params: VTSParams) -> np.ndarray:
        u = np.clip((np.asarray(time_s, dtype=float) - self.t_start_s) / self.duration_s, 0.0, 1.0)
        k = self.start_nm_per_rad + (self.end_nm_per_rad - self.start_nm_per_rad) * smoothstep(u)
        return analysis.clamp_stiffness(k, params)


STIFFNESS_POLICIES: dict[str, Callable[[], StiffnessPolicy]] = {
    "antiresonance": AntiresonanceLaw, "second_mode": SecondModeLaw, "oracle": OracleStiffness,
    "dominant_sine": DominantSineStiffness}


def command_stiffness(policy: StiffnessPolicy, time_s: np.ndarray, freq_hz: np.ndarray, params: VTSParams,
                      references: Sequence[Reference], duration_s: float, friction: bool) -> np.ndarray:
    """(N,) stiffness [Nm/rad] a stiffness policy asks for; the episode's references, horizon [s] and
    plant friction go only to policies that need them (`needs_reference`, the oracle)."""
    if getattr(policy, "needs_reference", False):
        return policy(time_s, freq_hz, params, references=references, duration_s=duration_s, friction=friction)
    return policy(time_s, freq_hz, params)


def make_stiffness_policy(spec: str | float | dict[str, Any] | StiffnessPolicy) -> StiffnessPolicy:
    """'antiresonance' | 'second_mode' | 'oracle' | 'dominant_sine' | a number [Nm/rad] | a schedule."""
    if isinstance(spec, str):
        if spec not in STIFFNESS_POLICIES:
            raise ValueError(f"stiffness must be one of {sorted(STIFFNESS_POLICIES)}, a number or a "
                             f"schedule, got {spec!r}")
        return STIFFNESS_POLICIES[spec]()
    if isinstance(spec, bool):
        raise ValueError(f"stiffness must be a policy name, a number or a schedule, got {spec!r}")
    if isinstance(spec, (int, float)):
        if not math.isfinite(spec) or spec <= 0:
            raise ValueError(f"stiffness must be a positive number of Nm/rad, got {spec!r}")
        return ConstantStiffness(float(spec))
    if isinstance(spec, dict):
        return PolynomialSchedule(**spec)
    if callable(spec):
        return spec
    raise ValueError(f"stiffness must be a policy name, a number or a schedule, got {spec!r}")


def find_batch(env: Any) -> VTSBatch:
    """The `VTSBatch` behind a VTSEnv (wrapped or not), a native vector env or an SB3 VecEnv."""
    layer = find_layer(env, lambda e: getattr(e, "batch", None) is not None)
    if layer is not None:
        return layer.batch
    raise ValueError(f"FeedbackLinearizationPolicy needs a vts_rl environment, got {type(env).__name__}")


class Controller(ABC):
    """A controller in physical units (the double_pendulum way): it reads `ControllerInputs` (the
    env's `controller_inputs()`: measured state, reference row, stiffness, time, ...) and commands
    a stiffness [Nm/rad] and a torque [Nm]. `ControllerPolicy` adapts any controller to SB3's
    `predict`, so controllers and agents share one evaluation loop.

    The torque is asked for the stiffness command as the env will receive it (actions are
    float32), because a torque law may use the bearing's coming motion (the dk/dt terms)."""

    @abstractmethod
    def stiffness_command(self, inputs: ControllerInputs) -> np.ndarray:
        """(N,) stiffness command [Nm/rad].

        :param inputs: what the controller may read now (the env's `controller_inputs()`)
        """

    @abstractmethod
    def torque(self, inputs: ControllerInputs, stiffness_command_nm_per_rad: np.ndarray) -> np.ndarray:
        """(N,) input torque [Nm] for the given stiffness command (NaN or inf are sent as 0).

        :param inputs: what the controller may read now (the env's `controller_inputs()`)
        :param stiffness_command_nm_per_rad: (N,) the stiffness command as the env receives it [Nm/rad]
        """


class FeedbackLinearizationController(Controller):
    """Feedback linearization (Section V.A) with a stiffness policy, on the nominal model.

    :param params: the nominal `VTSParams`
    :param period_s: the control period [s]
    :param stiffness: a stiffness policy spec (see `make_stiffness_policy`)
    :param friction_compensation: "none", "measured" or "sampled" (see `controller.compensate_friction`)
    :param include_dk_terms: add the dk/dt terms, predicted from the bearing's motion toward the command
    :param plant_friction: whether the plant has drive friction (the oracle's inverse dynamics includes it)
    """

    def __init__(self, params: VTSParams, period_s: float,
                 stiffness: str | float | dict[str, Any] | StiffnessPolicy = "antiresonance",
                 friction_compensation: str = "none", include_dk_terms: bool = True,
                 plant_friction: bool = False) -> None:
        if friction_compensation not in FRICTION_MODES:
            raise ValueError(f"friction_compensation must be one of auto, {', '.join(FRICTION_MODES)}, "
                             f"got {friction_compensation!r}")
        self.params = params
        self.period_s = float(period_s)
        self.stiffness_policy = make_stiffness_policy(stiffness)
        self.friction_compensation = friction_compensation
        self._friction_index = FRICTION_MODES.index(friction_compensation)
        self.include_dk_terms = bool(include_dk_terms)
        self.plant_friction = bool(plant_friction)
        self._nominal_plant = params.plant_vector(friction=False)
        self._friction_plant = params.plant_vector(friction=True)  # the identified a, b (Table I)
        self._mech = params.mechanism_vector()
        self._gains = np.array(params.control_gains, dtype=np.float64)

    def stiffness_command(self, inputs: ControllerInputs) -> np.ndarray:
        return command_stiffness(self.stiffness_policy, inputs.time_s, inputs.reference[:, R_FREQ], self.params,
                                 inputs.references, inputs.horizon_s, self.plant_friction)

    def _stiffness_rates(self, inputs: ControllerInputs, k_cmd):
        n = len(inputs.time_s)
        if not self.include_dk_terms:
            return np.zeros(n), np.zeros(n)
        x_cmd = length_from_stiffness(k_cmd, self._mech)
        rates = stiffness_rates_batch(np.ascontiguousarray(inputs.bearing_position_m, dtype=np.float64),
                                      np.ascontiguousarray(x_cmd, dtype=np.float64), self.period_s, self._mech)
        return rates[:, 0], rates[:, 1]

    def torque(self, inputs: ControllerInputs, stiffness_command_nm_per_rad: np.ndarray) -> np.ndarray:
        dk, ddk = self._stiffness_rates(inputs, stiffness_command_nm_per_rad)
        tau = fl_torque_batch(inputs.measured_state, inputs.stiffness_nm_per_rad, inputs.reference,
                              self._nominal_plant, self._friction_plant, self._gains, self._friction_index,
                              self.period_s, dk, ddk)
        return tau  # a non-finite torque reaches the caller (the evaluation loop counts and zeroes it)


class ControllerPolicy:
    """Any `Controller` with SB3's `predict`: the one place physical commands become the env's actions.

    :param env: a vts_rl env (wrapped or not), native vector env or SB3 VecEnv
    :param controller: the controller
    The observation argument fixes the batch shape only: the controller reads the env's
    `controller_inputs()`.
    """

    def __init__(self, env: Any, controller: Controller) -> None:
        self.env = env
        self.batch = find_batch(env)
        self.config = self.batch.config
        self.params = self.config.params
        self.controller = controller
        self._horizon_s: float | None = None

    @property
    def horizon_s(self) -> float:
        """The episode length [s]: the time limit of the wrapped env, else the registered 1000 steps
        (looked up once: the wrappers of an env do not change under it)."""
        if self._horizon_s is None:
            from .envs import MAX_EPISODE_STEPS

            limited = find_layer(self.env, lambda e: getattr(e, "_max_episode_steps", None) is not None)
            steps = limited._max_episode_steps if limited is not None else None
            self._horizon_s = float(steps or MAX_EPISODE_STEPS) * self.config.period_s
        return self._horizon_s

    def inputs(self) -> ControllerInputs:
        return self.batch.controller_inputs(self.horizon_s)

    def stiffness_command(self) -> np.ndarray:
        """(N,) stiffness the controller asks for now [Nm/rad]."""
        return self.controller.stiffness_command(self.inputs())

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, None]:
        obs = np.asarray(observation)
        single = obs.ndim == 1
        n = 1 if single else obs.shape[0]
        if n != self.batch.n:
            raise ValueError(f"{type(self).__name__}: observation batch of {n} does not match the "
                             f"environment's {self.batch.n} copies")
        p = self.params
        inputs = self.inputs()
        k_cmd = self.controller.stiffness_command(inputs)
        k_min, k_max = p.stiffness_min_nm_per_rad, p.stiffness_max_nm_per_rad
        a_k = action_from_stiffness(k_cmd, k_min, k_max).astype(np.float32)
        # the bearing follows the command as the env receives it (a float32 action)
        k_sent = stiffness_from_action(a_k.astype(np.float64), k_min, k_max)
        tau = self.controller.torque(inputs, k_sent)
        a_tau = np.clip(tau / p.torque_limit_nm, -1.0, 1.0)
        mode = self.config.mode
        if mode == "full":
            action = np.stack([a_tau, a_k], axis=-1)
        elif mode == "stiffness":
            action = a_k[:, None]
        else:  # residual: no residual torque (the env's baseline tracks); the offset from the env's law
            offset = residual_stiffness_action(k_cmd, inputs.residual_law_nm_per_rad,
                                               self.config.residual_stiffness_nm_per_rad)
            action = np.stack([np.zeros(n), offset], axis=-1)
        action = action.astype(np.float32)
        return (action[0] if single else action), state


class FeedbackLinearizationPolicy(ControllerPolicy):
    """Feedback linearization + stiffness law, with SB3's `predict` signature.

    :param env: a vts_rl env (wrapped or not), native vector env or SB3 VecEnv; the policy acts through
        its action interface
    :param stiffness: "antiresonance" (eq. 14), "second_mode" (eq. 15), "oracle" (best constant
        stiffness for the episode's reference by inverse dynamics), "dominant_sine" (best constant for a
        sine at the dominant frequency; v1's "oracle"), a number [Nm/rad], or a schedule (e.g.
        `PolynomialSchedule`)
    :param friction_compensation: "auto" (the env's choice: sampled where the plant has friction, else
        none), "none", "measured" (the paper's), "sampled"
    :param include_dk_terms: add the dk/dt terms the paper neglects, with the rate predicted from the
        bearing's motion toward its command (default: the strongest version; False gives the paper's
        controller, as in Fig. 6)
    """

    def __init__(self, env: Any, stiffness: str | float | dict[str, Any] | StiffnessPolicy = "antiresonance",
                 friction_compensation: str = "auto", include_dk_terms: bool = True) -> None:
        batch = find_batch(env)
        config = batch.config
        if friction_compensation == "auto":
            friction_compensation = config.friction_mode
        controller = FeedbackLinearizationController(config.params, config.period_s, stiffness, friction_compensation,
                                                     include_dk_terms, plant_friction=config.friction)
        super().__init__(env, controller)
        self.stiffness = stiffness
        self.stiffness_policy = controller.stiffness_policy
        self.friction_compensation = controller.friction_compensation
        self.include_dk_terms = controller.include_dk_terms
