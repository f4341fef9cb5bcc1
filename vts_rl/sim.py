"""One control period of the plant: counter bearing, RK4 substeps and energy terms.

The control input is held for one control period (zero-order hold) and split
into `n_sub` RK4 substeps. In each substep the counter bearing first moves
toward its command (bounded speed), the two stiffness-change energy terms are
booked at the torsion of that instant, then the drive train is integrated
with the new stiffness held.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .dynamics import rk4_scalar
from .mechanism import move_bearing, setting_energy_j, stiffness_from_length, stiffness_work_j

# Order of the per-step energy terms, written once.
ENERGY_NAMES = ("motion_energy_j", "setting_energy_j", "stiffness_work_j")
E_MOTION, E_SETTING, E_WORK = range(3)


@njit(cache=True, inline="always")
def control_step_scalar(q_o: float, dq_o: float, q_i: float, dq_i: float, x_m: float, tau_nm: float, x_cmd_m: float,
                        plant: np.ndarray, mech: np.ndarray, dt_sub_s: float,
                        n_sub: int) -> tuple[float, float, float, float, float, float, float, float]:
    """Advance one control period. Returns (q_o, dq_o, q_i, dq_i, x, E_motion, E_setting, W_k)."""
    e_motion = 0.0
    e_setting = 0.0
    w_stiffness = 0.0
    k = stiffness_from_length(x_m, mech)
    for _ in range(n_sub):
        x_new = move_bearing(x_m, x_cmd_m, dt_sub_s, mech)
        if x_new != x_m:
            k_new = stiffness_from_length(x_new, mech)
            torsion = q_o - q_i
            e_setting += setting_energy_j(k * torsion, x_new - x_m, mech)
            w_stiffness += stiffness_work_j(k_new - k, torsion)
            x_m = x_new
            k = k_new
        q_o, dq_o, q_i, dq_i, e = rk4_scalar(q_o, dq_o, q_i, dq_i, tau_nm, k, plant, dt_sub_s)
        e_motion += e
    return q_o, dq_o, q_i, dq_i, x_m, e_motion, e_setting, w_stiffness


@njit(cache=True)
def control_step(state: np.ndarray, x_m: float, tau_nm: float, x_cmd_m: float, plant: np.ndarray, mech: np.ndarray,
                 dt_sub_s: float, n_sub: int) -> tuple[np.ndarray, float, np.ndarray]:
    """One control period of one plant. Returns (state (4,), x [m], energies (3,) [J])."""
    r = control_step_scalar(state[0], state[1], state[2], state[3], x_m, tau_nm, x_cmd_m,
                            plant, mech, dt_sub_s, n_sub)
    return np.array([r[0], r[1], r[2], r[3]]), r[4], np.array([r[5], r[6], r[7]])


@njit(cache=True, parallel=True)
def control_step_batch(states: np.ndarray, x_m: np.ndarray, tau_nm: np.ndarray, x_cmd_m: np.ndarray,
                       plants: np.ndarray, mechs: np.ndarray, dt_sub_s: float, n_sub: int,
                       energies: np.ndarray) -> None:
    """One control period of N plants, in place.

    states (N, 4) and x_m (N,) are updated; energies (N, 3) receives the
    ENERGY_NAMES terms of this period. Row i equals `control_step` of row i.
    """
    for i in prange(states.shape[0]):
        r = control_step_scalar(states[i, 0], states[i, 1], states[i, 2], states[i, 3], x_m[i],
                                tau_nm[i], x_cmd_m[i], plants[i], mechs[i], dt_sub_s, n_sub)
        states[i, 0], states[i, 1], states[i, 2], states[i, 3] = r[0], r[1], r[2], r[3]
        x_m[i] = r[4]
        energies[i, 0], energies[i, 1], energies[i, 2] = r[5], r[6], r[7]
