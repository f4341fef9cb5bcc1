"""Compiled step and reset of N environment copies.

One kernel serves the single env (N = 1, serial) and the native vector env
(parallel over copies), so both step identical arithmetic. A step is the
pipeline of one control period, each stage a small inline function:

    action -> commands (agent or in-env law: torque [Nm], bearing target [m]) (+ delay)
      -> plant (bearing + RK4 substeps, three energy terms)
      -> reward -> termination -> measurement -> observation

A reset turns the uniforms a copy drew from its own generator into a
reference (`references.ReferenceFamily`), a plant (mismatch), a stiffness and
a start state on the reference by inverse dynamics; see `VTSBatch.reset`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numba import njit, prange

from ..controller import antiresonance_law, compensate_friction, fl_torque, second_mode_law
from ..dynamics import drive_state_on_reference
from ..layout import M_GIT, P_COULOMB, P_IRM, P_IRP, P_MGLA, P_VISCOUS
from ..mechanism import length_from_stiffness, stiffness_from_length, stiffness_rates
from ..params import gravity_torque_nm, link_inertia_kg_m2
from ..reference_packing import family_pack, packed_angle, packed_row, reference_row, uniform_between
from ..sim import control_step_scalar
from .actions import stiffness_from_action, stiffness_from_residual_action
from .config import MODE_FULL, MODE_STIFFNESS
from .observation import (
    ANGLE_SCALE_RAD,
    ERROR_SCALE_RAD,
    FREQ_OFFSET_HZ,
    FREQ_SCALE_HZ,
    O_DQ_I,
    O_DQ_O,
    O_ERR,
    O_K,
    O_PREVIEW,
    O_Q_I,
    O_Q_O,
    O_REF,
    OBS_CLIP,
    REF_SCALES,
    VELOCITY_SCALE_RAD_PER_S,
)
from .packing import (
    C_DT_SUB,
    C_ENERGY_SCALE,
    C_K_MAX,
    C_K_MIN,
    C_LOG_REWARD,
    C_MAX_ANGLE,
    C_MAX_TORSION,
    C_MAX_VEL,
    C_PENALTY,
    C_PERIOD,
    C_RES_K,
    C_RES_TAU,
    C_TAU_MAX,
    C_TRACK_SCALE,
    C_W_ENERGY,
    C_W_TRACK,
)

if TYPE_CHECKING:
    from ..reference_packing import ReferenceArrays


# Per-step info columns, written once (raw figures, SI units).
# `nonfinite_torque` is 1.0 on a step whose computed torque was not finite (a diverged baseline
# law): 0 Nm was applied instead, and the record says so.
INFO_FIELDS = ("tracking_error_rad", "motion_energy_j", "setting_energy_j", "stiffness_work_j",
               "stiffness_nm_per_rad", "input_torque_nm", "nonfinite_torque")
I_ERR, I_EMOTION, I_ESET, I_WORK, I_K, I_TAU, I_NONFINITE = range(len(INFO_FIELDS))

# q_d and derivatives 1-4 of the observation, each over its scale
REF_SCALE_Q, REF_SCALE_DQ, REF_SCALE_DDQ, REF_SCALE_D3Q, REF_SCALE_D4Q = REF_SCALES


class CopyArrays(NamedTuple):
    """What each copy carries from step to step (leading axis: copy), mutated in place."""

    states: np.ndarray        # (N, 4) q_o, dq_o, q_i, dq_i [rad, rad/s]
    xs: np.ndarray            # (N,) bearing position [m]
    plants: np.ndarray        # (N, P) true plant (PLANT_FIELDS)
    mechs: np.ndarray         # (N, M) true mechanism (MECH_FIELDS)
    steps: np.ndarray         # (N,) int64 steps since reset
    meas: np.ndarray          # (N, 4) measured state
    ref_now: np.ndarray       # (N, 6) reference row (REF_FIELDS) at the current step
    delay_buf: np.ndarray     # (N, delay, 2) commands waiting to act: torque [Nm], bearing target [m]
    noise_tab: np.ndarray     # (N, L, 4) sensor noise of steps noise_start .. noise_start + L (L = 1 if none)
    noise_start: np.ndarray   # (N,) int64
    obs: np.ndarray           # (N, obs_dim) float32
    rewards: np.ndarray       # (N,)
    terminated: np.ndarray    # (N,) bool
    info: np.ndarray          # (N, len(INFO_FIELDS))


class Constants(NamedTuple):
    """What every copy shares: config scalars (C_* of `config_vector`), nominal model, switches."""

    cfg: np.ndarray
    nominal_plant: np.ndarray
    nominal_mech: np.ndarray
    friction_plant: np.ndarray  # the baseline's friction model (identified a, b)
    gains: np.ndarray           # eq. (22)
    mode: int                   # MODE_*
    law: int                    # residual mode's stiffness law: 0 antiresonance, 1 second mode
    friction_mode: int          # FRICTION_MODES index of the baseline's compensation
    dk_terms: bool
    preview_steps: int
    preview_stride: int
    has_noise: bool


class ResetSpec(NamedTuple):
    """How a reset turns a copy's uniforms into an episode (see `VTSBatch.reset`)."""

    family_kinds: np.ndarray      # (K,) int64 kind codes of the training family; empty for a fixed reference
    frequency_hz: np.ndarray      # (2,) family range [Hz]
    amplitude_deg: np.ndarray     # (2,) family range [deg]
    mismatch: np.ndarray          # (4,) relative half-ranges: pendulum mass, inertia, spring, drive inertia
    has_mismatch: bool
    pendulum: np.ndarray          # (6,) nominal mass [kg], lever^2 [m^2], inertia [kg m^2], g, length [m], com ratio
    draw_stiffness: bool          # initial stiffness uniform in [k_min, k_max], else fixed_stiffness
    fixed_stiffness: float        # [Nm/rad]
    on_reference: bool            # start on the reference by inverse dynamics (else at rest)
    perturbation_rad: float       # half-range of the start perturbation of q_o and q_i [rad]
    draw_friction: bool           # scale the plant's drive friction per episode (domain randomization)
    friction_scale: np.ndarray    # (2,) range of the factor [-]


