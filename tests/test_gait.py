"""Gait references: the shipped Fourier coefficients reproduce the published curve, and a gait reference
is the multi-sine of that curve at the cadence, scaled as asked."""

import math

import numpy as np
import pytest

from vts_rl.gait import HARMONICS, JOINTS, gait_multisine, joint_curve_deg
from vts_rl.references import MultiSine, make_reference

# Mean knee flexion [deg] of typically developing children in normal walking at 0, 2, ..., 98 % of the gait
# cycle (Schwartz, Rozumalski & Trost 2008, J. Biomech. 41(8):1639-1650, as tabulated in detrend1d's
# kneeflex.csv). Test data only: the package ships the Fourier coefficients.
KNEE_DEG = [5.5, 7.9, 11.0, 14.4, 17.2, 18.9, 19.7, 19.6, 18.9, 18.0, 16.9, 15.7, 14.5, 13.2, 12.0, 10.8, 9.8, 8.8,
            7.9, 7.2, 6.8, 6.7, 7.1, 8.0, 9.5, 11.6, 14.4, 18.1, 22.6, 28.0, 34.1, 40.6, 47.0, 52.5, 56.8, 59.4, 60.5,
            60.0, 58.2, 55.0, 50.8, 45.5, 39.5, 32.9, 26.0, 19.0, 12.6, 7.5, 4.5, 3.8]
# Mean hip angle [deg] of 39 boys in normal walking at 2.5, 7.5, ..., 97.5 % of the gait cycle (Olshen et al.
# 1989, Ann. Statist. 17(4):1419-1440; the R package fda's dataset `gait`, "Hip Angle", averaged over the boys).
HIP_DEG = [42.744, 39.846, 35.846, 30.359, 25.231, 19.872, 15.231, 11.0, 6.564, 2.615, 1.051, 4.256, 12.41, 23.179,
           34.0, 42.487, 47.949, 49.026, 46.795, 43.282]
TABLES = {"knee": (KNEE_DEG, 0.0, 0.21, 0.45), "hip": (HIP_DEG, 0.5, 0.22, 0.57)}  # data, sample offset, rms, max


@pytest.mark.parametrize("joint", sorted(TABLES))
def test_shipped_harmonics_reproduce_the_published_curve(joint):
    table, offset, rms_deg, max_deg = TABLES[joint]
    data = np.array(table)
    s = (np.arange(len(data)) + offset) / len(data)
    err = joint_curve_deg(joint, s) - data
    assert HARMONICS == 5 == len(JOINTS[joint].amplitudes_deg)
    assert np.sqrt(np.mean(err ** 2)) < rms_deg and np.abs(err).max() < max_deg
    # and they are the DFT's first harmonics of that table (amplitude and phase of each)
    dft = np.fft.rfft(data) / len(data)
    fitted = joint_curve_deg(joint, s) - JOINTS[joint].mean_deg
    assert abs(JOINTS[joint].mean_deg - data.mean()) < 1e-3
    assert np.allclose(np.fft.rfft(fitted)[1:HARMONICS + 1] / len(data), dft[1:HARMONICS + 1], atol=5e-4)


@pytest.mark.parametrize("joint", sorted(JOINTS))
def test_gait_reference_is_the_scaled_curve_at_the_cadence(joint):
    ref = make_reference({"kind": "gait", "joint": joint, "cadence_hz": 0.9, "amplitude_deg": 12.0})
    assert isinstance(ref, MultiSine)
    assert np.allclose(ref.frequencies_hz, [0.9 * k for k in range(1, 6)])
    t = np.linspace(0.0, 1.0 / 0.9, 4001)
    q = np.degrees(ref.sample(t)[:, 0])
    assert abs(0.5 * (q.max() - q.min()) - 12.0) < 1e-3  # half the peak-to-peak range is the amplitude
    assert abs(q.mean()) < 1e-2  # the mean is dropped
    curve = joint_curve_deg(joint, t * 0.9)
    shape = (curve - JOINTS[joint].mean_deg) * 12.0 / (0.5 * (curve.max() - curve.min()))
    assert np.allclose(q, shape, atol=1e-3)  # the same shape, one cycle per 1/cadence seconds


def test_gait_phase_shifts_the_cycle():
    a = gait_multisine("knee", 1.0, 10.0, 0.0)
    b = gait_multisine("knee", 1.0, 10.0, math.pi / 2)
    ra, rb = MultiSine(a["amplitudes_rad"], a["frequencies_hz"], a["phases_rad"]), MultiSine(
        b["amplitudes_rad"], b["frequencies_hz"], b["phases_rad"])
    t = np.linspace(0.0, 1.0, 401)
    assert np.allclose(rb.sample(t)[:, 0], ra.sample(t + 0.25)[:, 0], atol=1e-9)
