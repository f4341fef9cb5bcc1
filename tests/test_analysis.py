import math

import numpy as np
import pytest

from vts_rl import analysis
from vts_rl.params import DEFAULT_PARAMS as P
from vts_rl.references import make_reference


def test_paper_stiffness_values_at_2_hz():
    assert analysis.antiresonance_stiffness(2.0) == pytest.approx(123.41, abs=0.01)
    assert analysis.second_mode_stiffness(2.0) == pytest.approx(73.59, abs=0.01)


def test_laws_cover_the_frequency_ranges_of_physics_notes():
    f_a = analysis.antiresonance_frequency(np.array([50.0, 350.0]))
    f_2 = analysis.natural_frequencies(np.array([50.0, 350.0]))[1]
    np.testing.assert_allclose(f_a, [1.41, 3.19], atol=0.01)
    np.testing.assert_allclose(f_2, [1.69, 4.19], atol=0.01)


def test_laws_invert_the_frequency_functions():
    f = np.linspace(1.0, 3.5, 26)
    np.testing.assert_allclose(analysis.antiresonance_frequency(analysis.antiresonance_stiffness(f)), f)
    np.testing.assert_allclose(analysis.natural_frequencies(analysis.second_mode_stiffness(f))[1], f)


def test_no_admissible_stiffness_below_pendulum_frequency():
    fp = analysis.pendulum_frequency_hz()
    assert fp == pytest.approx(0.795, abs=0.005)
    low = np.array([0.2, 0.5, 0.53, 0.6, 0.78])
    assert np.all(np.isnan(analysis.antiresonance_stiffness(low)))
    assert np.all(np.isnan(analysis.second_mode_stiffness(low)))
    assert analysis.antiresonance_stiffness(0.8) > 0 and analysis.second_mode_stiffness(0.8) > 0
    np.testing.assert_array_equal(analysis.clamp_stiffness(np.array([np.nan, 10.0, 500.0, 99.0])),
                                  [50.0, 50.0, 350.0, 99.0])


def test_numpy_laws_and_the_kernel_laws_are_the_same_bits():
    """One source per law: analysis (numpy, NaN where no solution) and the kernel (compiled, <= 0 / -1
    there) evaluate the same compiled core, so they agree to the bit wherever a solution exists."""
    from numba import njit

    from vts_rl.controller import antiresonance_law, second_mode_law

    @njit
    def kernel_laws(freqs, plant):
        out = np.empty((2, freqs.shape[0]))
        for i in range(freqs.shape[0]):
            out[0, i] = antiresonance_law(freqs[i], plant)
            out[1, i] = second_mode_law(freqs[i], plant)
        return out

    freqs = np.concatenate([np.linspace(0.05, 6.0, 2001), [analysis.pendulum_frequency_hz()]])
    for params in (P, P.replace(pendulum_mass_kg=1.7, coupling_inertia_kg_m2=0.01)):
        compiled = kernel_laws(freqs, params.plant_vector())
        laws = (analysis.antiresonance_stiffness, analysis.second_mode_stiffness)
        for law, row in zip(laws, compiled):
            k = law(freqs, params)
            solved = row > 0
            assert solved.sum() > 1500
            np.testing.assert_array_equal(k[solved], row[solved])
            assert np.all(np.isnan(k[~solved]))


def test_first_natural_frequency_near_half_hertz():
    # The paper's statement holds over Table I's range 50-350 Nm/rad; below about
    # 22 Nm/rad the first mode drops under 0.45 Hz (0.30 Hz at 5 Nm/rad).
    f1, _ = analysis.natural_frequencies(np.linspace(50.0, 350.0, 301))
    assert np.all((f1 >= 0.45) & (f1 <= 0.55))
    f1_wide, _ = analysis.natural_frequencies(np.linspace(23.0, 350.0, 301))
    assert np.all((f1_wide >= 0.45) & (f1_wide <= 0.55))
    # and it tends to sqrt(mgla / (I_rp + I_rm)) for a rigid spring
    f1_rigid, _ = analysis.natural_frequencies(1e9)
    assert f1_rigid == pytest.approx(math.sqrt(P.mgla / (P.I_rp + P.I_rm)) / (2 * math.pi), rel=1e-6)


def test_antiresonance_of_eq10_equals_eq8():
    k = np.linspace(5.0, 350.0, 50)
    eq8 = np.sqrt((k + P.mgla) / P.I_rp) / (2 * math.pi)
    np.testing.assert_allclose(analysis.antiresonance_frequency(k), eq8)
    # the zero of q_i/tau_i: numerator I_rp s^2 + k + mgla vanishes at s = j w_a
    w = 2 * math.pi * analysis.antiresonance_frequency(k)
    np.testing.assert_allclose(-P.I_rp * w ** 2 + k + P.mgla, 0.0, atol=1e-9)


def test_stiff_actuator_power_at_2_hz():
    assert analysis.motion_power(2.0, 100.0, "stiff") == pytest.approx(15.0, abs=0.1)


def test_extended_power_at_the_laws_is_below_one_percent_of_stiff():
    f = np.linspace(1.5, 3.0, 31)
    stiff = analysis.motion_power(f, 0.0, "stiff")
    for law in (analysis.antiresonance_stiffness, analysis.second_mode_stiffness):
        ratio = analysis.motion_power(f, law(f)) / stiff
        assert np.all(ratio < 0.01), ratio.max()
    # away from both it rises to watts
    assert analysis.motion_power(2.0, 300.0) > 1.0
    assert analysis.motion_power(2.0, 50.0) > 1.0