@njit(cache=True, inline="always")
def _clip(v, lo, hi):
    return min(max(v, lo), hi)


@njit(cache=True, inline="always")
def _obs_value(v):
    return _clip(v, -OBS_CLIP, OBS_CLIP)


# ----- step stages (inline; they take the arrays they use) -----
@njit(cache=True, inline="always")
def _delayed_commands(tau, x_cmd, delay_buf, i):
    """The commands that reach the actuators this step: torque [Nm] and bearing target [m], either the
    ones just computed or the ones computed `delay` steps ago (FIFO). Every mode delays what reaches
    the actuators, the in-env torque law of the stiffness and residual tasks included, so a delay
    perturbs an agent and a baseline alike (protocol v3)."""
    delay = delay_buf.shape[1]
    if delay == 0:
        return tau, x_cmd
    d0 = delay_buf[i, 0, 0]
    d1 = delay_buf[i, 0, 1]
    for j in range(delay - 1):
        delay_buf[i, j, 0] = delay_buf[i, j + 1, 0]
        delay_buf[i, j, 1] = delay_buf[i, j + 1, 1]
    delay_buf[i, delay - 1, 0] = tau
    delay_buf[i, delay - 1, 1] = x_cmd
    return d0, d1


@njit(cache=True, inline="always")
def _stiffness_command(mode, law, cfg, nominal_plant, a0, a1, f_ref_hz):
    """Stiffness command [Nm/rad]: the agent's action, or (residual) the law's plus an offset."""
    k_min = cfg[C_K_MIN]
    k_max = cfg[C_K_MAX]
    if mode == MODE_FULL:
        return stiffness_from_action(a1, k_min, k_max)
    if mode == MODE_STIFFNESS:
        return stiffness_from_action(a0, k_min, k_max)
    k_law = antiresonance_law(f_ref_hz, nominal_plant) if law == 0 else second_mode_law(f_ref_hz, nominal_plant)
    return stiffness_from_residual_action(a1, k_law, cfg[C_RES_K], k_min, k_max)


