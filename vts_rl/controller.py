"""Feedback linearization of the extended model (Section V.A) as pure compiled functions.

With beta = mgla/I_rp and kappa = k/I_rp (physics-notes.md, corrected eq. 17-20):

    z1 = x1, z2 = x2
    z3 = -beta sin(x1) - kappa (x1 - x3)
    z4 = -beta x2 cos(x1) - kappa (x2 - x4)
    z4' = a(x) + (kappa / I_rm) u
    a(x) = beta x2^2 sin(x1) - (beta cos(x1) + kappa) z3 + (kappa k / I_rm)(x1 - x3)
    u = (I_rp I_rm / k) (v - a(x)),   v = q_d'''' + k_R (z_d - z)   (eq. 19/22)

The paper uses the current k and neglects its time derivatives. With
`dk_dt`/`d2k_dt2` given (and `include_dk`), the exact terms are added:
z4 gains -kappa' (x1 - x3) and a(x) gains -2 kappa' (x2 - x4) - kappa'' (x1 - x3).

Friction compensation (Section V.C), with a, b, v_eps of the identified
drive friction tau_fr = a tanh(w / v_eps) + b w:
- "measured": the paper's feedforward from the sampled drive velocity,
  tau = u + a tanh(dq_i / v_eps) + b dq_i;
- "sampled" (default where the plant has friction): the viscous time constant
  I_rm/b (3 ms) is shorter than a 10 ms control period, so the sampled
  velocity is stale within the period. The held torque is instead chosen so
  that, with the viscous pole solved exactly over the period T, the drive
  velocity at the end of the period is the one the frictionless design asks
  for, dq_i + alpha T with alpha = (u + k (q_o - q_i)) / I_rm:
      tau = b dq_i + b alpha T / (1 - exp(-b T / I_rm)) - k (q_o - q_i) + a tanh(dq_i / v_eps)
  (it tends to "measured" as T -> 0);
- "none".
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, vectorize

from .layout import P_COULOMB, P_IRM, P_IRP, P_MGLA, P_VEPS, P_VISCOUS

FRICTION_MODES = ("none", "measured", "sampled")
FRICTION_NONE, FRICTION_MEASURED, FRICTION_SAMPLED = range(3)


@njit(cache=True, inline="always")
def fl_torque(q_o: float, dq_o: float, q_i: float, dq_i: float, k: float, q_d: float, dq_d: float, ddq_d: float,
              d3q_d: float, d4q_d: float, plant: np.ndarray, g_p: float, g_v: float, g_a: float, g_j: float,
              dk_dt: float, d2k_dt2: float) -> float:
    """Frictionless feedback-linearization torque u [Nm] (eq. 18-22).

    State (q_o, dq_o, q_i, dq_i) [rad, rad/s]; k [Nm/rad] the current stiffness;
    reference q_d and its 1st-4th derivatives; `plant` the nominal model vector
    (friction entries unused); gains of eq. (22); dk_dt [Nm/rad/s] and
    d2k_dt2 [Nm/rad/s^2] (0.0 for the paper's form).
    """
    i_rp = plant[P_IRP]
    i_rm = plant[P_IRM]
    beta = plant[P_MGLA] / i_rp
    kappa = k / i_rp
    kappa_d = dk_dt / i_rp
    kappa_dd = d2k_dt2 / i_rp
    s1 = math.sin(q_o)
    c1 = math.cos(q_o)
    torsion = q_o - q_i
    z3 = -beta * s1 - kappa * torsion
    z4 = -beta * dq_o * c1 - kappa * (dq_o - dq_i) - kappa_d * torsion
    a = (beta * dq_o * dq_o * s1 - (beta * c1 + kappa) * z3 + kappa * k / i_rm * torsion
         - 2.0 * kappa_d * (dq_o - dq_i) - kappa_dd * torsion)
    v = d4q_d + g_p * (q_d - q_o) + g_v * (dq_d - dq_o) + g_a * (ddq_d - z3) + g_j * (d3q_d - z4)
    return i_rp * i_rm / k * (v - a)


@njit(cache=True, inline="always")
def compensate_friction(u: float, q_o: float, q_i: float, dq_i: float, k: float, friction_plant: np.ndarray,
                        mode: int, period_s: float) -> float:
    """Torque [Nm] with the friction compensation `mode` (FRICTION_MODES index) added to u."""
    if mode == FRICTION_NONE:
        return u
    a = friction_plant[P_COULOMB]
    b = friction_plant[P_VISCOUS]
    coulomb = a * math.tanh(dq_i / friction_plant[P_VEPS])
    i_rm = friction_plant[P_IRM]
    x = b * period_s / i_rm
    if mode == FRICTION_MEASURED or x < 1e-9:
        return u + coulomb + b * dq_i
    spring = k * (q_o - q_i)
    alpha = (u + spring) / i_rm
    return b * dq_i + b * alpha * period_s / (1.0 - math.exp(-x)) - spring + coulomb


# ----- the stiffness laws (Section IV): one compiled scalar core each, used by the kernel through the
# plant-vector wrappers below and by numpy callers (`analysis`) through the ufuncs built from the same core -----

@njit(cache=True, inline="always")
def antiresonance_core(freq_hz: float, i_rp: float, mgla: float) -> float:
    """k_a(f) = I_rp w^2 - mgla [Nm/rad] (eq. 14), w = 2 pi f; <= 0 below the pendulum frequency."""
    w = 2.0 * math.pi * freq_hz
    return i_rp * w * w - mgla


@njit(cache=True, inline="always")
def second_mode_core(freq_hz: float, i_rp: float, i_rm: float, mgla: float) -> float:
    """k_02(f) [Nm/rad] (eq. 15); -1 where no second-mode solution exists (at or below f_p)."""
    w2 = (2.0 * math.pi * freq_hz) ** 2
    if w2 * i_rp <= mgla:
        return -1.0
    num = i_rm * (i_rp * w2 * w2 - mgla * w2)
    den = (i_rp + i_rm) * w2 - mgla
    return num / den


@vectorize(["float64(float64, float64, float64)"], cache=True)
def antiresonance_ufunc(freq_hz: float, i_rp: float, mgla: float) -> float:
    """`antiresonance_core` as a numpy ufunc (broadcasts; same bits as the kernel's)."""
    return antiresonance_core(freq_hz, i_rp, mgla)


@vectorize(["float64(float64, float64, float64, float64)"], cache=True)
def second_mode_ufunc(freq_hz: float, i_rp: float, i_rm: float, mgla: float) -> float:
    """`second_mode_core` as a numpy ufunc (broadcasts; same bits as the kernel's)."""
    return second_mode_core(freq_hz, i_rp, i_rm, mgla)


@njit(cache=True, inline="always")
def antiresonance_law(freq_hz: float, plant: np.ndarray) -> float:
    """k_a(f) [Nm/rad] of the plant vector (may be <= 0 below the pendulum frequency)."""
    return antiresonance_core(freq_hz, plant[P_IRP], plant[P_MGLA])


@njit(cache=True, inline="always")
def second_mode_law(freq_hz: float, plant: np.ndarray) -> float:
    """k_02(f) [Nm/rad] of the plant vector; -1 where no second-mode solution exists (below f_p)."""
    return second_mode_core(freq_hz, plant[P_IRP], plant[P_IRM], plant[P_MGLA])


@njit(cache=True)
def fl_torque_batch(meas: np.ndarray, k: np.ndarray, ref: np.ndarray, plant: np.ndarray, friction_plant: np.ndarray,
                    gains: np.ndarray, friction_mode: int, period_s: float, dk_dt: np.ndarray,
                    d2k_dt2: np.ndarray) -> np.ndarray:
    """Torque [Nm] for N measured states (N, 4), stiffness (N,), reference rows (N, >=5)."""
    n = meas.shape[0]
    out = np.empty(n)
    for i in range(n):
        m = meas[i]
        r = ref[i]
        u = fl_torque(m[0], m[1], m[2], m[3], k[i], r[0], r[1], r[2], r[3], r[4], plant,
                      gains[0], gains[1], gains[2], gains[3], dk_dt[i], d2k_dt2[i])
        out[i] = compensate_friction(u, m[0], m[2], m[3], k[i], friction_plant, friction_mode, period_s)
    return out
