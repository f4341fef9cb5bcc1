"""Compiled step of N environment copies: actuation, plant, reward, termination, observation.

One function serves the single env (N = 1, serial) and the native vector env
(parallel over copies), so both step identical arithmetic. It reads as the
pipeline of one control period:

    action -> (delay) -> torque and stiffness command (agent or baseline)
           -> plant (bearing + RK4 substeps, three energy terms)
           -> tracking error and reward -> termination -> measurement -> observation
"""

from __future__ import annotations

import math
import types

from numba import njit, prange

from ..controller import antiresonance_law, compensate_friction, fl_torque, second_mode_law
from ..mechanism import length_from_stiffness, stiffness_from_length, stiffness_rates
from ..sim import control_step_scalar
from .config import (C_DT_SUB, C_ENERGY_SCALE, C_K_MAX, C_K_MIN, C_LOG_REWARD, C_MAX_ANGLE, C_MAX_TORSION,
                     C_MAX_VEL, C_PENALTY, C_PERIOD, C_RES_K, C_RES_TAU, C_TAU_MAX, C_TRACK_SCALE, C_W_ENERGY,
                     C_W_TRACK, ERROR_SCALE_RAD, FREQ_OFFSET_HZ, FREQ_SCALE_HZ, MODE_FULL,
                     MODE_RESIDUAL, MODE_STIFFNESS, O_PREVIEW, OBS_CLIP, REF_SCALES, ANGLE_SCALE_RAD,
                     VELOCITY_SCALE_RAD_PER_S)

# Per-step info columns, written once (raw figures, SI units).
INFO_FIELDS = ("tracking_error_rad", "motion_energy_j", "setting_energy_j", "stiffness_work_j",
               "stiffness_nm_per_rad", "input_torque_nm")
I_ERR, I_EMOTION, I_ESET, I_WORK, I_K, I_TAU = range(len(INFO_FIELDS))

_RS0, _RS1, _RS2, _RS3, _RS4 = REF_SCALES


@njit(cache=True, inline="always")
def _clip(v, lo, hi):
    return min(max(v, lo), hi)


@njit(cache=True, inline="always")
def _obs_value(v):
    return _clip(v, -OBS_CLIP, OBS_CLIP)


@njit(cache=True)
def observe_one(i, obs, meas, xs, nominal_mech, ref_tab, row, preview_steps, preview_stride, k_min, k_max):
    """Fill obs[i] from the measured state and the reference table row `row`."""
    # Scalar indexing only: array views inside the parallel loop cost atomic reference counts.
    k = stiffness_from_length(xs[i], nominal_mech)
    k_mid = 0.5 * (k_max + k_min)
    k_half = 0.5 * (k_max - k_min)
    obs[i, 0] = _obs_value(meas[i, 0] / ANGLE_SCALE_RAD)
    obs[i, 1] = _obs_value(meas[i, 1] / VELOCITY_SCALE_RAD_PER_S)
    obs[i, 2] = _obs_value(meas[i, 2] / ANGLE_SCALE_RAD)
    obs[i, 3] = _obs_value(meas[i, 3] / VELOCITY_SCALE_RAD_PER_S)
    obs[i, 4] = _obs_value((k - k_mid) / k_half)
    obs[i, 5] = _obs_value((ref_tab[i, row, 0] - meas[i, 0]) / ERROR_SCALE_RAD)
    obs[i, 6] = _obs_value(ref_tab[i, row, 0] / _RS0)
    obs[i, 7] = _obs_value(ref_tab[i, row, 1] / _RS1)
    obs[i, 8] = _obs_value(ref_tab[i, row, 2] / _RS2)
    obs[i, 9] = _obs_value(ref_tab[i, row, 3] / _RS3)
    obs[i, 10] = _obs_value(ref_tab[i, row, 4] / _RS4)
    for j in range(preview_steps):
        obs[i, O_PREVIEW + j] = _obs_value(ref_tab[i, row + (j + 1) * preview_stride, 0] / _RS0)
    obs[i, O_PREVIEW + preview_steps] = _obs_value((ref_tab[i, row, 5] - FREQ_OFFSET_HZ) / FREQ_SCALE_HZ)


@njit(cache=True, inline="always")
def baseline_torque(i, meas, k_nominal, ref_tab, row, nominal_plant, friction_plant, gains, friction_mode,
                    period_s, dk_dt, d2k_dt2):
    """Feedback-linearization torque from the measured state and the nominal model."""
    u = fl_torque(meas[i, 0], meas[i, 1], meas[i, 2], meas[i, 3], k_nominal, ref_tab[i, row, 0],
                  ref_tab[i, row, 1], ref_tab[i, row, 2], ref_tab[i, row, 3], ref_tab[i, row, 4], nominal_plant,
                  gains[0], gains[1], gains[2], gains[3], dk_dt, d2k_dt2)
    return compensate_friction(u, meas[i, 0], meas[i, 2], meas[i, 3], k_nominal, friction_plant, friction_mode,
                               period_s)