@njit(cache=True, inline="always")
def _baseline_torque(meas, ref_now, i, k_nominal, nominal_plant, friction_plant, gains, friction_mode, period_s,
                     dk_dt, d2k_dt2):
    """Feedback-linearization torque [Nm] from the measured state and the nominal model."""
    u = fl_torque(meas[i, 0], meas[i, 1], meas[i, 2], meas[i, 3], k_nominal, ref_now[i, 0], ref_now[i, 1],
                  ref_now[i, 2], ref_now[i, 3], ref_now[i, 4], nominal_plant, gains[0], gains[1], gains[2],
                  gains[3], dk_dt, d2k_dt2)
    return compensate_friction(u, meas[i, 0], meas[i, 2], meas[i, 3], k_nominal, friction_plant, friction_mode,
                               period_s)


@njit(cache=True, inline="always")
def _reward(cfg, err, energy_j):
    cost = cfg[C_W_TRACK] * (err / cfg[C_TRACK_SCALE]) ** 2 + cfg[C_W_ENERGY] * energy_j / cfg[C_ENERGY_SCALE]
    return -math.log1p(cost) if cfg[C_LOG_REWARD] > 0.5 else -cost


@njit(cache=True, inline="always")
def _failed(cfg, q_o, dq_o, q_i, dq_i):
    """Termination: link angle, torsion or a velocity out of bounds, or a non-finite state."""
    return (abs(q_o) > cfg[C_MAX_ANGLE] or abs(q_o - q_i) > cfg[C_MAX_TORSION]
            or abs(dq_o) > cfg[C_MAX_VEL] or abs(dq_i) > cfg[C_MAX_VEL]
            or not (math.isfinite(q_o) and math.isfinite(dq_o) and math.isfinite(q_i) and math.isfinite(dq_i)))


@njit(cache=True, inline="always")
def _measure(states, noise_tab, noise_row, meas, i):
    """Measured state = true state + this step's sensor noise."""
    for j in range(4):
        meas[i, j] = states[i, j] + noise_tab[i, noise_row, j]


@njit(cache=True, inline="always")
def _observe_state(obs, meas, ref_now, i, k_nominal, cfg):
    """Observation entries of the measured state, stiffness, error and reference row (scaled, clipped)."""
    # scalar indexing only: array views inside the parallel loop cost atomic reference counts
    k_min = cfg[C_K_MIN]
    k_max = cfg[C_K_MAX]
    obs[i, O_Q_O] = _obs_value(meas[i, 0] / ANGLE_SCALE_RAD)
    obs[i, O_DQ_O] = _obs_value(meas[i, 1] / VELOCITY_SCALE_RAD_PER_S)
    obs[i, O_Q_I] = _obs_value(meas[i, 2] / ANGLE_SCALE_RAD)
    obs[i, O_DQ_I] = _obs_value(meas[i, 3] / VELOCITY_SCALE_RAD_PER_S)
    obs[i, O_K] = _obs_value((k_nominal - 0.5 * (k_max + k_min)) / (0.5 * (k_max - k_min)))
    obs[i, O_ERR] = _obs_value((ref_now[i, 0] - meas[i, 0]) / ERROR_SCALE_RAD)
    obs[i, O_REF] = _obs_value(ref_now[i, 0] / REF_SCALE_Q)
    obs[i, O_REF + 1] = _obs_value(ref_now[i, 1] / REF_SCALE_DQ)
    obs[i, O_REF + 2] = _obs_value(ref_now[i, 2] / REF_SCALE_DDQ)
    obs[i, O_REF + 3] = _obs_value(ref_now[i, 3] / REF_SCALE_D3Q)
    obs[i, O_REF + 4] = _obs_value(ref_now[i, 4] / REF_SCALE_D4Q)


