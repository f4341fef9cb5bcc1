"""The paper's analysis (Sections III-IV), vectorized over frequency and stiffness.

All functions broadcast their `freq_hz` and `stiffness` arguments with numpy
rules. Stiffness in [Nm/rad], frequency in [Hz], power in [W].

Stiffness laws (eq. 14/15 in the corrected form of physics-notes.md):

    k_a(w)  = I_rp w^2 - mgla                                       (antiresonance)
    k_02(w) = I_rm (I_rp w^4 - mgla w^2) / ((I_rp + I_rm) w^2 - mgla)  (second mode)

Below the pendulum's own frequency f_p = sqrt(mgla / I_rp) / 2 pi (0.79 Hz for
Table I) neither law has a physical solution: k_a <= 0, and k_02 is negative
between its pole (0.53 Hz) and f_p and, below the pole, positive but on the
first-mode branch. Both functions return NaN there; `clamp_stiffness` maps
NaN to the lower end of the admissible range (the laws ask for a stiffness
below anything admissible) and clips everything else into the range.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from .controller import antiresonance_ufunc, second_mode_ufunc
from .dynamics import link_torque_ufuncs
from .params import VTSParams, resolve
from .typing_aliases import ArrayLike

if TYPE_CHECKING:
    from .references import Reference

MODELS = ("extended", "basic", "stiff")
DEFAULT_AMPLITUDE_RAD = math.radians(10.0)


def _omega(freq_hz):
    return 2.0 * math.pi * np.asarray(freq_hz, dtype=float)


def pendulum_frequency_hz(params: VTSParams | None = None) -> float:
    """f_p = sqrt(mgla / I_rp) / 2 pi [Hz]: below it no stiffness law has a solution."""
    p = resolve(params)
    return math.sqrt(p.mgla / p.I_rp) / (2.0 * math.pi)


# The paper's stiffness values at 2 Hz (Section V, Fig. 6), quoted beside the computed ones.
PAPER_K_A_2HZ_NM_PER_RAD = 123.41
PAPER_K_02_2HZ_NM_PER_RAD = 73.59


def antiresonance_stiffness(freq_hz: ArrayLike, params: VTSParams | None = None) -> np.ndarray:
    """k_a [Nm/rad] that puts the drive-side antiresonance at freq_hz [Hz] (eq. 14); NaN below f_p.
    The formula is `controller.antiresonance_core`, the kernel's.

    :param freq_hz: motion frequency [Hz] (broadcasts)
    :param params: the model's `VTSParams` (default: Table I)
    """
    p = resolve(params)
    k = antiresonance_ufunc(np.asarray(freq_hz, dtype=float), p.I_rp, p.mgla)
    return np.where(k > 0, k, np.nan)


def second_mode_stiffness(freq_hz: ArrayLike, params: VTSParams | None = None) -> np.ndarray:
    """k_02 [Nm/rad] that puts the second natural frequency at freq_hz [Hz] (eq. 15); NaN below f_p.
    The formula is `controller.second_mode_core`, the kernel's.

    :param freq_hz: motion frequency [Hz] (broadcasts)
    :param params: the model's `VTSParams` (default: Table I)
    """
    p = resolve(params)
    k = second_mode_ufunc(np.asarray(freq_hz, dtype=float), p.I_rp, p.I_rm, p.mgla)
    return np.where(k > 0, k, np.nan)


def clamp_stiffness(stiffness: ArrayLike, params: VTSParams | None = None) -> np.ndarray:
    """Clip into [k_min, k_max]; NaN (no solution) becomes k_min.

    :param stiffness: stiffness [Nm/rad] (broadcasts)
    :param params: the model's `VTSParams` (default: Table I)
    """
    p = resolve(params)
    k = np.asarray(stiffness, dtype=float)
    k = np.where(np.isnan(k), p.stiffness_min_nm_per_rad, k)
    return np.clip(k, p.stiffness_min_nm_per_rad, p.stiffness_max_nm_per_rad)


def natural_frequencies(stiffness: ArrayLike, params: VTSParams | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(f1_hz, f2_hz): roots of c4 s^4 + c2 s^2 + c0 (eq. 9-13) with s = j w, linearized at q_o = 0.

    :param stiffness: spring stiffness [Nm/rad] (broadcasts)
    :param params: the model's `VTSParams` (default: Table I)
    """
    p = resolve(params)
    k = np.asarray(stiffness, dtype=float)
    c4 = p.I_rp * p.I_rm
    c2 = (p.I_rm + p.I_rp) * k + p.I_rm * p.mgla
    c0 = k * p.mgla
    disc = np.sqrt(c2 ** 2 - 4.0 * c4 * c0)
    w1 = np.sqrt((c2 - disc) / (2.0 * c4))
    w2 = np.sqrt((c2 + disc) / (2.0 * c4))
    return w1 / (2.0 * math.pi), w2 / (2.0 * math.pi)


