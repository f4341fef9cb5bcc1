"""N copies of the VTS environment held as arrays: reset draws, reference tables, stepping.

Both the single `VTSEnv` (N = 1) and the native vector envs hold one
`VTSBatch`. Each copy draws from its own `numpy.random.Generator`, in the
same order whether it is stepped alone or in a batch, so N copies stepped
together equal N single envs with the same seeds.
"""

from __future__ import annotations

import math

import numpy as np

from ..controller import FRICTION_MODES
from ..mechanism import length_from_stiffness, stiffness_from_length
from ..params import P_IRM, P_IRP, P_MGLA, M_GIT
from ..references import REFERENCE_KINDS, R_FREQ, make_reference
from .config import EnvConfig, config_vector
from .kernel import INFO_FIELDS, observe_rows, step_parallel, step_serial

# Reference/noise tables hold this many steps (then slide). Fixed, not taken from the time limit:
# gym.make gives the limit to its wrapper, not to the env, and single and batched copies must
# draw the same noise sequence.
TABLE_STEPS = 1000


def draw_reference(config: EnvConfig, rng: np.random.Generator):
    """The fixed reference, or one drawn from `config.reference_family` with `rng`."""
    if config.reference is not None:
        return make_reference(config.reference)
    fam = config.reference_family
    kinds = list(fam.get("kinds", ["sine"]))
    f_lo, f_hi = fam.get("frequency_hz", [1.0, 3.0])
    a_lo, a_hi = fam.get("amplitude_deg", [10.0, 10.0])
    kind = kinds[int(rng.integers(len(kinds)))]
    amp = math.radians(rng.uniform(a_lo, a_hi))
    f = rng.uniform(f_lo, f_hi)
    if kind == "sine":
        return REFERENCE_KINDS["sine"](amp, f, rng.uniform(0.0, 2 * math.pi))
    if kind == "chirp":
        f2 = rng.uniform(f_lo, f_hi)
        return REFERENCE_KINDS["chirp"](amp, f, f2, 10.0)
    if kind == "steps":
        freqs = tuple(rng.uniform(f_lo, f_hi, size=3))
        return REFERENCE_KINDS["steps"](amp, freqs, 3.0, 0.5)
    # multisine: the dominant component carries 70 % of the amplitude
    f2 = rng.uniform(f_lo, f_hi)
    return REFERENCE_KINDS["multisine"]((0.7 * amp, 0.3 * amp), (f, f2),
                                        tuple(rng.uniform(0.0, 2 * math.pi, size=2)))