@njit(cache=True, inline="always")
def _observe_copy(i, states, xs, steps, meas, ref_now, noise_tab, noise_start, obs, cfg, nominal_mech,
                  preview_steps, preview_stride, has_noise, r_amp, r_nseg, r_breaks, r_coeffs, r_theta0, r_terms,
                  r_ncomp):
    """Measurement and observation of copy i (ref_now must hold the current step's row)."""
    period = cfg[C_PERIOD]
    _measure(states, noise_tab, steps[i] - noise_start[i] if has_noise else 0, meas, i)
    _observe_state(obs, meas, ref_now, i, stiffness_from_length(xs[i], nominal_mech), cfg)
    for j in range(preview_steps):
        t = (steps[i] + (j + 1) * preview_stride) * period
        q_d = packed_angle(r_amp, r_nseg, r_breaks, r_coeffs, r_theta0, r_terms, r_ncomp, i, t)
        obs[i, O_PREVIEW + j] = _obs_value(q_d / REF_SCALE_Q)
    obs[i, O_PREVIEW + preview_steps] = _obs_value((ref_now[i, 5] - FREQ_OFFSET_HZ) / FREQ_SCALE_HZ)


@njit(cache=True)
def step_range(actions: np.ndarray, S: CopyArrays, K: Constants, R: ReferenceArrays, start: int, stop: int) -> None:
    """One control period of copies start .. stop - 1, in order."""
    _step_loop(actions, S.states, S.xs, S.plants, S.mechs, S.steps, S.meas, S.ref_now, S.delay_buf, S.noise_tab,
               S.noise_start, S.obs, S.rewards, S.terminated, S.info, K.cfg, K.nominal_plant, K.nominal_mech,
               K.friction_plant, K.gains, K.mode, K.law, K.friction_mode, K.dk_terms, K.preview_steps,
               K.preview_stride, K.has_noise, R.amplitude_rad, R.n_segments, R.breaks_s, R.coeffs, R.theta0_rad,
               R.n_terms, R.n_components, R.dominant, start, stop)


# The loop takes every array as its own argument and is compiled without numba's reference
# counting (_nrt=False: it allocates nothing, and the batch owns every array it touches). With
# counting, each inline stage that takes an array pays an atomic reference-count pair per copy:
# that halved the step rate on one thread and contends between threads.
@njit(cache=True, _nrt=False)  # type: ignore[call-overload]  # numba's private option
def _step_loop(actions, states, xs, plants, mechs, steps, meas, ref_now, delay_buf, noise_tab, noise_start, obs,
               rewards, terminated, info, cfg, nominal_plant, nominal_mech, friction_plant, gains, mode, law,
               friction_mode, dk_terms, preview_steps, preview_stride, has_noise, r_amp, r_nseg, r_breaks, r_coeffs,
               r_theta0, r_terms, r_ncomp, r_dom, start, stop):
    """action -> commands (+ delay) -> plant -> reference -> reward -> termination -> info -> observation."""
    period = cfg[C_PERIOD]
    dt_sub = cfg[C_DT_SUB]
    n_sub = int(round(period / dt_sub))
    tau_max = cfg[C_TAU_MAX]
    for i in range(start, stop):
        # commands: torque [Nm] and bearing target [m]
        a0 = _clip(actions[i, 0], -1.0, 1.0)
        a1 = _clip(actions[i, actions.shape[1] - 1], -1.0, 1.0)
        k_cmd = _stiffness_command(mode, law, cfg, nominal_plant, a0, a1, ref_now[i, 5])
        x_cmd = length_from_stiffness(k_cmd, nominal_mech)
        if mode == MODE_FULL:
            tau = a0 * tau_max
        else:
            dk = 0.0
            ddk = 0.0
            if dk_terms:  # stiffness rates from the bearing's motion toward its command
                dk, ddk = stiffness_rates(xs[i], x_cmd, period, nominal_mech)
            tau = _baseline_torque(meas, ref_now, i, stiffness_from_length(xs[i], nominal_mech), nominal_plant,
                                   friction_plant, gains, friction_mode, period, dk, ddk)
            if mode != MODE_STIFFNESS:  # residual torque
                tau += a0 * cfg[C_RES_TAU]
        tau, x_cmd = _delayed_commands(tau, x_cmd, delay_buf, i)
        tau = _clip(tau, -tau_max, tau_max)  # the actuator's limit binds agent and baseline alike
        nonfinite = 0.0
        if not math.isfinite(tau):  # a diverged baseline never poisons the state; recorded below
            tau = 0.0
            nonfinite = 1.0
        # plant
        q_o, dq_o, q_i, dq_i, x, e_m, e_s, w_k = control_step_scalar(
            states[i, 0], states[i, 1], states[i, 2], states[i, 3], xs[i], tau, x_cmd, plants[i], mechs[i],
            dt_sub, n_sub)
        states[i, 0], states[i, 1], states[i, 2], states[i, 3] = q_o, dq_o, q_i, dq_i
        xs[i] = x
        steps[i] += 1
        # reward and termination on the true state
        packed_row(r_amp, r_nseg, r_breaks, r_coeffs, r_theta0, r_terms, r_ncomp, r_dom, i, steps[i] * period,
                   ref_now, i)
        err = ref_now[i, 0] - q_o
        reward = _reward(cfg, err, e_m + e_s + w_k)
        bad = _failed(cfg, q_o, dq_o, q_i, dq_i)
        if bad:
            reward -= cfg[C_PENALTY]
            if not math.isfinite(reward):
                reward = -cfg[C_PENALTY]
        terminated[i] = bad
        rewards[i] = reward
        info[i, I_ERR] = err
        info[i, I_EMOTION] = e_m
        info[i, I_ESET] = e_s
        info[i, I_WORK] = w_k
        info[i, I_K] = stiffness_from_length(x, mechs[i])
        info[i, I_TAU] = tau
        info[i, I_NONFINITE] = nonfinite
        _observe_copy(i, states, xs, steps, meas, ref_now, noise_tab, noise_start, obs, cfg, nominal_mech,
                      preview_steps, preview_stride, has_noise, r_amp, r_nseg, r_breaks, r_coeffs, r_theta0, r_terms,
                      r_ncomp)


