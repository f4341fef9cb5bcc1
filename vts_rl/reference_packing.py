"""The packed form of every reference and its compiled evaluators (the kernel's view of `references`).

A reference is a sum of components A_c sin(theta_c(t)); the frequency of each is piecewise polynomial
in local time, theta = 2 pi int f dt, and the 1st-4th derivatives of q_d follow from Faa di Bruno's
formula with the derivatives of theta. `ReferenceArrays` holds N such references (one slot each); the
Python `sample` of every reference kind and the env's compiled kernel evaluate them with the same
functions here. `family_pack` packs a training-family draw inside the kernel's reset.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .typing_aliases import ArrayLike

REF_FIELDS = ("q_d_rad", "dq_d_rad_per_s", "ddq_d_rad_per_s2", "d3q_d_rad_per_s3",
              "d4q_d_rad_per_s4", "frequency_hz")
R_Q, R_DQ, R_DDQ, R_D3Q, R_D4Q, R_FREQ = range(len(REF_FIELDS))

TWO_PI = 2.0 * math.pi


# ----- packed form: what the compiled kernel evaluates -----
# A reference is a sum of components A_c sin(theta_c(t)); the frequency of each is piecewise
# polynomial in local time (segment s starts at breaks_s[s], coefficients lowest order first).
# Every kind packs into these arrays, so the env kernel evaluates any reference at any step
# without tables (a reset costs a few coefficients, not a 1000-row table).
MAX_POLY_TERMS = 6  # a quintic smoothstep


class ReferenceArrays(NamedTuple):
    """Packed references for N slots (leading axis): component amplitudes [rad], segment counts,
    segment starts [s], frequency coefficients [Hz/s^k], phases at segment starts [rad], the number
    of components, and the component whose frequency is reported as R_FREQ."""

    amplitude_rad: np.ndarray   # (N, C)
    n_segments: np.ndarray      # (N, C) int64
    breaks_s: np.ndarray        # (N, C, S)
    coeffs: np.ndarray          # (N, C, S, MAX_POLY_TERMS)
    theta0_rad: np.ndarray      # (N, C, S)
    n_terms: np.ndarray         # (N, C, S) int64 non-zero-padded coefficients of each segment
    n_components: np.ndarray    # (N,) int64
    dominant: np.ndarray        # (N,) int64


def empty_reference_arrays(n: int, components: int, segments: int) -> ReferenceArrays:
    """Zeroed packed storage for n references of up to `components` x `segments`."""
    return ReferenceArrays(np.zeros((n, components)), np.ones((n, components), dtype=np.int64),
                           np.zeros((n, components, segments)),
                           np.zeros((n, components, segments, MAX_POLY_TERMS)),
                           np.zeros((n, components, segments)), np.ones((n, components, segments), dtype=np.int64),
                           np.ones(n, dtype=np.int64),
                           np.zeros(n, dtype=np.int64))


# The evaluators take the arrays of a ReferenceArrays one by one, so that the env kernel can call
# them from its loop compiled without reference counting. `packed_angle` is `packed_row`'s q_d
# column with the derivatives left out (tests/test_references.py checks they agree to the bit).
@njit(cache=True, inline="always")
def _segment(n_segments, breaks_s, i, c, t):
    """(index of the segment of component c that holds t [s] (the first before t = 0), t - its start)."""
    seg = 0
    for s in range(1, n_segments[i, c]):
        if breaks_s[i, c, s] <= t:
            seg = s
    return seg, t - breaks_s[i, c, seg]


@njit(cache=True, inline="always")
def packed_angle(amplitude_rad: np.ndarray, n_segments: np.ndarray, breaks_s: np.ndarray, coeffs: np.ndarray,
                 theta0_rad: np.ndarray, n_terms: np.ndarray, n_components: np.ndarray, i: int, t: float) -> float:
    """q_d(t) [rad] of packed reference i (the fields of ReferenceArrays, one by one)."""
    q = 0.0
    n = n_components[i]
    for c in range(n):
        seg, tau = _segment(n_segments, breaks_s, i, c, t)
        integ = 0.0
        p = 1.0  # tau ** k
        for k in range(n_terms[i, c, seg]):  # the zero padding would add exact zeros
            integ += coeffs[i, c, seg, k] * p * tau / (k + 1)
            p *= tau
        value = amplitude_rad[i, c] * math.sin(theta0_rad[i, c, seg] + TWO_PI * integ)
        q = value if n == 1 else q + value  # a multi-sine sums from 0.0, as numpy's sum of its parts did
    return q


@njit(cache=True, inline="always")
def packed_row(amplitude_rad: np.ndarray, n_segments: np.ndarray, breaks_s: np.ndarray, coeffs: np.ndarray,
               theta0_rad: np.ndarray, n_terms: np.ndarray, n_components: np.ndarray, dominant: np.ndarray, i: int,
               t: float, out: np.ndarray, row: int) -> None:
    """out[row, :] = the REF_FIELDS of packed reference i at time t [s] (fields one by one).

    Each component is A sin(theta) with theta' = 2 pi f; derivatives by Faa di Bruno with
    theta^(j) = 2 pi f^(j-1).
    """
    n = n_components[i]
    for c in range(n):
        seg, tau = _segment(n_segments, breaks_s, i, c, t)
        f = 0.0
        df = 0.0
        ddf = 0.0
        d3f = 0.0
        integ = 0.0
        p = 1.0  # tau ** k
        terms = n_terms[i, c, seg]  # the zero padding would add exact zeros
        for k in range(terms):
            a = coeffs[i, c, seg, k]
            integ += a * p * tau / (k + 1)
            f += a * p
            if k + 1 < terms:
                df += (k + 1) * coeffs[i, c, seg, k + 1] * p
            if k + 2 < terms:
                ddf += (k + 2) * (k + 1) * coeffs[i, c, seg, k + 2] * p
            if k + 3 < terms:
                d3f += (k + 3) * (k + 2) * (k + 1) * coeffs[i, c, seg, k + 3] * p
            p *= tau
        theta = theta0_rad[i, c, seg] + TWO_PI * integ
        th1 = TWO_PI * f
        th2 = TWO_PI * df
        th3 = TWO_PI * ddf
        th4 = TWO_PI * d3f
        sn = math.sin(theta)
        cs = math.cos(theta)
        amplitude = amplitude_rad[i, c]
        v0 = amplitude * sn
        v1 = amplitude * cs * th1
        v2 = amplitude * (-sn * th1 * th1 + cs * th2)
        v3 = amplitude * (-cs * th1 ** 3 - 3.0 * sn * th1 * th2 + cs * th3)
        v4 = amplitude * (sn * th1 ** 4 - 6.0 * cs * th1 * th1 * th2 - 3.0 * sn * th2 * th2
                          - 4.0 * sn * th1 * th3 + cs * th4)
        if n == 1:
            out[row, 0] = v0
            out[row, 1] = v1
            out[row, 2] = v2
            out[row, 3] = v3
            out[row, 4] = v4
        else:  # a multi-sine sums from 0.0, as numpy's sum of its parts did
            if c == 0:
                out[row, 0] = 0.0
                out[row, 1] = 0.0
                out[row, 2] = 0.0
                out[row, 3] = 0.0
                out[row, 4] = 0.0
            out[row, 0] += v0
            out[row, 1] += v1
            out[row, 2] += v2
            out[row, 3] += v3
            out[row, 4] += v4
        if c == dominant[i]:
            out[row, 5] = f


@njit(cache=True)
def reference_row(R: ReferenceArrays, i: int, t: float, out: np.ndarray, row: int) -> None:
    """out[row, :] = the REF_FIELDS of packed reference i at time t [s]."""
    packed_row(R.amplitude_rad, R.n_segments, R.breaks_s, R.coeffs, R.theta0_rad, R.n_terms, R.n_components,
               R.dominant, i, t, out, row)


@njit(cache=True)
def sample_packed(R: ReferenceArrays, i: int, t: np.ndarray) -> np.ndarray:
    """(len(t), 6) table of REF_FIELDS of packed reference i at the times t [s]."""
    amplitude_rad, n_segments, breaks_s, coeffs, theta0_rad, n_terms, n_components, dominant = R
    out = np.empty((t.shape[0], 6))
    for m in range(t.shape[0]):
        packed_row(amplitude_rad, n_segments, breaks_s, coeffs, theta0_rad, n_terms, n_components, dominant, i, t[m],
                   out, m)
    return out


# ----- builders: the one place each kind's segments and phases are computed -----
@njit(cache=True)
def _finish_component(R, i, c, amplitude_rad, phase_rad, n_segments):
    """Set amplitude and segment count; phases at the segment starts by integrating f."""
    R.amplitude_rad[i, c] = amplitude_rad
    R.n_segments[i, c] = n_segments
    R.theta0_rad[i, c, 0] = phase_rad
    for j in range(1, n_segments):
        span = R.breaks_s[i, c, j] - R.breaks_s[i, c, j - 1]
        integral = 0.0
        for k in range(MAX_POLY_TERMS):
            integral += R.coeffs[i, c, j - 1, k] * math.pow(span, k + 1.0) / (k + 1)
        R.theta0_rad[i, c, j] = R.theta0_rad[i, c, j - 1] + TWO_PI * integral


@njit(cache=True)
def _constant_segment(R, i, c, s, start_s, frequency_hz):
    R.breaks_s[i, c, s] = start_s
    for k in range(MAX_POLY_TERMS):
        R.coeffs[i, c, s, k] = 0.0
    R.coeffs[i, c, s, 0] = frequency_hz
    R.n_terms[i, c, s] = 1


# The quintic smoothstep s(u) = 10 u^3 - 15 u^4 + 6 u^5 (s, s', s'' = 0, 0, 0 at u = 0 and 1, 0, 0 at 1):
# the coefficients of u^3, u^4, u^5, written once (frequency transitions here, stiffness schedules
# in `baselines.PolynomialSchedule`).
SMOOTHSTEP_U3, SMOOTHSTEP_U4, SMOOTHSTEP_U5 = 10.0, -15.0, 6.0


def smoothstep(u: ArrayLike) -> np.ndarray:
    """s(u) = 10 u^3 - 15 u^4 + 6 u^5 for u in [0, 1] (numpy, broadcasts)."""
    u = np.asarray(u, dtype=float)
    return u ** 3 * (SMOOTHSTEP_U3 + SMOOTHSTEP_U4 * u + SMOOTHSTEP_U5 * u ** 2)


@njit(cache=True)
def _smoothstep_segment(R, i, c, s, start_s, f_from, f_to, span_s):
    """f = f_from + d s((t - start)/span): f, f', f'' continuous at both ends."""
    d = f_to - f_from
    R.breaks_s[i, c, s] = start_s
    R.coeffs[i, c, s, 0] = f_from
    R.coeffs[i, c, s, 1] = 0.0
    R.coeffs[i, c, s, 2] = 0.0
    R.coeffs[i, c, s, 3] = SMOOTHSTEP_U3 * d / math.pow(span_s, 3.0)
    R.coeffs[i, c, s, 4] = SMOOTHSTEP_U4 * d / math.pow(span_s, 4.0)
    R.coeffs[i, c, s, 5] = SMOOTHSTEP_U5 * d / math.pow(span_s, 5.0)
    R.n_terms[i, c, s] = MAX_POLY_TERMS