def _step(mode, actions, delay_buf, states, xs, plants, mechs, nominal_plant, nominal_mech, friction_plant,
          gains, friction_mode, law, dk_terms, ref_tab, tab_start, steps, noise_tab, meas, cfg, preview_steps,
          preview_stride, obs, rewards, terminated, info):
    n = states.shape[0]
    delay = delay_buf.shape[1]
    n_sub = int(round(cfg[C_PERIOD] / cfg[C_DT_SUB]))
    tau_max = cfg[C_TAU_MAX]
    k_min = cfg[C_K_MIN]
    k_max = cfg[C_K_MAX]
    for i in prange(n):
        # 1. action, optionally delayed by `delay` steps (FIFO)
        a0 = _clip(actions[i, 0], -1.0, 1.0)
        a1 = _clip(actions[i, actions.shape[1] - 1], -1.0, 1.0)
        if delay > 0:
            d0 = delay_buf[i, 0, 0]
            d1 = delay_buf[i, 0, 1]
            for j in range(delay - 1):
                delay_buf[i, j, 0] = delay_buf[i, j + 1, 0]
                delay_buf[i, j, 1] = delay_buf[i, j + 1, 1]
            delay_buf[i, delay - 1, 0] = a0
            delay_buf[i, delay - 1, 1] = a1
            a0, a1 = d0, d1
        # 2. torque and stiffness command
        row = steps[i] - tab_start[i]
        k_nominal = stiffness_from_length(xs[i], nominal_mech)
        if mode == MODE_FULL:
            k_cmd = k_min + 0.5 * (a1 + 1.0) * (k_max - k_min)
        elif mode == MODE_STIFFNESS:
            k_cmd = k_min + 0.5 * (a0 + 1.0) * (k_max - k_min)
        else:  # MODE_RESIDUAL
            f_ref = ref_tab[i, row, 5]
            k_law = antiresonance_law(f_ref, nominal_plant) if law == 0 else second_mode_law(f_ref, nominal_plant)
            if k_law < k_min:
                k_law = k_min
            k_cmd = _clip(k_law + a1 * cfg[C_RES_K], k_min, k_max)
        x_cmd = length_from_stiffness(k_cmd, nominal_mech)
        if mode == MODE_FULL:
            tau = a0 * tau_max
        else:
            dk = 0.0
            ddk = 0.0
            if dk_terms:  # stiffness rates from the bearing's motion toward its command
                dk, ddk = stiffness_rates(xs[i], x_cmd, cfg[C_PERIOD], nominal_mech)
            tau = baseline_torque(i, meas, k_nominal, ref_tab, row, nominal_plant, friction_plant, gains,
                                  friction_mode, cfg[C_PERIOD], dk, ddk)
            if mode == MODE_RESIDUAL:
                tau += a0 * cfg[C_RES_TAU]
        tau = _clip(tau, -tau_max, tau_max)  # the actuator's limit binds agent and baseline alike
        if not math.isfinite(tau):  # a diverged baseline never poisons the state
            tau = 0.0
        # 3. plant
        q_o, dq_o, q_i, dq_i, x, e_m, e_s, w_k = control_step_scalar(
            states[i, 0], states[i, 1], states[i, 2], states[i, 3], xs[i], tau, x_cmd, plants[i], mechs[i], cfg[C_DT_SUB], n_sub)
        states[i, 0], states[i, 1], states[i, 2], states[i, 3] = q_o, dq_o, q_i, dq_i
        xs[i] = x
        steps[i] += 1
        row += 1
        # 4. tracking and reward (true state)
        err = ref_tab[i, row, 0] - q_o
        e_total = e_m + e_s + w_k
        cost = (cfg[C_W_TRACK] * (err / cfg[C_TRACK_SCALE]) ** 2
                + cfg[C_W_ENERGY] * e_total / cfg[C_ENERGY_SCALE])
        reward = -math.log1p(cost) if cfg[C_LOG_REWARD] > 0.5 else -cost
        # 5. termination
        bad = (abs(q_o) > cfg[C_MAX_ANGLE] or abs(q_o - q_i) > cfg[C_MAX_TORSION]
               or abs(dq_o) > cfg[C_MAX_VEL] or abs(dq_i) > cfg[C_MAX_VEL]
               or not (math.isfinite(q_o) and math.isfinite(dq_o) and math.isfinite(q_i) and math.isfinite(dq_i)))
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
        # 6. measurement and observation
        meas[i, 0] = q_o + noise_tab[i, row, 0]
        meas[i, 1] = dq_o + noise_tab[i, row, 1]
        meas[i, 2] = q_i + noise_tab[i, row, 2]
        meas[i, 3] = dq_i + noise_tab[i, row, 3]
        observe_one(i, obs, meas, xs, nominal_mech, ref_tab, row, preview_steps, preview_stride, k_min, k_max)


def _named_copy(fn, name):
    """A copy of `fn` under another name: numba's on-disk cache is keyed by the function's
    qualified name, and two dispatchers of one function would load each other's code."""
    code = fn.__code__.replace(co_name=name)
    if hasattr(code, "co_qualname"):  # Python >= 3.11
        code = code.replace(co_qualname=name)
    copy = types.FunctionType(code, fn.__globals__, name, fn.__defaults__, fn.__closure__)
    copy.__qualname__ = name
    return copy


step_serial = njit(cache=True)(_named_copy(_step, "step_serial"))
step_parallel = njit(cache=True, parallel=True)(_named_copy(_step, "step_parallel"))


@njit(cache=True)
def observe_rows(indices, obs, meas, xs, nominal_mech, ref_tab, tab_start, steps, preview_steps,
                 preview_stride, k_min, k_max):
    """Fill obs for the given env indices (used after reset)."""
    for i in indices:
        observe_one(i, obs, meas, xs, nominal_mech, ref_tab, steps[i] - tab_start[i], preview_steps,
                    preview_stride, k_min, k_max)