class VTSBatch:
    """State of N environment copies and their compiled step."""

    def __init__(self, config: EnvConfig, num_envs: int):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        self.config = config
        self.n = num_envs
        p = config.params
        self.nominal_plant = p.plant_vector(friction=False)
        self.nominal_mech = p.mechanism_vector()
        # the baseline's friction model: identified a, b (Table I) even if the plant has none
        self.friction_plant = p.plant_vector(friction=True)
        self.friction_mode = FRICTION_MODES.index(config.friction_mode)
        self.law = 0 if config.baseline_stiffness == "antiresonance" else 1
        self.dk_terms = 1 if config.baseline_dk_terms else 0
        self.gains = np.array(p.control_gains, dtype=np.float64)
        self.cfg = config_vector(config)
        self.margin = (config.preview_steps + 1) * config.preview_stride + 2
        self.table_len = TABLE_STEPS + self.margin
        n, L = num_envs, self.table_len
        self.states = np.zeros((n, 4))
        self.xs = np.full(n, length_from_stiffness(p.stiffness_max_nm_per_rad, self.nominal_mech))
        self.plants = np.tile(p.plant_vector(friction=config.friction), (n, 1))
        self.mechs = np.tile(self.nominal_mech, (n, 1))
        self.ref_tab = np.zeros((n, L, 6))
        self.noise_tab = np.zeros((n, L, 4))
        self.tab_start = np.zeros(n, dtype=np.int64)
        self.steps = np.zeros(n, dtype=np.int64)
        self.meas = np.zeros((n, 4))
        self.delay_buf = np.zeros((n, config.action_delay_steps, 2))
        self.obs = np.zeros((n, config.obs_dim), dtype=np.float32)
        self.rewards = np.zeros(n)
        self.terminated = np.zeros(n, dtype=np.bool_)
        self.info = np.zeros((n, len(INFO_FIELDS)))
        self.references = [None] * n
        self.rngs = [None] * n
        self._noise_std = np.array([config.sensor_noise.get("angle_rad", 0.0),
                                    config.sensor_noise.get("velocity_rad_per_s", 0.0)] * 2)
        self._step = step_parallel if num_envs > 1 else step_serial
        self._safe_steps = 0  # steps that certainly fit in every table before the next check

    # ----- pickling (checkpoints): the compiled step is looked up again on load -----
    def __getstate__(self):
        state = self.__dict__.copy()
        del state["_step"]
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._step = step_parallel if self.n > 1 else step_serial

    # ----- reset -----
    def reset_one(self, i: int, rng: np.random.Generator) -> None:
        """Draw a new episode for copy i: reference, plant mismatch, stiffness, start state."""
        c, p = self.config, self.config.params
        self.rngs[i] = rng
        ref = draw_reference(c, rng)
        self.references[i] = ref
        plant = p.plant_vector(friction=c.friction)
        mech = self.nominal_mech.copy()
        mm = c.mismatch
        if mm:
            factor = {key: rng.uniform(1.0 - mm.get(key, 0.0), 1.0 + mm.get(key, 0.0))
                      for key in ("pendulum_mass", "pendulum_inertia", "spring_stiffness", "drive_inertia")}
            true = p.replace(pendulum_mass_kg=p.pendulum_mass_kg * factor["pendulum_mass"],
                             pendulum_inertia_kg_m2=p.pendulum_inertia_kg_m2 * factor["pendulum_inertia"])
            plant[P_IRP] = true.I_rp
            plant[P_MGLA] = true.mgla
            plant[P_IRM] = p.I_rm * factor["drive_inertia"]
            mech[M_GIT] = self.nominal_mech[M_GIT] * factor["spring_stiffness"]
        self.plants[i] = plant
        self.mechs[i] = mech
        k0 = c.initial_stiffness_nm_per_rad
        if k0 is None:
            k0 = rng.uniform(p.stiffness_min_nm_per_rad, p.stiffness_max_nm_per_rad)
        self.xs[i] = length_from_stiffness(float(k0), self.nominal_mech)
        self.tab_start[i] = 0
        self.steps[i] = 0
        self._fill_tables(i)
        if c.initial_state == "reference":
            r = self.ref_tab[i, 0]
            k_true = stiffness_from_length(self.xs[i], mech)
            link_torque = plant[P_IRP] * r[2] + plant[P_MGLA] * math.sin(r[0])
            d_link_torque = plant[P_IRP] * r[3] + plant[P_MGLA] * math.cos(r[0]) * r[1]
            state = np.array([r[0], r[1], r[0] + link_torque / k_true, r[1] + d_link_torque / k_true])
            pert = rng.uniform(-c.initial_perturbation_rad, c.initial_perturbation_rad, size=2)
            state[[0, 2]] += pert
        else:
            state = np.zeros(4)
        self.states[i] = state
        self.delay_buf[i] = 0.0
        self._measure_and_observe(i)

    def set_start(self, i: int, state=None, bearing_position_m=None) -> None:
        """Replace copy i's drawn start: state (q_o, dq_o, q_i, dq_i) [rad, rad/s] and/or the bearing
        position [m] (within the active-length range). The reference, plant and noise draws are kept;
        used to replay an optimal-control solution whose start the optimizer chose."""
        p = self.config.params
        if bearing_position_m is not None:
            x = float(bearing_position_m)
            if not (math.isfinite(x) and p.active_length_min_m <= x <= p.active_length_max_m):
                raise ValueError(f"VTS env: bearing_position_m must lie in [{p.active_length_min_m}, "
                                 f"{p.active_length_max_m}] m, got {bearing_position_m!r}")
            self.xs[i] = x
        if state is not None:
            s = np.asarray(state, dtype=float)
            if s.shape != (4,) or not np.all(np.isfinite(s)):
                raise ValueError(f"VTS env: state must be 4 finite numbers (q_o, dq_o, q_i, dq_i), got {state!r}")
            self.states[i] = s
        self._measure_and_observe(i)

    def _measure_and_observe(self, i: int) -> None:
        """Copy i's measurement (state + this step's sensor noise) and its observation."""
        self.meas[i] = self.states[i] + self.noise_tab[i, self.steps[i] - self.tab_start[i]]
        observe_rows(np.array([i]), self.obs, self.meas, self.xs, self.nominal_mech, self.ref_tab,
                     self.tab_start, self.steps, self.config.preview_steps, self.config.preview_stride,
                     self.cfg[1], self.cfg[2])

    def _fill_tables(self, i: int) -> None:
        """Reference samples and sensor noise for steps tab_start[i] .. tab_start[i] + table_len."""
        period = self.config.period_s
        t = (self.tab_start[i] + np.arange(self.table_len)) * period
        self.ref_tab[i] = self.references[i].sample(t)
        if np.any(self._noise_std > 0):
            self.noise_tab[i] = self.rngs[i].normal(size=(self.table_len, 4)) * self._noise_std
        else:
            self.noise_tab[i] = 0.0

    def _extend_tables(self) -> None:
        """Slide the tables of copies that run past them (no time limit, or a long one)."""
        self._safe_steps -= 1
        if self._safe_steps > 0:
            return
        used = self.steps - self.tab_start
        for i in np.nonzero(used + self.margin >= self.table_len)[0]:
            keep = self.noise_tab[i, used[i]].copy()
            self.tab_start[i] = self.steps[i]
            self._fill_tables(i)
            self.noise_tab[i, 0] = keep  # the current measurement was already taken
        self._safe_steps = int(self.table_len - self.margin - (self.steps - self.tab_start).max())

    # ----- step -----
    def step(self, actions: np.ndarray) -> None:
        """Advance every copy one control period with actions (N, action_dim) in [-1, 1]."""
        self._extend_tables()
        self._step(self.config.mode_index, actions, self.delay_buf, self.states, self.xs, self.plants,
                   self.mechs, self.nominal_plant, self.nominal_mech, self.friction_plant, self.gains,
                   self.friction_mode, self.law, self.dk_terms, self.ref_tab, self.tab_start, self.steps, self.noise_tab,
                   self.meas, self.cfg, self.config.preview_steps, self.config.preview_stride, self.obs,
                   self.rewards, self.terminated, self.info)

    # ----- privileged reads for the model-based baseline -----
    def reference_now(self) -> np.ndarray:
        """(N, 6) reference rows (REF_FIELDS) at the current step of each copy."""
        return self.ref_tab[np.arange(self.n), self.steps - self.tab_start]

    def nominal_stiffness(self) -> np.ndarray:
        """(N,) stiffness [Nm/rad] from the bearing position and the nominal mechanism."""
        return stiffness_from_length(self.xs, self.nominal_mech)

    def time_s(self) -> np.ndarray:
        return self.steps * self.config.period_s

    def current_frequency_hz(self) -> np.ndarray:
        return self.reference_now()[:, R_FREQ]
