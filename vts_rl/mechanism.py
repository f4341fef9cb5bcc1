"""Stiffness mechanism: active length x <-> stiffness k, counter bearing, energy terms.

k(x) = G I_t / (x + x_0), eq. (1) with a fixed clamping length x_0 (see
`VTSParams`). The counter bearing moves the active length toward a commanded
value at a bounded speed. Three energy terms are reported separately:

- motion energy of the drive, integral |tau_i dq_i/dt| dt (E_m,i; computed in
  `dynamics.rk4_scalar`);
- setting energy from the bearing friction, eq. (2)/(6):
  |F_f| |dx| = mu |tau_t| / R |dx| with the torsion torque tau_t = k theta;
- stiffness-change work |1/2 dk theta^2| per change: the spring energy that
  changes when k changes under a torsion theta. The paper's model omits it;
  without it an agent could pump energy into the spring for free by
  modulating k.

The functions take the mechanism vector of `VTSParams.mechanism_vector` and
work on scalars and numpy arrays alike.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .layout import M_GIT, M_MU, M_R, M_VMAX, M_X0, M_XMAX, M_XMIN
from .params import VTSParams, resolve
from .typing_aliases import ArrayLike, FloatOrArray


@njit(cache=True, inline="always")
def stiffness_from_length(x_m: FloatOrArray, mech: np.ndarray) -> FloatOrArray:
    """k [Nm/rad] for active length x [m]."""
    return mech[M_GIT] / (x_m + mech[M_X0])


@njit(cache=True, inline="always")
def length_from_stiffness(k_nm_per_rad: FloatOrArray, mech: np.ndarray) -> FloatOrArray:
    """Active length x [m] that gives stiffness k [Nm/rad] (not clipped)."""
    return mech[M_GIT] / k_nm_per_rad - mech[M_X0]


@njit(cache=True, inline="always")
def move_bearing(x_m: float, x_cmd_m: float, dt_s: float, mech: np.ndarray) -> float:
    """Bearing position [m] after dt: toward x_cmd at most bearing speed, within [x_min, x_max]."""
    target = min(max(x_cmd_m, mech[M_XMIN]), mech[M_XMAX])
    max_step = mech[M_VMAX] * dt_s
    return x_m + min(max(target - x_m, -max_step), max_step)


@njit(cache=True, inline="always")
def stiffness_rates(x_m: float, x_cmd_m: float, period_s: float, mech: np.ndarray) -> tuple[float, float]:
    """(dk/dt [Nm/rad/s], d2k/dt2 [Nm/rad/s^2]) over the next period as the bearing moves toward x_cmd.

    The mean bearing speed over the period, through k = G I_t / (x + x_0):
    dk/dt = -G I_t / (x + x_0)^2 x', d2k/dt2 = 2 G I_t / (x + x_0)^3 x'^2 (x'' neglected).
    """
    x_dot = (move_bearing(x_m, x_cmd_m, period_s, mech) - x_m) / period_s
    r = x_m + mech[M_X0]
    return -mech[M_GIT] / (r * r) * x_dot, 2.0 * mech[M_GIT] / (r * r * r) * x_dot * x_dot


@njit(cache=True)
def stiffness_rates_batch(x_m: np.ndarray, x_cmd_m: np.ndarray, period_s: float, mech: np.ndarray) -> np.ndarray:
    """(N, 2) `stiffness_rates` of N bearings (the same arithmetic, copy by copy, in one call)."""
    out = np.empty((x_m.shape[0], 2))
    for i in range(x_m.shape[0]):
        out[i, 0], out[i, 1] = stiffness_rates(x_m[i], x_cmd_m[i], period_s, mech)
    return out


@njit(cache=True, inline="always")
def setting_energy_j(torsion_torque_nm: float, dx_m: float, mech: np.ndarray) -> float:
    """Bearing friction energy [J] of moving dx under torsion torque tau_t, eq. (6)."""
    return mech[M_MU] * abs(torsion_torque_nm) / mech[M_R] * abs(dx_m)


@njit(cache=True, inline="always")
def stiffness_work_j(dk_nm_per_rad: float, torsion_rad: float) -> float:
    """|1/2 dk theta^2| [J]: spring energy changed by a stiffness change dk under torsion theta."""
    return abs(0.5 * dk_nm_per_rad * torsion_rad * torsion_rad)


def stiffness_of(x_m: ArrayLike, params: VTSParams | None = None) -> np.ndarray:
    """k [Nm/rad] for active length x [m] (numpy-friendly wrapper)."""
    return stiffness_from_length(np.asarray(x_m, dtype=float), resolve(params).mechanism_vector())


def length_of(k_nm_per_rad: ArrayLike, params: VTSParams | None = None) -> np.ndarray:
    """Active length x [m] for stiffness k [Nm/rad] (numpy-friendly wrapper)."""
    return length_from_stiffness(np.asarray(k_nm_per_rad, dtype=float), resolve(params).mechanism_vector())
