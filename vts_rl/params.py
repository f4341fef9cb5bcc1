"""Physical parameters of the VTS drive train and pendulum (Table I of the paper).

Everything the paper leaves open (stiffness mechanism, bearing friction,
counter-bearing speed, torque limit) has a default here with its source
written beside it; all are ordinary fields, so every assumption is a parameter.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from .errors import UserError

# The vectors the compiled kernels take instead of the dataclass: `layout.py` (PLANT_FIELDS, MECH_FIELDS).


@njit(cache=True)
def link_inertia_kg_m2(mass_kg: float, lever_sq_m2: float, inertia_kg_m2: float) -> float:
    """Link-side inertia I_rp = m_p (alpha_p l_p)^2 + I_p [kg m^2] (the lever squared given)."""
    return mass_kg * lever_sq_m2 + inertia_kg_m2


@njit(cache=True)
def gravity_torque_nm(mass_kg: float, gravity_m_per_s2: float, length_m: float, com_ratio: float) -> float:
    """Gravity torque amplitude m_p g l_p alpha_p [Nm]."""
    return mass_kg * gravity_m_per_s2 * length_m * com_ratio


@dataclass(frozen=True)
class VTSParams:
    """Parameters of the extended VTS drive-train model.

    Table I values (paper, refs [10], [15]) unless marked otherwise.

    Pendulum (link side):
        pendulum_mass_kg          m_p   [kg]
        pendulum_inertia_kg_m2    I_p   [kg m^2]
        pendulum_length_m         l_p   [m]
        pendulum_com_ratio        alpha_p [-], centre of mass at alpha_p * l_p
        gravity_m_per_s2          g     [m/s^2]
    Drive side:
        motor_inertia_kg_m2       I_m   [kg m^2]
        gear_inertia_kg_m2        I_g   [kg m^2]
        coupling_inertia_kg_m2    I_c   [kg m^2]
        gear_ratio                i_g   [-]
        coulomb_friction_nm       a     [Nm]        (Table I, drive side)
        viscous_friction_nm_s_per_rad  b [Nm s/rad] (Table I, drive side)
        friction_velocity_scale_rad_per_s  [rad/s] ASSUMED 0.01: the Coulomb term
            a*sign(dq_i) is regularised as a*tanh(dq_i / scale) so that the 1 ms
            RK4 substep stays stable (slope a/scale = 590 Nm s/rad, |lambda dt| < 1).
        torque_limit_nm           [Nm]  ASSUMED 120: |tau_i| bound of actuator 1
            (not in Table I). 1.5 Nm motor peak torque times i_g = 80; it covers
            the feedback-linearization baseline on 10 deg references up to 3.5 Hz
            (peak demand measured by tests/test_baseline.py stays below it).
    Stiffness (Table I):
        stiffness_min_nm_per_rad, stiffness_max_nm_per_rad  [Nm/rad]  50 - 350
        active_length_min_m, active_length_max_m            [m]       0.01 - 0.10
    Stiffness mechanism, eq. (1) k = G I_t / x (ASSUMED form, see below):
        The paper gives k(x) = G I_t(x)/x but neither G nor I_t. A pure 1/x law
        cannot map x in [10, 100] mm onto k in [50, 350] Nm/rad (ratio 10 vs 7),
        so the element is modelled with a constant section (I_t fixed) in series
        with a fixed clamping compliance, k(x) = G I_t / (x + x_0). Both
        constants are derived so that the Table I ranges map exactly onto each
        other (x_min -> k_max, x_max -> k_min): G I_t = 5.25 N m^2,
        x_0 = 5 mm for the defaults. See `torsional_rigidity_nm2` and
        `length_offset_m`.
        bearing_radius_m        R  [m]  ASSUMED 0.01: r_n = R of eq. (6), the
            outer radius of the elastic element's profile (a 20 mm envelope).
        bearing_friction_coeff  mu [-]  ASSUMED 0.01: a rolling counter bearing
            (rolling friction 0.002-0.01, upper end taken).
        bearing_speed_max_m_per_s  [m/s] ASSUMED 0.1: speed of actuator 2, a
            spindle of 2 mm pitch at 3000 rpm; the full x range takes 0.9 s.
    Control (Table I): gains of the linear tracking law (22), the coefficients of
        (s + 10)^4: control_gains = (k_Rp, k_Rv, k_Ra, k_Rj) [1/s^4, 1/s^3, 1/s^2, 1/s].
    """

    pendulum_mass_kg: float = 6.81
    pendulum_inertia_kg_m2: float = 11.05e-2
    pendulum_length_m: float = 0.45
    pendulum_com_ratio: float = 0.77
    gravity_m_per_s2: float = 9.81
    motor_inertia_kg_m2: float = 1.80e-4
    gear_inertia_kg_m2: float = 0.95e-4
    coupling_inertia_kg_m2: float = 2.40e-3
    gear_ratio: float = 80.0
    coulomb_friction_nm: float = 5.9
    viscous_friction_nm_s_per_rad: float = 357.1
    friction_velocity_scale_rad_per_s: float = 0.01
    torque_limit_nm: float = 120.0
    stiffness_min_nm_per_rad: float = 50.0
    stiffness_max_nm_per_rad: float = 350.0
    active_length_min_m: float = 10.0e-3
    active_length_max_m: float = 100.0e-3
    bearing_radius_m: float = 0.01
    bearing_friction_coeff: float = 0.01
    bearing_speed_max_m_per_s: float = 0.1
    control_gains: tuple = (10000.0, 4000.0, 600.0, 40.0)

    def __post_init__(self) -> None:
        positive = [f.name for f in dataclasses.fields(self)
                    if f.name not in ("control_gains", "coulomb_friction_nm",
                                      "viscous_friction_nm_s_per_rad", "bearing_friction_coeff",
                                      "pendulum_inertia_kg_m2", "gear_inertia_kg_m2",
                                      "coupling_inertia_kg_m2")]
        non_negative = ["coulomb_friction_nm", "viscous_friction_nm_s_per_rad",
                        "bearing_friction_coeff", "pendulum_inertia_kg_m2",
                        "gear_inertia_kg_m2", "coupling_inertia_kg_m2"]
        for name in positive + non_negative:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise UserError(f"VTSParams.{name} must be a number, got {value!r}")
            if not math.isfinite(value):
                raise UserError(f"VTSParams.{name} must be finite, got {value!r}")
            if name in positive and value <= 0:
                raise UserError(f"VTSParams.{name} must be > 0, got {value!r}")
            if value < 0:
                raise UserError(f"VTSParams.{name} must be >= 0, got {value!r}")
        if self.pendulum_com_ratio > 1:
            raise UserError(f"VTSParams.pendulum_com_ratio must be in (0, 1], got {self.pendulum_com_ratio!r}")
        if self.stiffness_min_nm_per_rad >= self.stiffness_max_nm_per_rad:
            raise UserError("VTSParams.stiffness_min_nm_per_rad must be < stiffness_max_nm_per_rad, "
                             f"got {self.stiffness_min_nm_per_rad!r} >= {self.stiffness_max_nm_per_rad!r}")
        if self.active_length_min_m >= self.active_length_max_m:
            raise UserError("VTSParams.active_length_min_m must be < active_length_max_m, "
                             f"got {self.active_length_min_m!r} >= {self.active_length_max_m!r}")
        gains = self.control_gains
        if (not isinstance(gains, tuple) or len(gains) != 4
                or not all(isinstance(g, (int, float)) and math.isfinite(g) and g > 0 for g in gains)):
            raise UserError(f"VTSParams.control_gains must be a tuple of 4 positive numbers, got {gains!r}")

    # ----- derived quantities (eq. 4/5) -----
    @property
    def I_rp(self) -> float:
        """Link-side inertia I_rp = m_p (alpha_p l_p)^2 + I_p [kg m^2]."""
        return link_inertia_kg_m2(self.pendulum_mass_kg, self.lever_sq_m2, self.pendulum_inertia_kg_m2)

    @property
    def lever_sq_m2(self) -> float:
        """(alpha_p l_p)^2 [m^2]: the squared distance of the pendulum's centre of mass."""
        return (self.pendulum_com_ratio * self.pendulum_length_m) ** 2

    @property
    def I_rm(self) -> float:
        """Drive-side reduced inertia I_rm = i_g^2 I_m + I_g + I_c [kg m^2]."""
        return self.gear_ratio ** 2 * self.motor_inertia_kg_m2 + self.gear_inertia_kg_m2 + self.coupling_inertia_kg_m2

    @property
    def mgla(self) -> float:
        """Gravity torque amplitude m_p g l_p alpha_p [Nm]."""
        return gravity_torque_nm(self.pendulum_mass_kg, self.gravity_m_per_s2, self.pendulum_length_m,
                                 self.pendulum_com_ratio)

    @property
    def torsional_rigidity_nm2(self) -> float:
        """G I_t of the elastic element [N m^2] (= Nm/rad * m), from the Table I ranges."""
        k_lo, k_hi = self.stiffness_min_nm_per_rad, self.stiffness_max_nm_per_rad
        x_lo, x_hi = self.active_length_min_m, self.active_length_max_m
        return (x_hi - x_lo) / (1.0 / k_lo - 1.0 / k_hi)

    @property
    def length_offset_m(self) -> float:
        """Clamping length x_0 in series with the active length [m], from the Table I ranges."""
        return self.torsional_rigidity_nm2 / self.stiffness_max_nm_per_rad - self.active_length_min_m

    # ----- packed forms for the compiled kernels -----
    def plant_vector(self, friction: bool = False) -> np.ndarray:
        """Plant constants in PLANT_FIELDS order; drive friction only if `friction`."""
        return np.array([self.I_rp, self.I_rm, self.mgla,
                         self.coulomb_friction_nm if friction else 0.0,
                         self.viscous_friction_nm_s_per_rad if friction else 0.0,
                         self.friction_velocity_scale_rad_per_s], dtype=np.float64)

    def mechanism_vector(self) -> np.ndarray:
        """Stiffness-mechanism constants in MECH_FIELDS order."""
        return np.array([self.torsional_rigidity_nm2, self.length_offset_m,
                         self.active_length_min_m, self.active_length_max_m,
                         self.bearing_speed_max_m_per_s, self.bearing_friction_coeff,
                         self.bearing_radius_m], dtype=np.float64)

    def replace(self, **changes: Any) -> "VTSParams":
        """A copy with `changes` applied; unknown names raise a one-line error."""
        known = {f.name for f in dataclasses.fields(self)}
        for name in changes:
            if name not in known:
                raise UserError(f"VTSParams has no parameter {name!r}; known: {', '.join(sorted(known))}")
        if "control_gains" in changes and isinstance(changes["control_gains"], list):
            changes["control_gains"] = tuple(changes["control_gains"])
        return dataclasses.replace(self, **changes)


DEFAULT_PARAMS = VTSParams()


def resolve(params: VTSParams | None) -> VTSParams:
    """`params` or the defaults; anything else is an error."""
    if params is None:
        return DEFAULT_PARAMS
    if not isinstance(params, VTSParams):
        raise TypeError(f"params must be a VTSParams, got {type(params).__name__}")
    return params