CHUNK = 32  # copies per task of the parallel step


# The parallel step hands chunks to `step_range` as a function call, not inlined: numba 0.68 loses
# writes made through a named tuple's arrays directly inside a prange body (tests/test_env.py
# checks serial == parallel), and one call per chunk keeps the cost of passing the tuples small.
@njit(cache=True, parallel=True)
def step_parallel(actions: np.ndarray, S: CopyArrays, K: Constants, R: ReferenceArrays) -> None:
    """One control period of every copy, chunks of CHUNK copies on numba's threads."""
    n = S.states.shape[0]
    for c in prange((n + CHUNK - 1) // CHUNK):
        step_range(actions, S, K, R, c * CHUNK, min(n, (c + 1) * CHUNK))


@njit(cache=True)
def step_active(actions: np.ndarray, S: CopyArrays, K: Constants, R: ReferenceArrays, active: np.ndarray) -> None:
    """One control period of the copies whose `active` flag is set, in order, each run of consecutive
    active copies as one `step_range`; the others keep their state (a finished episode stays finished)."""
    n = S.states.shape[0]
    i = 0
    while i < n:
        if not active[i]:
            i += 1
            continue
        j = i
        while j < n and active[j]:
            j += 1
        step_range(actions, S, K, R, i, j)
        i = j


# ----- reset -----
@njit(cache=True)
def _factor(half_range, u):
    """Uniform in [1 - h, 1 + h] from u in [0, 1), as numpy's Generator.uniform computes it."""
    return uniform_between(1.0 - half_range, 1.0 + half_range, u)


@njit(cache=True)
def reset_copies(indices: np.ndarray, kinds: np.ndarray, uniforms: np.ndarray, perturbations: np.ndarray,
                 S: CopyArrays, K: Constants, R: ReferenceArrays, G: ResetSpec, ref_params: np.ndarray) -> None:
    """Start a new episode for each copy in `indices` from its draws.

    kinds[i]: index into G.family_kinds (ignored for a fixed reference); uniforms[i]: the
    reference's, then the mismatch factors' (4, if any), then the initial stiffness's (if drawn), then
    the friction factor's (if drawn: appended last, so the other draws keep their places in the stream);
    perturbations[i]: the start perturbation's two. `ref_params[i]` receives the drawn reference's
    parameters (see `ReferenceFamily.reference`).
    """
    for i in indices:
        u = 0
        if G.family_kinds.shape[0] > 0:
            u = family_pack(R, i, G.family_kinds[kinds[i]], uniforms[i], G.frequency_hz[0], G.frequency_hz[1],
                            G.amplitude_deg[0], G.amplitude_deg[1], ref_params[i])
        if G.has_mismatch:
            mass = G.pendulum[0] * _factor(G.mismatch[0], uniforms[i, u])
            inertia = G.pendulum[2] * _factor(G.mismatch[1], uniforms[i, u + 1])
            S.plants[i, P_IRP] = link_inertia_kg_m2(mass, G.pendulum[1], inertia)
            S.plants[i, P_MGLA] = gravity_torque_nm(mass, G.pendulum[3], G.pendulum[4], G.pendulum[5])
            S.plants[i, P_IRM] = K.nominal_plant[P_IRM] * _factor(G.mismatch[3], uniforms[i, u + 3])
            S.mechs[i, M_GIT] = K.nominal_mech[M_GIT] * _factor(G.mismatch[2], uniforms[i, u + 2])
            u += 4
        k0 = G.fixed_stiffness
        if G.draw_stiffness:
            k0 = K.cfg[C_K_MIN] + (K.cfg[C_K_MAX] - K.cfg[C_K_MIN]) * uniforms[i, u]
        S.xs[i] = length_from_stiffness(k0, K.nominal_mech)
        if G.draw_friction:
            u += 1 if G.draw_stiffness else 0
            scale = uniform_between(G.friction_scale[0], G.friction_scale[1], uniforms[i, u])
            # the factor's base is Table I's a, b: the baseline's identified friction model
            S.plants[i, P_COULOMB] = K.friction_plant[P_COULOMB] * scale
            S.plants[i, P_VISCOUS] = K.friction_plant[P_VISCOUS] * scale
        S.steps[i] = 0
        S.noise_start[i] = 0
        # before the first command arrives: no torque and the mid-range stiffness (a zero action's)
        x_idle = length_from_stiffness(stiffness_from_action(0.0, K.cfg[C_K_MIN], K.cfg[C_K_MAX]), K.nominal_mech)
        for j in range(S.delay_buf.shape[1]):
            S.delay_buf[i, j, 0] = 0.0
            S.delay_buf[i, j, 1] = x_idle
        reference_row(R, i, 0.0, S.ref_now, i)
        if G.on_reference:
            q_i, dq_i = drive_state_on_reference(
                S.ref_now[i, 0], S.ref_now[i, 1], S.ref_now[i, 2], S.ref_now[i, 3], S.plants[i, P_IRP],
                S.plants[i, P_MGLA], stiffness_from_length(S.xs[i], S.mechs[i]))
            lo = -G.perturbation_rad
            span = G.perturbation_rad - lo
            S.states[i, 0] = S.ref_now[i, 0] + (lo + span * perturbations[i, 0])
            S.states[i, 1] = S.ref_now[i, 1]
            S.states[i, 2] = q_i + (lo + span * perturbations[i, 1])
            S.states[i, 3] = dq_i
        else:
            for j in range(4):
                S.states[i, j] = 0.0
    observe(indices, S, K, R)


@njit(cache=True)
def observe(indices: np.ndarray, S: CopyArrays, K: Constants, R: ReferenceArrays) -> None:
    """Measurement and observation of the given copies (after their state was set)."""
    for i in indices:
        _observe_copy(i, S.states, S.xs, S.steps, S.meas, S.ref_now, S.noise_tab, S.noise_start, S.obs, K.cfg,
                      K.nominal_mech, K.preview_steps, K.preview_stride, K.has_noise, R.amplitude_rad,
                      R.n_segments, R.breaks_s, R.coeffs, R.theta0_rad, R.n_terms, R.n_components)