def antiresonance_frequency(stiffness: ArrayLike, params: VTSParams | None = None) -> np.ndarray:
    """Frequency [Hz] of the zero of q_i/tau_i (eq. 10), I_rp s^2 + k + mgla = 0; equals eq. (8)."""
    p = resolve(params)
    k = np.asarray(stiffness, dtype=float)
    return np.sqrt((k + p.mgla) / p.I_rp) / (2.0 * math.pi)


def _sinusoid(freq_hz, amplitude_rad, n_phase):
    """q_o = A sin(w t) and derivatives 0..4 on n_phase points of one period (last axis)."""
    w = _omega(freq_hz)[..., None]
    phase = 2.0 * math.pi * np.arange(n_phase) / n_phase
    s, c = np.sin(phase), np.cos(phase)
    a = amplitude_rad
    return a * s, a * w * c, -a * w ** 2 * s, -a * w ** 3 * c, a * w ** 4 * s


def inverse_dynamics(freq_hz: ArrayLike, stiffness: ArrayLike, model: str = "extended",
                     amplitude_rad: float = DEFAULT_AMPLITUDE_RAD, params: VTSParams | None = None,
                     n_phase: int = 256) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Input torque [Nm] and the velocity it acts on [rad/s] over one period of a steady sinusoid.

    q_o = A sin(2 pi f t). Returns (tau, velocity, spring_torque) with a last
    axis of n_phase samples; power = tau * velocity.
      extended: tau_i = I_rm q_i'' + I_rp q_o'' + mgla sin q_o, velocity dq_i,
                q_i = q_o + (I_rp q_o'' + mgla sin q_o) / k (eq. 4/5);
      basic:    no drive inertia (ref. [10]): tau_i = I_rp q_o'' + mgla sin q_o, velocity dq_i;
      stiff:    ideal stiff actuator P_m,o: tau_o = I_rp q_o'' + mgla sin q_o, velocity dq_o.
    The spring (torsion) torque tau_t equals the link torque in every model.
    """
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    p = resolve(params)
    q, dq, ddq, d3q, d4q = _sinusoid(freq_hz, amplitude_rad, n_phase)
    k = np.asarray(stiffness, dtype=float)[..., None]
    link_torque, d_link_torque, dd_link_torque = link_torque_derivatives(q, dq, ddq, d3q, d4q, p.I_rp, p.mgla)
    link_torque = link_torque + 0.0 * k  # broadcast over stiffness too
    if model == "stiff":
        return link_torque, dq + 0.0 * k, link_torque
    dq_i = dq + d_link_torque / k
    if model == "basic":
        return link_torque, dq_i, link_torque
    ddq_i = ddq + dd_link_torque / k
    tau = p.I_rm * ddq_i + link_torque
    return tau, dq_i, link_torque


def link_torque_derivatives(q: ArrayLike, dq: ArrayLike, ddq: ArrayLike, d3q: ArrayLike, d4q: ArrayLike,
                            inertia_kg_m2: float, mgla_nm: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The spring torque that keeps the link on q(t), tau_o = I_rp q'' + mgla sin q [Nm], and its
    first two time derivatives [Nm/s, Nm/s^2] (eq. 4 solved for the torsion torque), over arrays:
    `dynamics.link_torque_core`, the formula the env's reset uses."""
    return link_torque_ufuncs(q, dq, ddq, d3q, d4q, inertia_kg_m2, mgla_nm)


def reference_motion_energy(reference: Reference, stiffness: ArrayLike, duration_s: float = 10.0,
                            params: VTSParams | None = None, friction: bool = False, dt_s: float = 1e-3) -> np.ndarray:
    """Motion energy integral |tau_i dq_i| dt [J] of following `reference` exactly for duration_s [s]
    at a constant stiffness [Nm/rad] (broadcasts), by exact inverse dynamics of eq. (4)/(5).

    With q_o = q_d the spring must deliver tau_o(t); at compliance c = 1/k the drive then sits at
    q_i = q_d + c tau_o and needs tau_i = I_rm q_i'' + tau_o (+ the drive friction a tanh(dq_i / v_eps)
    + b dq_i if `friction`). Midpoint rule on steps of dt_s; a constant stiffness costs no setting
    energy or stiffness-change work.
    """
    p = resolve(params)
    return _motion_energy(_exact_tracking_terms(reference, duration_s, p, dt_s), stiffness, p, friction)


