"""The environment's control period as a CasADi function, operation for operation.

`period_function(n_sub)` mirrors `vts_rl.sim.control_step_scalar`: the torque
is held for the period, the counter bearing moves toward its target at most
`v_max * dt_sub` per substep (so a move of dx is front-loaded: substep j ends
at x_0 + clip(dx, -(j+1) v_max dt_sub, (j+1) v_max dt_sub), see `period_function`), the setting
energy and the stiffness-change work are booked at the torsion of the
substep's start, then one RK4 step integrates the drive train with the new
stiffness held. Replaying the optimizer's controls in the env therefore
reproduces its trajectory to rounding, which is what makes the replay check
meaningful on a plant without damping.

Every energy term is returned *signed* (one entry per RK4 stage power, per
setting move and per stiffness change); the optimizer takes their absolute
values exactly by splitting each into non-negative parts.

Model constants are a symbolic parameter vector (MODEL_FIELDS order), so one
compiled NLP serves every plant (nominal, friction, mismatch).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..layout import M_GIT, M_MU, M_R, M_VMAX, M_X0, P_COULOMB, P_IRM, P_IRP, P_MGLA, P_VEPS, P_VISCOUS

MODEL_FIELDS = ("I_rp", "I_rm", "mgla", "coulomb_nm", "viscous_nm_s_per_rad", "friction_v_eps",
                "torsional_rigidity", "length_offset_m", "bearing_speed_m_per_s", "bearing_friction_coeff",
                "bearing_radius_m")
N_MODEL = len(MODEL_FIELDS)
# per substep: 4 RK4 stage powers, 1 setting move, 1 stiffness change
TERMS_PER_SUBSTEP = 6


def model_vector(plant: np.ndarray, mech: np.ndarray) -> np.ndarray:
    """MODEL_FIELDS from a plant vector (PLANT_FIELDS) and a mechanism vector (MECH_FIELDS)."""
    return np.array([plant[P_IRP], plant[P_IRM], plant[P_MGLA], plant[P_COULOMB], plant[P_VISCOUS],
                     plant[P_VEPS], mech[M_GIT], mech[M_X0], mech[M_VMAX], mech[M_MU], mech[M_R]],
                    dtype=np.float64)


def _accelerations(q_o, dq_o, q_i, dq_i, tau, k, m):
    """`dynamics.accelerations` with the tanh friction always evaluated (zero when a = 0)."""
    spring = k * (q_o - q_i)
    ddq_o = -(m[2] * ca.sin(q_o) + spring) / m[0]
    friction = m[4] * dq_i + m[3] * ca.tanh(dq_i / m[5])
    ddq_i = (tau + spring - friction) / m[1]
    return ddq_o, ddq_i


def period_function(n_sub: int, dt_sub_s: float) -> ca.Function:
    """F(state[4], x [m], tau [Nm], dx [m], model[N_MODEL], pattern[n_sub], uniform) ->
    (state', x', signed terms [J]).

    `dx` is the bearing move asked for this period (the env's target minus the current position).
    Where the bearing is after substep j depends on how many whole substeps the move fills, which
    a smooth problem cannot choose; `pattern` fixes it: pattern[j] = +-1 if substep j moves a full
    step (v_max dt_sub) up or down, else 0, and the bearing then ends substep j at
        x + pattern[j] (j + 1) v_max dt_sub          (a full substep), or
        x + dx                                        (the move is complete).
    With pattern[j] = sign(dx) for j < m and 0 after, and m v_max dt_sub <= |dx| <= (m + 1) v_max dt_sub
    (bounds the optimizer keeps), this is exactly the env's front-loaded motion.
    `uniform` = 1 replaces it by a smooth stand-in, x + dx (j + 1) / n_sub (the move spread evenly
    over the period): the first stage of a solve, never a returned solution.
    """
    s = ca.SX.sym("s", 4)
    x = ca.SX.sym("x")
    tau = ca.SX.sym("tau")
    dx = ca.SX.sym("dx")
    m = ca.SX.sym("m", N_MODEL)
    pattern = ca.SX.sym("pattern", n_sub)
    uniform = ca.SX.sym("uniform")
    git, x_off, v_max, mu, radius = m[6], m[7], m[8], m[9], m[10]
    q_o, dq_o, q_i, dq_i = s[0], s[1], s[2], s[3]
    h = dt_sub_s
    reach = v_max * h
    x_m = x
    k = git / (x + x_off)
    powers, settings, works = [], [], []
    for j in range(n_sub):
        c = pattern[j]
        exact = c * (j + 1) * reach + (1 - c * c) * dx
        x_new = x + uniform * dx * (j + 1) / n_sub + (1 - uniform) * exact
        k_new = git / (x_new + x_off)
        torsion = q_o - q_i
        settings.append(mu / radius * k * torsion * (x_new - x_m))
        works.append(0.5 * (k_new - k) * torsion * torsion)
        x_m, k = x_new, k_new
        half = 0.5 * h
        a1o, a1i = _accelerations(q_o, dq_o, q_i, dq_i, tau, k, m)
        v2o, v2i = dq_o + half * a1o, dq_i + half * a1i
        a2o, a2i = _accelerations(q_o + half * dq_o, v2o, q_i + half * dq_i, v2i, tau, k, m)
        v3o, v3i = dq_o + half * a2o, dq_i + half * a2i
        a3o, a3i = _accelerations(q_o + half * v2o, v3o, q_i + half * v2i, v3i, tau, k, m)
        v4o, v4i = dq_o + h * a3o, dq_i + h * a3i
        a4o, a4i = _accelerations(q_o + h * v3o, v4o, q_i + h * v3i, v4i, tau, k, m)
        w = h / 6.0
        # the env's quadrature: w |tau| (|v1| + 2|v2| + 2|v3| + |v4|) = sum of |w_s tau v_s|
        powers += [w * tau * dq_i, 2.0 * w * tau * v2i, 2.0 * w * tau * v3i, w * tau * v4i]
        q_o, dq_o, q_i, dq_i = (q_o + w * (dq_o + 2.0 * v2o + 2.0 * v3o + v4o),
                                dq_o + w * (a1o + 2.0 * a2o + 2.0 * a3o + a4o),
                                q_i + w * (dq_i + 2.0 * v2i + 2.0 * v3i + v4i),
                                dq_i + w * (a1i + 2.0 * a2i + 2.0 * a3i + a4i))
    terms = ca.vertcat(*powers, *settings, *works)
    return ca.Function("vts_period", [s, x, tau, dx, m, pattern, uniform],
                       [ca.vertcat(q_o, dq_o, q_i, dq_i), x_m, terms],
                       ["state", "x", "tau", "dx", "model", "pattern", "uniform"], ["state_next", "x_next", "terms"])


def front_loaded_pattern(dx: np.ndarray, reach: float, n_sub: int) -> np.ndarray:
    """(n_sub, N) pattern of the env's motion for the moves dx (N,): sign(dx) for the substeps a move
    fills completely, 0 after (see `period_function`)."""
    dx = np.asarray(dx, dtype=float)
    full = np.minimum(np.floor(np.abs(dx) / reach + 1e-9), n_sub).astype(int)
    j = np.arange(n_sub)[:, None]
    return np.where(j < full[None, :], np.sign(dx)[None, :], 0.0)


def pattern_move_bounds(pattern: np.ndarray, reach: float, dx_max: float, base_lo: np.ndarray,
                        base_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) [m] of each period's move inside its pattern (n_sub, N): m full substeps, then the
    remainder, m reach <= |dx| <= (m + 1) reach, within the period's largest move and base_lo/base_hi."""
    full = np.abs(pattern).sum(axis=0)
    sign = pattern.sum(axis=0) / np.maximum(full, 1)
    low = np.minimum(full * reach, dx_max)
    high = np.minimum((full + 1) * reach, dx_max)
    lo = np.maximum(np.where(full == 0, -high, np.where(sign > 0, low, -high)), base_lo)
    hi = np.minimum(np.where(full == 0, high, np.where(sign > 0, high, -low)), base_hi)
    return lo, hi


def widened_pattern(dx: np.ndarray, lo: np.ndarray, hi: np.ndarray, base_lo: np.ndarray, base_hi: np.ndarray,
                    reach: float, n_sub: int, at_bound_m: float) -> np.ndarray | None:
    """The next pattern round's pattern: each move that presses (within at_bound_m) on a bound of its
    pattern that is not the period's own bound fills one more substep in its direction (or one fewer);
    None where no move presses (the rounds are done)."""
    tol = 1e-9 * reach
    at_low = (np.abs(dx - lo) < at_bound_m) & (lo > base_lo + tol)
    at_high = (np.abs(dx - hi) < at_bound_m) & (hi < base_hi - tol)
    if not (np.any(at_low) or np.any(at_high)):
        return None
    return front_loaded_pattern(dx + np.where(at_high, 0.5, 0.0) * reach - np.where(at_low, 0.5, 0.0) * reach,
                                reach, n_sub)


def term_groups(n_sub: int) -> dict:
    """Index ranges of the terms vector: motion (RK4 stage powers), setting, stiffness work."""
    n_pow = 4 * n_sub
    return {"motion_energy_j": slice(0, n_pow), "setting_energy_j": slice(n_pow, n_pow + n_sub),
            "stiffness_work_j": slice(n_pow + n_sub, n_pow + 2 * n_sub)}
