"""Extended VTS drive-train dynamics, eq. (4)/(5), as pure compiled functions.

Convention (physics-notes.md): the pendulum hangs, q_o = 0 is straight down.

    I_rp q_o'' + mgla sin(q_o) + k (q_o - q_i) = 0                     (link side)
    I_rm q_i'' - k (q_o - q_i) = tau_i - tau_fr(dq_i)                  (drive side)

with the optional drive-side friction tau_fr = a tanh(dq_i / v_eps) + b dq_i
(Table I a, b; the tanh regularises a*sign). Friction is off when a = b = 0 in
the plant vector (see `VTSParams.plant_vector`).

No gym and no random numbers here: functions of (state, input, plant) only.
The stiffness k [Nm/rad] is an input, held constant over one RK4 step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, vectorize

from .layout import P_COULOMB, P_IRM, P_IRP, P_MGLA, P_VEPS, P_VISCOUS
from .typing_aliases import ArrayLike

# State order, eq. (16) of the paper. Written once, used everywhere.
STATE_NAMES = ("q_o", "dq_o", "q_i", "dq_i")
STATE_UNITS = ("rad", "rad/s", "rad", "rad/s")
Q_O, DQ_O, Q_I, DQ_I = range(4)
STATE_DIM = 4


@njit(cache=True, fastmath=False, inline="always")
def accelerations(q_o: float, dq_o: float, q_i: float, dq_i: float, tau_nm: float, k_nm_per_rad: float,
                  plant: np.ndarray) -> tuple[float, float]:
    """(q_o'', q_i'') [rad/s^2] of the extended model for one state."""
    spring_nm = k_nm_per_rad * (q_o - q_i)
    ddq_o = -(plant[P_MGLA] * math.sin(q_o) + spring_nm) / plant[P_IRP]
    friction_nm = plant[P_VISCOUS] * dq_i
    if plant[P_COULOMB] != 0.0:  # skip the costly tanh for a frictionless plant
        friction_nm += plant[P_COULOMB] * math.tanh(dq_i / plant[P_VEPS])
    ddq_i = (tau_nm + spring_nm - friction_nm) / plant[P_IRM]
    return ddq_o, ddq_i


@njit(cache=True, inline="always")
def link_torque_core(q: float, dq: float, ddq: float, d3q: float, d4q: float, inertia_kg_m2: float,
                     mgla_nm: float) -> tuple[float, float, float]:
    """The spring torque that keeps the link on q(t), tau_o = I_rp q'' + mgla sin q [Nm] (eq. 4 solved for
    the torsion torque), and its first two time derivatives [Nm/s, Nm/s^2]; q and its derivatives 1-4
    [rad, rad/s, ...]. Scalars; the one source of this formula (`link_torque_ufuncs` for arrays)."""
    s = math.sin(q)
    c = math.cos(q)
    return (inertia_kg_m2 * ddq + mgla_nm * s, inertia_kg_m2 * d3q + mgla_nm * c * dq,
            inertia_kg_m2 * d4q + mgla_nm * (c * ddq - s * (dq * dq)))


_F8_7 = ["float64(float64, float64, float64, float64, float64, float64, float64)"]


@vectorize(_F8_7, cache=True)
def _link_torque(q, dq, ddq, d3q, d4q, inertia_kg_m2, mgla_nm):
    return link_torque_core(q, dq, ddq, d3q, d4q, inertia_kg_m2, mgla_nm)[0]


@vectorize(_F8_7, cache=True)
def _link_torque_rate(q, dq, ddq, d3q, d4q, inertia_kg_m2, mgla_nm):
    return link_torque_core(q, dq, ddq, d3q, d4q, inertia_kg_m2, mgla_nm)[1]


@vectorize(_F8_7, cache=True)
def _link_torque_accel(q, dq, ddq, d3q, d4q, inertia_kg_m2, mgla_nm):
    return link_torque_core(q, dq, ddq, d3q, d4q, inertia_kg_m2, mgla_nm)[2]


def link_torque_ufuncs(q: ArrayLike, dq: ArrayLike, ddq: ArrayLike, d3q: ArrayLike, d4q: ArrayLike,
                       inertia_kg_m2: float, mgla_nm: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`link_torque_core` over arrays (numpy broadcasting): (tau_o [Nm], its rate [Nm/s], its second
    derivative [Nm/s^2])."""
    args = (q, dq, ddq, d3q, d4q, inertia_kg_m2, mgla_nm)
    return _link_torque(*args), _link_torque_rate(*args), _link_torque_accel(*args)


@njit(cache=True, inline="always")
def drive_state_on_reference(q_o: float, dq_o: float, ddq_o: float, d3q_o: float, inertia_kg_m2: float,
                             mgla_nm: float, k_nm_per_rad: float) -> tuple[float, float]:
    """(q_i [rad], dq_i [rad/s]) that keep the link on q_o(t) at stiffness k [Nm/rad]: by eq. (4) the spring
    must deliver tau_o (`link_torque_core`), so q_i = q_o + tau_o / k (and its derivative). Scalars."""
    link_torque, d_link_torque, _ = link_torque_core(q_o, dq_o, ddq_o, d3q_o, 0.0, inertia_kg_m2, mgla_nm)
    return q_o + link_torque / k_nm_per_rad, dq_o + d_link_torque / k_nm_per_rad