def _exact_tracking_terms(reference: Reference, duration_s: float, p: VTSParams, dt_s: float) -> tuple:
    """What `reference_motion_energy` needs of the reference, whatever the stiffness: (dq, ddq, tau_o and its
    two derivatives at the midpoints, the step [s]). Computed once per search, not once per stiffness."""
    n = max(1, int(round(duration_s / dt_s)))
    t = (np.arange(n) + 0.5) * (duration_s / n)
    r = reference.sample(t)
    q, dq, ddq, d3q, d4q = (r[:, j] for j in range(5))
    tau_o, d_tau_o, dd_tau_o = link_torque_derivatives(q, dq, ddq, d3q, d4q, p.I_rp, p.mgla)
    return dq, ddq, tau_o, d_tau_o, dd_tau_o, duration_s / n


def reference_motion_power(reference: Reference, stiffness: ArrayLike, duration_s: float = 10.0,
                           params: VTSParams | None = None, friction: bool = False, dt_s: float = 1e-3) -> np.ndarray:
    """Drive power |tau_i dq_i| [W] of following `reference` exactly at a constant stiffness [Nm/rad]
    (broadcasts; a trailing axis of the midpoints of the steps of dt_s [s] over duration_s [s]): the
    integrand of `reference_motion_energy`, for energies over windows of the episode."""
    p = resolve(params)
    return _motion_power(_exact_tracking_terms(reference, duration_s, p, dt_s), stiffness, p, friction)


def _motion_power(terms: tuple, stiffness: ArrayLike, p: VTSParams, friction: bool) -> np.ndarray:
    dq, ddq, tau_o, d_tau_o, dd_tau_o, _ = terms
    c = 1.0 / np.asarray(stiffness, dtype=float)[..., None]
    dq_i = dq + c * d_tau_o
    tau_i = p.I_rm * (ddq + c * dd_tau_o) + tau_o
    if friction:
        tau_i = (tau_i + p.viscous_friction_nm_s_per_rad * dq_i
                 + p.coulomb_friction_nm * np.tanh(dq_i / p.friction_velocity_scale_rad_per_s))
    return np.abs(tau_i * dq_i)


def _motion_energy(terms: tuple, stiffness: ArrayLike, p: VTSParams, friction: bool) -> np.ndarray:
    return np.sum(_motion_power(terms, stiffness, p, friction), axis=-1) * terms[-1]