@njit(cache=True)
def pack_sine(R: ReferenceArrays, i: int, amplitude_rad: float, frequency_hz: float, phase_rad: float) -> None:
    _constant_segment(R, i, 0, 0, 0.0, frequency_hz)
    _finish_component(R, i, 0, amplitude_rad, phase_rad, 1)
    R.n_components[i] = 1
    R.dominant[i] = 0


@njit(cache=True)
def pack_chirp(R: ReferenceArrays, i: int, amplitude_rad: float, f_start_hz: float, f_end_hz: float,
               duration_s: float) -> None:
    _smoothstep_segment(R, i, 0, 0, 0.0, f_start_hz, f_end_hz, duration_s)
    _constant_segment(R, i, 0, 1, duration_s, f_end_hz)
    _finish_component(R, i, 0, amplitude_rad, 0.0, 2)
    R.n_components[i] = 1
    R.dominant[i] = 0


@njit(cache=True)
def pack_steps(R: ReferenceArrays, i: int, amplitude_rad: float, frequencies_hz: np.ndarray, hold_s: float,
               transition_s: float) -> None:
    t = 0.0
    s = 0
    for j in range(frequencies_hz.shape[0]):
        _constant_segment(R, i, 0, s, t, frequencies_hz[j])
        s += 1
        t += hold_s
        if j + 1 < frequencies_hz.shape[0]:
            _smoothstep_segment(R, i, 0, s, t, frequencies_hz[j], frequencies_hz[j + 1], transition_s)
            s += 1
            t += transition_s
    _finish_component(R, i, 0, amplitude_rad, 0.0, s)
    R.n_components[i] = 1
    R.dominant[i] = 0