@njit(cache=True)
def rhs(state: np.ndarray, tau_nm: float, k_nm_per_rad: float, plant: np.ndarray) -> np.ndarray:
    """Time derivative of `state` (STATE_NAMES order) as a new array."""
    ddq_o, ddq_i = accelerations(state[0], state[1], state[2], state[3], tau_nm, k_nm_per_rad, plant)
    return np.array([state[1], ddq_o, state[3], ddq_i])


@njit(cache=True, inline="always")
def rk4_scalar(q_o: float, dq_o: float, q_i: float, dq_i: float, tau_nm: float, k_nm_per_rad: float,
               plant: np.ndarray, dt_s: float) -> tuple[float, float, float, float, float]:
    """One classical RK4 step with tau and k held.

    Returns the new state and the drive's motion energy over the step,
    integral |tau_i dq_i/dt| dt [J] (the paper's E_m,i), by the same RK4
    quadrature weights applied to the stage drive velocities.
    """
    a1o, a1i = accelerations(q_o, dq_o, q_i, dq_i, tau_nm, k_nm_per_rad, plant)
    h = 0.5 * dt_s
    v2o = dq_o + h * a1o
    v2i = dq_i + h * a1i
    a2o, a2i = accelerations(q_o + h * dq_o, v2o, q_i + h * dq_i, v2i, tau_nm, k_nm_per_rad, plant)
    v3o = dq_o + h * a2o
    v3i = dq_i + h * a2i
    a3o, a3i = accelerations(q_o + h * v2o, v3o, q_i + h * v2i, v3i, tau_nm, k_nm_per_rad, plant)
    v4o = dq_o + dt_s * a3o
    v4i = dq_i + dt_s * a3i
    a4o, a4i = accelerations(q_o + dt_s * v3o, v4o, q_i + dt_s * v3i, v4i, tau_nm, k_nm_per_rad, plant)
    s = dt_s / 6.0
    new_q_o = q_o + s * (dq_o + 2.0 * v2o + 2.0 * v3o + v4o)
    new_dq_o = dq_o + s * (a1o + 2.0 * a2o + 2.0 * a3o + a4o)
    new_q_i = q_i + s * (dq_i + 2.0 * v2i + 2.0 * v3i + v4i)
    new_dq_i = dq_i + s * (a1i + 2.0 * a2i + 2.0 * a3i + a4i)
    energy_j = s * abs(tau_nm) * (abs(dq_i) + 2.0 * abs(v2i) + 2.0 * abs(v3i) + abs(v4i))
    return new_q_o, new_dq_o, new_q_i, new_dq_i, energy_j


@njit(cache=True)
def rk4_step(state: np.ndarray, tau_nm: float, k_nm_per_rad: float, plant: np.ndarray,
             dt_s: float) -> np.ndarray:
    """One RK4 step of one state (shape (4,)); returns the new state."""
    r = rk4_scalar(state[0], state[1], state[2], state[3], tau_nm, k_nm_per_rad, plant, dt_s)
    return np.array([r[0], r[1], r[2], r[3]])


@njit(cache=True)
def rk4_step_batch(states: np.ndarray, tau_nm: np.ndarray, k_nm_per_rad: np.ndarray, plants: np.ndarray,
                   dt_s: float) -> np.ndarray:
    """One RK4 step of N states at once.

    states (N, 4); tau_nm, k_nm_per_rad (N,); plants (N, len(PLANT_FIELDS)).
    Returns the new (N, 4) array; row i equals rk4_step of row i.
    """
    out = np.empty_like(states)
    for i in range(states.shape[0]):
        r = rk4_scalar(states[i, 0], states[i, 1], states[i, 2], states[i, 3],
                       tau_nm[i], k_nm_per_rad[i], plants[i], dt_s)
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = r[0], r[1], r[2], r[3]
    return out


@njit(cache=True)
def integrate(state0: np.ndarray, tau_nm: float, k_nm_per_rad: float, plant: np.ndarray, dt_s: float,
              n_steps: int) -> np.ndarray:
    """Fixed-step RK4 trajectory with held tau and k: array (n_steps + 1, 4)."""
    traj = np.empty((n_steps + 1, 4))
    traj[0] = state0
    q_o, dq_o, q_i, dq_i = state0[0], state0[1], state0[2], state0[3]
    for n in range(n_steps):
        q_o, dq_o, q_i, dq_i, _ = rk4_scalar(q_o, dq_o, q_i, dq_i, tau_nm, k_nm_per_rad, plant, dt_s)
        traj[n + 1, 0], traj[n + 1, 1], traj[n + 1, 2], traj[n + 1, 3] = q_o, dq_o, q_i, dq_i
    return traj


def mechanical_energy_j(states: np.ndarray, k_nm_per_rad: float | np.ndarray, plant: np.ndarray) -> np.ndarray:
    """Kinetic + gravity + spring energy [J] of states (..., 4); zero hanging at rest."""
    s = np.asarray(states, dtype=float)
    kinetic = 0.5 * plant[P_IRP] * s[..., DQ_O] ** 2 + 0.5 * plant[P_IRM] * s[..., DQ_I] ** 2
    gravity = plant[P_MGLA] * (1.0 - np.cos(s[..., Q_O]))
    spring = 0.5 * k_nm_per_rad * (s[..., Q_O] - s[..., Q_I]) ** 2
    return kinetic + gravity + spring
