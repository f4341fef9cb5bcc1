"""N copies of the VTS environment held as arrays: draws, compiled reset and step.

Both the single `VTSEnv` (N = 1) and the native vector envs hold one
`VTSBatch`. Each copy draws from its own `numpy.random.Generator`, in the
same order whether it is stepped alone or in a batch, so N copies stepped
together equal N single envs with the same seeds.

A reset takes, per copy, only the generator calls (a kind index, one block of
uniforms, the sensor-noise table if there is noise, two uniforms for the
start perturbation); everything else (reference, plant mismatch, stiffness,
start state by inverse dynamics, observation) is the compiled
`kernel.reset_copies`. The uniforms are numpy's `Generator.uniform` draws of
the earlier Python reset, in the same order, so the streams are unchanged.
"""

from __future__ import annotations

import math
from typing import Any, Callable, NamedTuple, Sequence, cast

import numba
import numpy as np
from numba import njit, typeof

from ..controller import FRICTION_MODES, antiresonance_law, second_mode_law
from ..errors import UserError
from ..mechanism import length_from_stiffness, stiffness_from_length
from ..reference_packing import FAMILY_PARAMS, FAMILY_UNIFORMS, R_FREQ, empty_reference_arrays
from ..references import PackedReference, ReferenceFamily, make_reference
from ..typing_aliases import ArrayLike
from .config import MAX_EPISODE_STEPS, EnvConfig
from .kernel import (
    INFO_FIELDS,
    Constants,
    CopyArrays,
    ResetSpec,
    observe,
    reset_copies,
    step_active,
    step_parallel,
    step_range,
)
from .packing import config_vector
from .scenarios import MISMATCH_KEYS
from .step_choice import StepChoice


class ControllerInputs(NamedTuple):
    """What a controller may read at the current step of each copy (leading axis: copy), in SI units.
    Everything here is what the baseline's design assumes known: the measured state, the reference
    and its derivatives, the stiffness from the bearing position through the nominal mechanism, the
    nominal model, and (for controllers that plan over the episode) the episode's reference and
    horizon. The true plant (mismatch) is not in it."""

    measured_state: np.ndarray        # (N, 4) q_o, dq_o, q_i, dq_i [rad, rad/s], sensor noise included
    reference: np.ndarray             # (N, 6) REF_FIELDS: q_d [rad], its derivatives 1-4, frequency [Hz]
    stiffness_nm_per_rad: np.ndarray  # (N,) nominal stiffness of the current bearing position
    bearing_position_m: np.ndarray    # (N,) active length [m]
    time_s: np.ndarray                # (N,) time since reset [s]
    residual_law_nm_per_rad: np.ndarray  # (N,) the residual task's law at the current frequency (>= k_min)
    references: list                  # the episode's reference object per copy
    horizon_s: float                  # episode length [s]: the env's time limit (the registry's 1000 steps)


# Sensor-noise tables hold this many steps (then slide). Fixed, not taken from the time limit:
# gym.make gives the limit to its wrapper, not to the env, and single and batched copies must
# draw the same noise sequence.
TABLE_STEPS = 1000
# reference, mismatch factors, initial stiffness, friction factor
MAX_UNIFORMS = max(FAMILY_UNIFORMS) + len(MISMATCH_KEYS) + 2


def _fixed_reference_size(reference) -> tuple[int, int]:
    arrays = reference.packed
    return arrays.amplitude_rad.shape[1], arrays.breaks_s.shape[2]


