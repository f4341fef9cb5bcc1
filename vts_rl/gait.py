"""Gait-shaped periodic references from published walking data, as short Fourier series.

Knee: mean sagittal knee flexion angle during normal walking of typically
developing children, Schwartz, Rozumalski & Trost (2008), "The effect of
walking speed on the gait of typically developing children", J. Biomech.
41(8):1639-1650; the curve as tabulated at 2 % steps of the gait cycle in the
`detrend1d` package (Pataky, `detrend1d/csv/kneeflex.csv`), 50 samples at 0-98 %.

Hip: sagittal hip angle of 39 boys in normal walking, Motion Analysis
Laboratory, Children's Hospital San Diego, as analysed in Olshen, Biden, Wyatt
& Sutherland (1989), "Gait analysis and the bootstrap", Ann. Statist.
17(4):1419-1440, and distributed as dataset `gait` of the R package `fda`
(Ramsay, Hooker & Graves): 20 samples per cycle at 2.5, 7.5, ..., 97.5 %. The
series is that of the mean over the 39 boys.

Only the first `HARMONICS` harmonics of each curve's discrete Fourier
transform over one cycle are shipped: the mean [deg], amplitudes [deg] and
phases [rad] of x(s) = mean + sum_k A_k sin(2 pi k s + phi_k), s in [0, 1) the
fraction of the gait cycle from heel strike. Five harmonics reproduce the
tabulated curves to 0.20 deg RMS (0.44 deg at worst) of the knee's 57 deg
range and 0.21 deg RMS (0.56 deg at worst) of the hip's 48 deg range
(tests/test_gait.py).

A gait reference drops the mean (the pendulum tracks the motion about its
hanging position), scales the curve so that half its peak-to-peak range is
`amplitude_deg`, and repeats it at `cadence_hz` gait cycles per second: a
multi-sine at the harmonics k * cadence_hz, evaluated by the same packed
kernel as any multi-sine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import UserError
from .typing_aliases import ArrayLike


@dataclass(frozen=True)
class JointSeries:
    """The shipped Fourier series of one joint's angle over a gait cycle."""

    mean_deg: float
    amplitudes_deg: tuple[float, ...]
    phases_rad: tuple[float, ...]


JOINTS = {
    "knee": JointSeries(23.338, (19.0072, 15.7444, 4.5578, 1.1006, 0.9527), (3.2460, 5.1704, 6.1470, 5.3341, 5.6049)),
    "hip": JointSeries(26.687, (22.2652, 5.0570, 1.7955, 0.3667, 0.3721), (1.8718, 4.1095, 6.0637, 4.9797, 6.0571)),
}
HARMONICS = 5  # of every joint's series


def joint_curve_deg(joint: str, cycle_fraction: ArrayLike) -> np.ndarray:
    """The shipped Fourier series of `joint` [deg] (mean included) at fractions of the gait cycle."""
    series = JOINTS[joint]
    s = np.asarray(cycle_fraction, dtype=float)
    out = np.full(s.shape, series.mean_deg)
    for k, (a, p) in enumerate(zip(series.amplitudes_deg, series.phases_rad)):
        out += a * np.sin(2 * math.pi * (k + 1) * s + p)
    return out


def _half_range_deg(joint: str) -> float:
    curve = joint_curve_deg(joint, np.linspace(0.0, 1.0, 2001))
    return 0.5 * float(curve.max() - curve.min())


def gait_multisine(joint: str = "knee", cadence_hz: float = 1.0, amplitude_deg: float = 10.0,
                   phase_rad: float = 0.0) -> dict:
    """The multi-sine spec of a gait reference: harmonics of `cadence_hz` [Hz], scaled so that half the
    peak-to-peak range is `amplitude_deg` [deg], the cycle shifted by `phase_rad` [rad] of its fundamental."""
    if joint not in JOINTS:
        raise UserError(f"reference gait joint must be one of {', '.join(JOINTS)}, got {joint!r}")
    series = JOINTS[joint]
    amps, phases = series.amplitudes_deg, series.phases_rad
    scale = amplitude_deg / _half_range_deg(joint)
    return {"kind": "multisine",
            "amplitudes_rad": tuple(math.radians(a * scale) for a in amps),
            "frequencies_hz": tuple((k + 1) * cadence_hz for k in range(len(amps))),
            "phases_rad": tuple(math.fmod(p + (k + 1) * phase_rad, 2 * math.pi) for k, p in enumerate(phases))}