def best_constant_stiffness(reference: Reference, duration_s: float = 10.0, params: VTSParams | None = None,
                            friction: bool = False, n_grid: int = 1201, n_refine: int = 60,
                            dt_s: float = 1e-3) -> tuple[float, float]:
    """The constant stiffness in [k_min, k_max] of least `reference_motion_energy` for this reference.

    A grid of n_grid stiffness values (0.25 Nm/rad apart by default: the antiresonance valley of a
    10 deg sine is about 1 Nm/rad wide), then golden-section refinement in the bracket around the
    best grid point. Returns (stiffness [Nm/rad], energy [J]).

    :param reference: the reference q_d(t) (anything with `sample`, e.g. `make_reference(...)`)
    :param duration_s: the horizon [s]
    :param params: the model's `VTSParams` (default: Table I)
    :param friction: include Table I's drive friction in the inverse dynamics
    :param n_grid: grid points over [k_min, k_max]
    :param n_refine: golden-section steps
    :param dt_s: midpoint-rule step of the energy integral [s]
    """
    p = resolve(params)
    grid = np.linspace(p.stiffness_min_nm_per_rad, p.stiffness_max_nm_per_rad, n_grid)
    terms = _exact_tracking_terms(reference, duration_s, p, dt_s)  # the reference's part, once

    def cost(k):
        return float(_motion_energy(terms, float(k), p, friction))

    # in chunks of about 100 stiffness values: memory stays ~ 100 x the time samples
    energies = np.concatenate([_motion_energy(terms, chunk, p, friction)
                               for chunk in np.array_split(grid, max(1, n_grid // 100))])
    best = int(np.argmin(energies))
    lo, hi = grid[max(best - 1, 0)], grid[min(best + 1, n_grid - 1)]
    k_best = float(golden_section(cost, lo, hi, n_refine))
    e_best = cost(k_best)
    if energies[best] < e_best:  # the grid point itself (refinement stays within its bracket)
        return float(grid[best]), float(energies[best])
    return float(k_best), e_best


def motion_power(freq_hz: ArrayLike, stiffness: ArrayLike, model: str = "extended",
                 amplitude_rad: float = DEFAULT_AMPLITUDE_RAD, params: VTSParams | None = None,
                 n_phase: int = 256) -> np.ndarray:
    """Mean |P| [W] of the drive over whole periods of a steady sinusoid (Fig. 3).

    :param freq_hz: frequency of q_o = A sin(2 pi f t) [Hz] (broadcasts with stiffness)
    :param stiffness: constant stiffness [Nm/rad]; ignored by `model="stiff"`
    :param model: "extended" (with drive inertia), "basic" (ref. [10]) or "stiff" (the ideal stiff
        actuator P_m,o)
    :param amplitude_rad: amplitude A [rad]
    :param params: the model's `VTSParams` (default: Table I)
    :param n_phase: samples per period
    """
    tau, velocity, _ = inverse_dynamics(freq_hz, stiffness, model, amplitude_rad, params, n_phase)
    return np.mean(np.abs(tau * velocity), axis=-1)


def setting_power(freq_hz: ArrayLike, stiffness: ArrayLike, delta_stiffness_nm_per_rad: float = 1.0,
                  change_interval_s: float = 1.0, amplitude_rad: float = DEFAULT_AMPLITUDE_RAD,
                  params: VTSParams | None = None, n_phase: int = 256) -> np.ndarray:
    """Mean setting power P_s = E_s / t_m [W] (eq. 6/7, Fig. 4).

    The paper leaves the stiffness step open. Assumed here: one small step of
    delta_stiffness_nm_per_rad at stiffness k every change_interval_s, at a
    random instant of the steady motion, so that |tau_t| is its mean over a
    period; the bearing travel is |dx| = G I_t dk / k^2 (from k = G I_t/(x + x_0)),
    E_s = mu mean|tau_t| / R |dx| and t_m = change_interval_s. The 1/x law is
    extended below k_min as the paper extends its range to 5 Nm/rad.
    """
    p = resolve(params)
    _, _, spring_torque = inverse_dynamics(freq_hz, stiffness, "extended", amplitude_rad, p, n_phase)
    mean_torsion_torque = np.mean(np.abs(spring_torque), axis=-1)
    k = np.asarray(stiffness, dtype=float)
    dx = p.torsional_rigidity_nm2 * delta_stiffness_nm_per_rad / k ** 2
    return p.bearing_friction_coeff * mean_torsion_torque / p.bearing_radius_m * dx / change_interval_s


def optimal_stiffness(freq_hz: ArrayLike, model: str = "extended", amplitude_rad: float = DEFAULT_AMPLITUDE_RAD,
                      params: VTSParams | None = None, n_grid: int = 401,
                      n_refine: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """The constant stiffness in [k_min, k_max] that minimizes `motion_power` for steady sines.

    Grid search on n_grid stiffness values, then golden-section refinement in
    the bracket around the best grid point. Returns (stiffness [Nm/rad], power [W]).

    :param freq_hz: sine frequency [Hz] (broadcasts)
    :param model: see `motion_power`
    :param amplitude_rad: sine amplitude [rad]
    :param params: the model's `VTSParams` (default: Table I)
    :param n_grid: grid points over [k_min, k_max]
    :param n_refine: golden-section steps
    """
    p = resolve(params)
    f = np.asarray(freq_hz, dtype=float)
    grid = np.linspace(p.stiffness_min_nm_per_rad, p.stiffness_max_nm_per_rad, n_grid)
    power = motion_power(f[..., None], grid, model, amplitude_rad, p)
    best = np.argmin(power, axis=-1)
    step = grid[1] - grid[0]
    lo = np.maximum(grid[best] - step, grid[0])
    hi = np.minimum(grid[best] + step, grid[-1])

    def cost(k):
        return motion_power(f, k, model, amplitude_rad, p)

    k_best = golden_section(cost, lo, hi, n_refine)
    return k_best, cost(k_best)


def golden_section(cost: Callable[[Any], Any], lo: float | np.ndarray, hi: float | np.ndarray,
                   n_refine: int) -> np.ndarray:
    """Midpoint of the bracket [lo, hi] after n_refine golden-section steps on `cost` (elementwise
    over arrays of brackets: `cost` maps an array of stiffness values to an array of costs)."""
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    a = hi - ratio * (hi - lo)
    b = lo + ratio * (hi - lo)
    fa, fb = cost(a), cost(b)
    for _ in range(n_refine):
        left = fa < fb
        hi = np.where(left, b, hi)
        lo = np.where(left, lo, a)
        new_a = hi - ratio * (hi - lo)
        new_b = lo + ratio * (hi - lo)
        a, b = np.where(left, new_a, b), np.where(left, a, new_b)
        fa, fb = np.where(left, cost(a), fb), np.where(left, fa, cost(b))
    return np.asarray(0.5 * (lo + hi))