class VTSBatch:
    """State of N environment copies and their compiled step."""

    def __init__(self, config: EnvConfig, num_envs: int, references: Sequence[Any] | None = None) -> None:
        """:param config: the env configuration every copy shares (scenario, mode, limits)
        :param num_envs: copies N
        :param references: one fixed reference (a spec or a reference object) per copy, in place of the
            config's reference or family (batched evaluation: each copy runs its own episode); a copy's
            draws are those of a single env with that reference, since a fixed reference draws nothing"""
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if references is not None and len(references) != num_envs:
            raise ValueError(f"VTSBatch: references must have one entry per copy ({num_envs}), got {len(references)}")
        self.config = config
        self.n = n = num_envs
        p = config.params
        self.constants = Constants(
            config_vector(config), p.plant_vector(friction=False), p.mechanism_vector(),
            p.plant_vector(friction=True),  # the baseline's friction model: identified a, b even if the plant has none
            np.array(p.control_gains, dtype=np.float64), config.mode_index,
            0 if config.baseline_stiffness == "antiresonance" else 1,
            FRICTION_MODES.index(config.friction_mode), bool(config.baseline_dk_terms), config.preview_steps,
            config.preview_stride_steps, bool(self._noise_std().any()))
        # references: a fixed one packed once into every slot, one fixed reference per copy, or the
        # family drawn at each reset
        self.fixed_reference = (None if config.reference is None or references is not None
                                else cast(PackedReference, make_reference(config.reference)))
        self.family = (None if self.fixed_reference is not None or references is not None
                       else ReferenceFamily.from_mapping(config.reference_family))
        per_copy = None if references is None else [cast(PackedReference, make_reference(r)) for r in references]
        if per_copy is not None:
            sizes = [_fixed_reference_size(r) for r in per_copy]
            self.refs = empty_reference_arrays(n, max(c for c, _ in sizes), max(s for _, s in sizes))
            for i, ref in enumerate(per_copy):
                for name, value in zip(self.refs._fields, ref.packed):
                    # zero padding past a reference's own components and segments is never read
                    # (the evaluators loop over n_components[i] and n_segments[i, c])
                    getattr(self.refs, name)[(i, *(slice(0, d) for d in value.shape[1:]))] = value[0]
        elif self.fixed_reference is not None:
            components, segments = _fixed_reference_size(self.fixed_reference)
            self.refs = empty_reference_arrays(n, components, segments)
            for name, value in zip(self.refs._fields, self.fixed_reference.packed):
                getattr(self.refs, name)[:] = value[0]
        else:
            assert self.family is not None
            self.refs = empty_reference_arrays(n, self.family.components, self.family.segments)
        self.ref_kind = np.zeros(n, dtype=np.int64)
        self.ref_params = np.zeros((n, FAMILY_PARAMS))
        self._reference_objects: list[Any] = list(per_copy) if per_copy is not None else [self.fixed_reference] * n
        margin = (config.preview_steps + 1) * config.preview_stride_steps + 2  # as the earlier reference tables had
        noise_len = TABLE_STEPS + margin if self.constants.has_noise else 1
        k_max = p.stiffness_max_nm_per_rad
        self.arrays = CopyArrays(
            states=np.zeros((n, 4)), xs=np.full(n, length_from_stiffness(k_max, self.nominal_mech)),
            plants=np.tile(p.plant_vector(friction=config.friction), (n, 1)), mechs=np.tile(self.nominal_mech, (n, 1)),
            steps=np.zeros(n, dtype=np.int64), meas=np.zeros((n, 4)), ref_now=np.zeros((n, 6)),
            delay_buf=np.zeros((n, config.action_delay_steps, 2)), noise_tab=np.zeros((n, noise_len, 4)),
            noise_start=np.zeros(n, dtype=np.int64), obs=np.zeros((n, config.obs_dim), dtype=np.float32),
            rewards=np.zeros(n), terminated=np.zeros(n, dtype=np.bool_), info=np.zeros((n, len(INFO_FIELDS))))
        mm = config.mismatch
        k0: Any = config.initial_stiffness_nm_per_rad
        self.reset_spec = ResetSpec(
            family_kinds=(self.family.kind_codes if self.family is not None else np.zeros(0, dtype=np.int64)),
            frequency_hz=np.array(self.family.frequency_hz if self.family else (0.0, 0.0), dtype=float),
            amplitude_deg=np.array(self.family.amplitude_deg if self.family else (0.0, 0.0), dtype=float),
            mismatch=np.array([float(mm.get(key, 0.0)) for key in MISMATCH_KEYS]), has_mismatch=bool(mm),
            pendulum=np.array([p.pendulum_mass_kg, p.lever_sq_m2, p.pendulum_inertia_kg_m2, p.gravity_m_per_s2,
                               p.pendulum_length_m, p.pendulum_com_ratio], dtype=float),
            draw_stiffness=k0 is None, fixed_stiffness=float(k0) if k0 is not None else 0.0,
            on_reference=config.initial_state == "reference",
            perturbation_rad=float(config.initial_perturbation_rad),
            draw_friction=config.friction_scale_range is not None,
            friction_scale=np.array(config.friction_scale_range or (1.0, 1.0), dtype=float))
        self._kinds = np.zeros(n, dtype=np.int64)
        self._uniforms = np.zeros((n, MAX_UNIFORMS))
        self._perturbations = np.zeros((n, 2))
        self.rngs: list[Any] = [None] * n
        self._actions = np.zeros((n, 2))
        self._noisy = bool(self.constants.has_noise)
        self._bind_step()
        self._step_active: Any = None  # compiled on first use (`advance_active`)
        self._safe_steps = 0  # steps that certainly fit in every noise table before the next check

    def _noise_std(self) -> np.ndarray:
        noise = self.config.sensor_noise
        return np.array([noise.get("angle_rad", 0.0), noise.get("velocity_rad_per_s", 0.0)] * 2)

    # ----- views of the copy arrays under their old names -----
    states = property(lambda self: self.arrays.states)
    xs = property(lambda self: self.arrays.xs)
    plants = property(lambda self: self.arrays.plants)
    mechs = property(lambda self: self.arrays.mechs)
    steps = property(lambda self: self.arrays.steps)
    meas = property(lambda self: self.arrays.meas)
    obs = property(lambda self: self.arrays.obs)
    rewards = property(lambda self: self.arrays.rewards)
    terminated = property(lambda self: self.arrays.terminated)
    info = property(lambda self: self.arrays.info)
    nominal_plant = property(lambda self: self.constants.nominal_plant)
    nominal_mech = property(lambda self: self.constants.nominal_mech)

    # ----- pickling (checkpoints): the compiled step is looked up again on load -----
    def __getstate__(self):
        state = self.__dict__.copy()
        del state["_step"]
        state["_step_active"] = None
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._bind_step()

    def _bind_step(self) -> None:
        """The compiled step for these arrays, called without numba's per-call type dispatch (which
        costs more than a single copy's step: it types every array of the tuples at every call).
        Safe because the batch owns every argument and `step` passes actions as float64 (N, 2)."""
        tuples = (self._actions, self.arrays, self.constants, self.refs)
        n = self.n
        serial = step_range.compile(tuple(typeof(a) for a in (*tuples, 0, n)))

        def on_this_thread():
            serial(self._actions, self.arrays, self.constants, self.refs, 0, n)

        self._step: Callable[[], None]
        if n > 1 and numba.get_num_threads() > 1:
            parallel = step_parallel.compile(tuple(typeof(a) for a in tuples))
            # whichever is faster now: numba's threads, or this thread when the cores are busy
            self._step = StepChoice(on_this_thread,
                                    lambda: parallel(self._actions, self.arrays, self.constants, self.refs))
        else:
            self._step = on_this_thread

    # ----- reset -----
    def reset_one(self, i: int, rng: np.random.Generator) -> None:
        """Draw a new episode for copy i with rng (kept as the copy's generator)."""
        self.rngs[i] = rng
        self.reset(np.array([i], dtype=np.int64))

    def reset(self, indices: np.ndarray) -> None:
        """Draw new episodes for the copies in `indices`, each with its own generator `rngs[i]`:
        reference, plant mismatch, initial stiffness, friction factor, sensor noise, start perturbation."""
        spec, family = self.reset_spec, self.family
        extra = ((len(MISMATCH_KEYS) if spec.has_mismatch else 0) + (1 if spec.draw_stiffness else 0)
                 + (1 if spec.draw_friction else 0))
        noise_std = self._noise_std() if self.constants.has_noise else None
        for i in indices:
            rng = self.rngs[i]
            used = 0
            if family is not None:
                kind = int(rng.integers(len(family.kinds)))
                self._kinds[i] = kind
                used = family.uniforms(kind)
                self._reference_objects[i] = None  # built on demand from ref_params
            if used + extra:
                rng.random(out=self._uniforms[i, :used + extra])
            if noise_std is not None:
                table = self.arrays.noise_tab[i]
                rng.standard_normal(out=table)
                table *= noise_std
            if spec.on_reference:
                rng.random(out=self._perturbations[i])
        reset_copies(indices, self._kinds, self._uniforms, self._perturbations, self.arrays, self.constants,
                     self.refs, spec, self.ref_params)

    def set_start(self, i: int, state: ArrayLike | None = None, bearing_position_m: float | None = None) -> None:
        """Replace copy i's drawn start: state (q_o, dq_o, q_i, dq_i) [rad, rad/s] and/or the bearing
        position [m] (within the active-length range). The reference, plant and noise draws are kept;
        used to replay an optimal-control solution whose start the optimizer chose."""
        p = self.config.params
        if bearing_position_m is not None:
            x = float(bearing_position_m)
            if not (math.isfinite(x) and p.active_length_min_m <= x <= p.active_length_max_m):
                raise UserError(f"VTS env: bearing_position_m must lie in [{p.active_length_min_m}, "
                                 f"{p.active_length_max_m}] m, got {bearing_position_m!r}")
            self.xs[i] = x
        if state is not None:
            s = np.asarray(state, dtype=float)
            if s.shape != (4,) or not np.all(np.isfinite(s)):
                raise UserError(f"VTS env: state must be 4 finite numbers (q_o, dq_o, q_i, dq_i), got {state!r}")
            self.states[i] = s
        observe(np.array([i], dtype=np.int64), self.arrays, self.constants, self.refs)

    def _extend_noise(self) -> None:
        """Slide the noise tables of copies that run past them (no time limit, or a long one)."""
        self._safe_steps -= 1
        if self._safe_steps > 0:
            return
        a = self.arrays
        length = a.noise_tab.shape[1]
        margin = length - TABLE_STEPS
        used = a.steps - a.noise_start
        noise_std = self._noise_std()
        for i in np.nonzero(used + margin >= length)[0]:
            keep = a.noise_tab[i, used[i]].copy()  # the current measurement was already taken
            a.noise_start[i] = a.steps[i]
            a.noise_tab[i] = self.rngs[i].normal(size=(length, 4)) * noise_std
            a.noise_tab[i, 0] = keep
        self._safe_steps = int(length - margin - (a.steps - a.noise_start).max())

    # ----- step -----
    def step(self, actions: np.ndarray) -> None:
        """Advance every copy one control period with actions (N, action_dim) in [-1, 1]."""
        a = np.asarray(actions, dtype=np.float64)
        if a.ndim != 2 or a.shape[0] != self.n or not 1 <= a.shape[1] <= 2:
            raise ValueError(f"VTSBatch.step: actions must have shape ({self.n}, 1 or 2), got {a.shape}")
        self._actions[:, :a.shape[1]] = a
        if a.shape[1] == 1:
            self._actions[:, 1] = a[:, 0]
        self.advance()

    @property
    def actions(self) -> np.ndarray:
        """(N, 2) float64 buffer the next `advance` acts on (stiffness mode reads column 0 only)."""
        return self._actions

    def advance_active(self, active: np.ndarray) -> None:
        """Advance, on this thread, only the copies whose `active` flag is set, with the actions already
        in `actions`; the others keep their state. Each copy's arithmetic is that of `advance` (batched
        evaluation: a copy whose episode ended is masked, never reset or stepped further).

        :param active: (N,) bool
        """
        if self._step_active is None:
            types = tuple(typeof(a) for a in (self._actions, self.arrays, self.constants, self.refs, active))
            self._step_active = step_active.compile(types)
        if self._noisy:
            self._extend_noise()
        self._step_active(self._actions, self.arrays, self.constants, self.refs, active)

    def advance(self) -> None:
        """Advance every copy one control period with the actions already in `actions`, unchecked
        (the single env's path, which checks its action as scalars)."""
        if self._noisy:
            self._extend_noise()
        self._step()

    # ----- what the model-based baseline reads -----
    @property
    def references(self) -> list:
        """The reference object of each copy's episode."""
        for i, ref in enumerate(self._reference_objects):
            if ref is None:
                assert self.family is not None  # only drawn references are built on demand
                self._reference_objects[i] = self.family.reference(int(self._kinds[i]), self.ref_params[i])
        return list(self._reference_objects)

    def controller_inputs(self, horizon_s: float | None = None) -> ControllerInputs:
        """The documented view a controller acts on (copies of the arrays).

        :param horizon_s: the episode length [s] if a wrapper limits it (default: the env's own
            `max_episode_steps`, else the registry's 1000 steps)
        """
        if horizon_s is None:
            horizon_s = float(self.config.max_episode_steps or MAX_EPISODE_STEPS) * self.config.period_s
        law = _residual_law(self.arrays.ref_now[:, R_FREQ].copy(), self.nominal_plant, self.constants.law,
                            self.config.params.stiffness_min_nm_per_rad)
        return ControllerInputs(self.meas.copy(), self.reference_now(), self.nominal_stiffness(), self.xs.copy(),
                                self.time_s(), law, self.references, float(horizon_s))

    def reference_now(self) -> np.ndarray:
        """(N, 6) reference rows (REF_FIELDS) at the current step of each copy."""
        return self.arrays.ref_now.copy()

    def nominal_stiffness(self) -> np.ndarray:
        """(N,) stiffness [Nm/rad] from the bearing position and the nominal mechanism."""
        return stiffness_from_length(self.xs, self.nominal_mech)

    def time_s(self) -> np.ndarray:
        return self.steps * self.config.period_s

    def current_frequency_hz(self) -> np.ndarray:
        return self.arrays.ref_now[:, R_FREQ].copy()


@njit(cache=True)
def _residual_law(freq_hz, nominal_plant, law, k_min):
    """The residual task's stiffness law [Nm/rad] per copy, as the kernel computes it (>= k_min)."""
    out = np.empty(freq_hz.shape[0])
    for i in range(freq_hz.shape[0]):
        k = antiresonance_law(freq_hz[i], nominal_plant) if law == 0 else second_mode_law(freq_hz[i], nominal_plant)
        out[i] = k_min if k < k_min else k  # as the kernel clamps it
    return out
