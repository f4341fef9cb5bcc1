import math

import pytest

from vts_rl.mechanism import length_of, stiffness_of
from vts_rl.params import DEFAULT_PARAMS, VTSParams


def test_derived_values_match_physics_notes():
    p = DEFAULT_PARAMS
    assert p.I_rp == pytest.approx(0.928124, abs=1e-6)
    assert p.I_rm == pytest.approx(1.154495, abs=1e-6)
    assert p.mgla == pytest.approx(23.148314, abs=1e-6)


def test_mechanism_maps_table_ranges_onto_each_other():
    p = DEFAULT_PARAMS
    assert stiffness_of(p.active_length_min_m) == pytest.approx(p.stiffness_max_nm_per_rad)
    assert stiffness_of(p.active_length_max_m) == pytest.approx(p.stiffness_min_nm_per_rad)
    assert p.torsional_rigidity_nm2 == pytest.approx(5.25)
    assert p.length_offset_m == pytest.approx(5e-3)
    for k in (50.0, 123.41, 350.0):
        assert stiffness_of(length_of(k)) == pytest.approx(k)


def test_mechanism_follows_custom_ranges():
    p = VTSParams(stiffness_min_nm_per_rad=20.0, stiffness_max_nm_per_rad=500.0)
    assert stiffness_of(p.active_length_max_m, p) == pytest.approx(20.0)
    assert stiffness_of(p.active_length_min_m, p) == pytest.approx(500.0)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"pendulum_mass_kg": -1.0}, "pendulum_mass_kg must be > 0"),
    ({"gear_ratio": math.nan}, "gear_ratio must be finite"),
    ({"torque_limit_nm": "big"}, "torque_limit_nm must be a number"),
    ({"coulomb_friction_nm": -0.1}, "coulomb_friction_nm must be >= 0"),
    ({"stiffness_min_nm_per_rad": 400.0}, "stiffness_min_nm_per_rad must be < stiffness_max_nm_per_rad"),
    ({"active_length_min_m": 0.2}, "active_length_min_m must be < active_length_max_m"),
    ({"control_gains": (1.0, 2.0)}, "control_gains"),
])
def test_bad_values_name_the_field(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        VTSParams(**kwargs)


def test_replace_rejects_unknown_names():
    with pytest.raises(ValueError, match="no parameter 'mass'"):
        DEFAULT_PARAMS.replace(mass=3.0)
    assert DEFAULT_PARAMS.replace(control_gains=[1.0, 2.0, 3.0, 4.0]).control_gains == (1.0, 2.0, 3.0, 4.0)


def test_params_are_frozen():
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):
        DEFAULT_PARAMS.gear_ratio = 3.0