@njit(cache=True)
def pack_multisine(R: ReferenceArrays, i: int, amplitudes_rad: np.ndarray, frequencies_hz: np.ndarray,
                   phases_rad: np.ndarray) -> None:
    for c in range(amplitudes_rad.shape[0]):
        _constant_segment(R, i, c, 0, 0.0, frequencies_hz[c])
        _finish_component(R, i, c, amplitudes_rad[c], phases_rad[c], 1)
    R.n_components[i] = amplitudes_rad.shape[0]
    R.dominant[i] = np.argmax(amplitudes_rad)


# ----- the training family: kinds and ranges drawn at every reset -----
KIND_CODES = {"sine": 0, "chirp": 1, "steps": 2, "multisine": 3, "fourier": 4}
K_SINE, K_CHIRP, K_STEPS, K_MULTISINE, K_FOURIER = range(5)
# Shapes of the drawn non-sine kinds (the ranges are the family's, these are fixed).
FAMILY_CHIRP_DURATION_S = 10.0
FAMILY_STEPS_HOLD_S = 3.0
FAMILY_STEPS_TRANSITION_S = 0.5
FAMILY_STEPS_COUNT = 3
FAMILY_MULTISINE_SHARES = (0.7, 0.3)  # the dominant component carries 70 % of the amplitude
# A drawn Fourier series has 1 to FAMILY_FOURIER_HARMONICS harmonics of a fundamental, all inside the
# family's band: the shape of a periodic motion such as a gait curve, which a sum of two tones is not.
FAMILY_FOURIER_HARMONICS = 6
# Uniforms a draw takes per kind: amplitude, frequency, then the kind's own (phase; end frequency;
# three step frequencies; second frequency and two phases; harmonic count, a weight and a phase per harmonic).
FAMILY_UNIFORMS = (3, 3, 2 + FAMILY_STEPS_COUNT, 5, 3 + 2 * FAMILY_FOURIER_HARMONICS)
# length of the parameter row a draw writes (see ReferenceFamily.reference): a Fourier series' amplitude,
# fundamental, harmonic count, then its harmonics' amplitudes [rad] and phases [rad]
FAMILY_PARAMS = 3 + 2 * FAMILY_FOURIER_HARMONICS
F_AMPS = 3  # params[F_AMPS:F_AMPS + H]: a Fourier draw's harmonic amplitudes; the phases follow