def test_basic_model_has_one_valley_extended_two():
    k = np.linspace(5.0, 350.0, 2000)
    for model, count in (("basic", 1), ("extended", 2)):
        p = analysis.motion_power(2.0, k, model)
        interior_minima = np.sum((p[1:-1] < p[:-2]) & (p[1:-1] < p[2:]))
        assert interior_minima == count, model


def test_power_broadcasts_over_frequency_and_stiffness():
    f = np.array([1.0, 2.0, 3.0])[:, None]
    k = np.array([60.0, 120.0, 200.0, 300.0])[None, :]
    grid = analysis.motion_power(f, k)
    assert grid.shape == (3, 4)
    assert grid[1, 2] == pytest.approx(analysis.motion_power(2.0, 200.0))
    assert analysis.motion_power(f, k, "stiff").shape == (3, 4)


def test_optimal_stiffness_is_the_minimum_of_a_dense_grid():
    f = np.array([1.5, 2.0, 2.5, 3.0])
    k_opt, p_opt = analysis.optimal_stiffness(f)
    dense = np.linspace(P.stiffness_min_nm_per_rad, P.stiffness_max_nm_per_rad, 20001)
    p_dense = analysis.motion_power(f[:, None], dense[None, :])
    assert np.all(p_opt <= p_dense.min(axis=1) * (1 + 1e-6))
    assert np.all((k_opt >= 50.0) & (k_opt <= 350.0))
    # the oracle sits on one of the two analytic valleys
    near = np.minimum(np.abs(k_opt - analysis.antiresonance_stiffness(f)),
                      np.abs(k_opt - analysis.second_mode_stiffness(f)))
    assert np.all(near < 0.02 * k_opt)


def test_setting_power_is_small_falls_with_stiffness_and_dips_near_pendulum_frequency():
    f = np.linspace(0.1, 3.5, 341)
    ps = analysis.setting_power(f[:, None], np.array([10.0, 100.0, 300.0])[None, :])
    assert np.all(np.diff(ps, axis=1) < 0)  # lower stiffness -> more bearing travel
    assert abs(f[np.argmin(ps[:, 0])] - analysis.pendulum_frequency_hz()) < 0.02
    motion = analysis.motion_power(f[:, None], np.array([100.0, 300.0])[None, :])
    assert np.all(ps[:, 1:] < motion)


def test_unknown_model_is_rejected():
    with pytest.raises(ValueError, match="model must be one of"):
        analysis.motion_power(2.0, 100.0, "rigid")


MULTISINE = {"kind": "multisine", "amplitudes_deg": [7.0, 3.0], "frequencies_hz": [1.5, 2.7], "phases_rad": [0.0, 0.0]}
CHIRP = {"kind": "chirp", "f_start_hz": 0.5, "f_end_hz": 3.5, "duration_s": 10.0, "amplitude_deg": 10.0}


@pytest.mark.parametrize("spec", [{"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}, MULTISINE, CHIRP])
def test_best_constant_stiffness_for_a_reference_is_the_minimum_of_a_brute_force_grid(spec):
    ref = make_reference(spec)
    k, e = analysis.best_constant_stiffness(ref)
    brute = np.linspace(P.stiffness_min_nm_per_rad, P.stiffness_max_nm_per_rad, 30001)  # 0.01 Nm/rad
    e_brute = np.concatenate([analysis.reference_motion_energy(ref, chunk) for chunk in np.array_split(brute, 300)])
    assert e <= e_brute.min() * (1 + 1e-6)
    assert abs(k - brute[np.argmin(e_brute)]) < 0.05
    assert e == pytest.approx(float(analysis.reference_motion_energy(ref, k)))


def test_reference_motion_energy_of_a_sine_equals_the_steady_sine_power():
    ref = make_reference({"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0})
    for k in (60.0, 123.6, 300.0):
        assert float(analysis.reference_motion_energy(ref, k, duration_s=10.0)) == pytest.approx(
            10.0 * float(analysis.motion_power(2.0, k, n_phase=4096)), rel=1e-3)


def test_the_oracle_grid_no_longer_misses_the_antiresonance_valley():
    # 141 points (2.1 Nm/rad apart) returned the second-mode valley at 2 Hz (0.052 W); the valley
    # at 123.59 Nm/rad needs 0.0107 W
    k, p = analysis.optimal_stiffness(2.0, n_grid=1201)
    assert abs(k - 123.59) < 0.05 and p < 0.011
    k_sine, _ = analysis.best_constant_stiffness(make_reference({"kind": "sine", "frequency_hz": 2.0,
                                                                 "amplitude_deg": 10.0}))
    assert abs(k_sine - k) < 0.05


def test_reference_motion_power_is_the_integrand_of_the_motion_energy():
    ref = make_reference({"kind": "multisine", "amplitudes_deg": [7.0, 3.0], "frequencies_hz": [1.5, 2.7],
                          "phases_rad": [0.0, 0.3]})
    ks = np.array([120.0, 215.0, 340.0])
    for friction in (False, True):
        power = analysis.reference_motion_power(ref, ks, duration_s=4.0, friction=friction, dt_s=2e-3)
        assert power.shape == (3, 2000) and np.all(power >= 0.0)
        energy = analysis.reference_motion_energy(ref, ks, duration_s=4.0, friction=friction, dt_s=2e-3)
        np.testing.assert_allclose(power.sum(axis=-1) * 2e-3, energy, rtol=1e-12)
        # a window's energy: the first second alone is less than the whole and more than nothing
        first = power[:, :500].sum(axis=-1) * 2e-3
        assert np.all((0.0 < first) & (first < energy))
