import math

import numpy as np
import pytest

from vts_rl.reference_packing import R_FREQ, R_Q
from vts_rl.references import Chirp, FrequencySteps, MultiSine, Sine, make_reference

REFERENCES = [Sine(math.radians(10), 2.0), Sine(0.2, 0.7, 1.0), Chirp(), FrequencySteps(),
              MultiSine()]
DT = 1e-4


def _breaks(ref):
    return getattr(ref, "_breaks", np.array([0.0]))


@pytest.mark.parametrize("ref", REFERENCES, ids=lambda r: type(r).__name__)
def test_derivatives_match_finite_differences(ref):
    t = np.arange(0.0, 12.0, DT)
    s = ref.sample(t)
    near_break = np.zeros_like(t, dtype=bool)
    for b in _breaks(ref):
        near_break |= np.abs(t - b) < 3 * DT
    keep = ~near_break
    keep[:3] = keep[-3:] = False
    for order in range(4):
        fd = np.gradient(s[:, R_Q + order], DT)
        scale = np.max(np.abs(s[:, R_Q + order + 1]))
        assert np.max(np.abs(fd - s[:, R_Q + order + 1])[keep]) < 1e-5 * scale, order


def test_sine_closed_form_and_frequency():
    ref = Sine(0.1, 2.0, 0.3)
    t = np.array([0.0, 0.13, 1.7])
    s = ref.sample(t)
    w = 4 * math.pi
    np.testing.assert_allclose(s[:, 0], 0.1 * np.sin(w * t + 0.3), atol=1e-14)
    np.testing.assert_allclose(s[:, 4], 0.1 * w ** 4 * np.sin(w * t + 0.3), rtol=1e-10)
    np.testing.assert_array_equal(s[:, R_FREQ], 2.0)


def test_chirp_and_steps_report_current_frequency():
    c = Chirp(0.1, 0.5, 3.5, 10.0).sample(np.array([0.0, 5.0, 10.0, 20.0]))
    np.testing.assert_allclose(c[:, R_FREQ], [0.5, 2.0, 3.5, 3.5])
    s = FrequencySteps(0.1, (1.0, 3.0), hold_s=2.0, transition_s=1.0).sample(np.array([1.0, 2.5, 3.5, 9.0]))
    np.testing.assert_allclose(s[:, R_FREQ], [1.0, 2.0, 3.0, 3.0])
    m = MultiSine((0.05, 0.1), (1.0, 2.5), (0.0, 0.0)).sample(np.array([0.0, 1.0]))
    np.testing.assert_array_equal(m[:, R_FREQ], 2.5)