@njit(cache=True)
def uniform_between(lo: float, hi: float, u: float) -> float:
    """lo + (hi - lo) u: numpy's Generator.uniform(lo, hi) from its next double u."""
    return lo + (hi - lo) * u


@njit(cache=True)
def fourier_harmonics(f_lo: float, f_hi: float, u: float) -> int:
    """Harmonic count of a Fourier draw from its uniform u: uniform in 1..H, where H is at most
    FAMILY_FOURIER_HARMONICS and keeps the top harmonic of the lowest fundamental inside [f_lo, f_hi]."""
    top = min(FAMILY_FOURIER_HARMONICS, max(1, int(math.floor(f_hi / f_lo + 1e-9))))
    return min(top, 1 + int(math.floor(u * top)))


@njit(cache=True)
def _pack_fourier(R: ReferenceArrays, i: int, u: np.ndarray, f_lo: float, f_hi: float, amp: float,
                  params: np.ndarray) -> None:
    """A random Fourier series: n harmonics of f0 (n*f0 <= f_hi, f0 >= f_lo), amplitude shares
    u_j / j normalized to the drawn amplitude (the spectrum falls off like a smooth motion's), phases uniform."""
    h = FAMILY_FOURIER_HARMONICS
    n = fourier_harmonics(f_lo, f_hi, u[2])
    f0 = uniform_between(f_lo, max(f_lo, f_hi / n), u[1])
    params[1] = f0
    params[2] = n
    total = 0.0
    for j in range(n):
        total += u[3 + j] / (j + 1)
    amps = np.empty(n)
    freqs = np.empty(n)
    phases = np.empty(n)
    for j in range(h):
        params[F_AMPS + j] = 0.0
        params[F_AMPS + h + j] = 0.0
    for j in range(n):
        share = (u[3 + j] / (j + 1)) / total if total > 0.0 else 1.0 / n
        amps[j] = amp * share
        freqs[j] = (j + 1) * f0
        phases[j] = uniform_between(0.0, TWO_PI, u[3 + h + j])
        params[F_AMPS + j] = amps[j]
        params[F_AMPS + h + j] = phases[j]
    pack_multisine(R, i, amps, freqs, phases)


