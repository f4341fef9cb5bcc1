"""Layouts of the plant and mechanism vectors that the compiled kernels take instead of
`VTSParams` (numba cannot read dataclasses); `VTSParams.plant_vector` / `mechanism_vector` fill them."""

from __future__ import annotations

# Layout of the plant vector that the compiled kernels take instead of the
# dataclass (numba cannot read dataclasses). Written once, reused everywhere.
PLANT_FIELDS = ("I_rp", "I_rm", "mgla", "coulomb_nm", "viscous_nm_s_per_rad", "friction_v_eps")
P_IRP, P_IRM, P_MGLA, P_COULOMB, P_VISCOUS, P_VEPS = range(len(PLANT_FIELDS))

# Layout of the mechanism vector (stiffness mechanism and counter bearing).
MECH_FIELDS = ("torsional_rigidity", "length_offset_m", "x_min_m", "x_max_m",
               "bearing_speed_m_per_s", "bearing_friction_coeff", "bearing_radius_m")
M_GIT, M_X0, M_XMIN, M_XMAX, M_VMAX, M_MU, M_R = range(len(MECH_FIELDS))