def test_make_reference_from_dict_converts_degrees():
    ref = make_reference({"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0})
    assert ref == Sine(math.radians(10.0), 2.0)
    ms = make_reference({"kind": "multisine", "amplitudes_deg": [5, 2], "frequencies_hz": [1, 2],
                         "phases_rad": [0, 0]})
    assert ms.amplitudes_rad == pytest.approx((math.radians(5), math.radians(2)))


@pytest.mark.parametrize("spec, fragment", [
    ({"kind": "square"}, "reference kind must be one of"),
    ({"kind": "sine", "freq": 2.0}, "has no key 'freq'"),
    ({"kind": "sine", "frequency_hz": -1.0}, "frequency_hz must be > 0"),
    ({"kind": "sine", "frequency_hz": float("nan")}, "frequency_hz must be a finite number"),
    ({"kind": "multisine", "amplitudes_rad": [0.1], "frequencies_hz": [1, 2], "phases_rad": [0]},
     "same non-zero length"),
    ("sine", "must be a dict"),
])
def test_bad_reference_specs_are_named(spec, fragment):
    with pytest.raises(ValueError, match=fragment):
        make_reference(spec)


def test_the_angle_only_evaluator_agrees_with_the_full_row_to_the_bit():
    from numba import njit

    from vts_rl.reference_packing import packed_angle

    @njit
    def angles(R, t):
        out = np.empty(t.shape[0])
        for m in range(t.shape[0]):
            out[m] = packed_angle(R.amplitude_rad, R.n_segments, R.breaks_s, R.coeffs, R.theta0_rad, R.n_terms,
                                  R.n_components, 0, t[m])
        return out

    t = np.arange(0.0, 25.0, 0.0137)
    for ref in REFERENCES + [MultiSine((0.1, 0.05, 0.02), (0.7, 1.9, 3.1), (0.3, 1.0, -2.0))]:
        np.testing.assert_array_equal(angles(ref.packed, t), ref.sample(t)[:, R_Q])


def test_family_draws_are_the_kinds_and_ranges_the_family_names():
    from vts_rl.references import ReferenceFamily

    fam = ReferenceFamily(("sine", "chirp", "steps", "multisine"), (0.5, 3.5), (5.0, 15.0))
    rng = np.random.default_rng(0)
    seen = set()
    for _ in range(200):
        ref = fam.draw(rng)
        seen.add(type(ref).__name__)
        if isinstance(ref, Chirp):
            freqs = (ref.f_start_hz, ref.f_end_hz)
        elif isinstance(ref, Sine):
            freqs = (ref.frequency_hz,)
        else:
            freqs = ref.frequencies_hz
        assert all(0.5 <= f <= 3.5 for f in freqs)
        amp = sum(ref.amplitudes_rad) if isinstance(ref, MultiSine) else ref.amplitude_rad
        assert math.radians(5.0) <= amp <= math.radians(15.0) + 1e-15
    assert seen == {"Sine", "Chirp", "FrequencySteps", "MultiSine"}


def test_an_env_reset_draws_the_family_reference_of_its_seed():
    import gymnasium as gym
    from gymnasium.utils import seeding

    from vts_rl.references import ReferenceFamily

    env = gym.make("vts_rl/VTS-v0", scenario="wide_band").unwrapped
    fam = ReferenceFamily.from_mapping(env.config.reference_family)
    for seed in range(20):
        env.reset(seed=seed)
        assert env.batch.references[0] == fam.draw(seeding.np_random(seed)[0])


def test_a_fourier_draw_is_harmonics_inside_the_band_summing_to_the_drawn_amplitude():
    from vts_rl.reference_packing import FAMILY_FOURIER_HARMONICS
    from vts_rl.references import ReferenceFamily

    fam = ReferenceFamily(("fourier",), (0.5, 3.5), (3.0, 20.0))
    rng = np.random.default_rng(1)
    counts = set()
    for _ in range(300):
        ref = fam.draw(rng)
        assert isinstance(ref, MultiSine)
        f0, n = ref.frequencies_hz[0], len(ref.frequencies_hz)
        counts.add(n)
        assert ref.frequencies_hz == tuple((j + 1) * f0 for j in range(n))
        assert 0.5 <= f0 and ref.frequencies_hz[-1] <= 3.5
        assert math.radians(3.0) - 1e-12 <= sum(ref.amplitudes_rad) <= math.radians(20.0) + 1e-12
    assert counts == set(range(1, FAMILY_FOURIER_HARMONICS + 1))


def test_an_env_reset_draws_the_broad_band_reference_of_its_seed_fourier_series_included():
    import gymnasium as gym
    from gymnasium.utils import seeding

    from vts_rl.reference_packing import sample_packed
    from vts_rl.references import ReferenceFamily

    env = gym.make("vts_rl/VTS-v0", scenario="broad_band").unwrapped
    fam = ReferenceFamily.from_mapping(env.config.reference_family)
    t = np.arange(0.0, 10.0, 0.01)
    harmonics = set()
    for seed in range(40):
        env.reset(seed=seed)
        ref = env.batch.references[0]
        assert ref == fam.draw(seeding.np_random(seed)[0])
        np.testing.assert_array_equal(sample_packed(env.batch.refs, 0, t), ref.sample(t))
        if isinstance(ref, MultiSine):
            harmonics.add(len(ref.frequencies_hz))
    assert max(harmonics) > 2  # Fourier series were drawn, not only two-tone multi-sines