@njit(cache=True)
def family_pack(R: ReferenceArrays, i: int, kind: int, u: np.ndarray, f_lo: float, f_hi: float, a_lo: float,
                a_hi: float, params: np.ndarray) -> int:
    """Pack the family reference of kind code `kind` drawn from the uniforms u into slot i.

    Writes its parameters to params (amplitude [rad], frequency [Hz], then the kind's own) and
    returns how many uniforms it used (FAMILY_UNIFORMS[kind]).
    """
    amp = math.radians(uniform_between(a_lo, a_hi, u[0]))
    f = uniform_between(f_lo, f_hi, u[1])
    params[0] = amp
    params[1] = f
    if kind == K_SINE:
        params[2] = uniform_between(0.0, TWO_PI, u[2])
        pack_sine(R, i, amp, f, params[2])
        return 3
    if kind == K_CHIRP:
        params[2] = uniform_between(f_lo, f_hi, u[2])
        pack_chirp(R, i, amp, f, params[2], FAMILY_CHIRP_DURATION_S)
        return 3
    if kind == K_STEPS:
        for j in range(FAMILY_STEPS_COUNT):
            params[2 + j] = uniform_between(f_lo, f_hi, u[2 + j])
        pack_steps(R, i, amp, params[2:2 + FAMILY_STEPS_COUNT], FAMILY_STEPS_HOLD_S, FAMILY_STEPS_TRANSITION_S)
        return 2 + FAMILY_STEPS_COUNT
    if kind == K_FOURIER:
        _pack_fourier(R, i, u, f_lo, f_hi, amp, params)
        return 3 + 2 * FAMILY_FOURIER_HARMONICS
    params[2] = uniform_between(f_lo, f_hi, u[2])
    params[3] = uniform_between(0.0, TWO_PI, u[3])
    params[4] = uniform_between(0.0, TWO_PI, u[4])
    amps = np.empty(2)
    amps[0] = FAMILY_MULTISINE_SHARES[0] * amp
    amps[1] = FAMILY_MULTISINE_SHARES[1] * amp
    freqs = np.empty(2)
    freqs[0] = f
    freqs[1] = params[2]
    pack_multisine(R, i, amps, freqs, params[3:5])
    return 5


def steps_segments(n_frequencies: int) -> int:
    """Segments of a FrequencySteps with n frequencies (holds and transitions)."""
    return 2 * n_frequencies - 1
