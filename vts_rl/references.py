"""Reference trajectories q_d(t) for the link angle, with analytic derivatives.

Every reference answers `sample(t_s) -> array (n, 6)` with the columns of
REF_FIELDS: q_d [rad] and its 1st-4th time derivatives [rad/s^k] (the
feedback linearization needs the 4th), and the current dominant frequency
[Hz] (the stiffness laws need it).

Sine, chirp and smooth frequency steps are all q_d = A sin(theta(t)) with a
piecewise-polynomial frequency profile f(t), theta = 2 pi int f dt; the
derivatives follow from Faa di Bruno's formula with theta', ..., theta''''.
A multi-sine is a sum of fixed sines. Every kind is held in one packed form
(`ReferenceArrays`) that the Python `sample` and the env's compiled kernel
evaluate with the same code; `ReferenceFamily` draws training references.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from .errors import UserError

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
def packed_angle(amplitude_rad, n_segments, breaks_s, coeffs, theta0_rad, n_terms, n_components, i, t):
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
def packed_row(amplitude_rad, n_segments, breaks_s, coeffs, theta0_rad, n_terms, n_components, dominant, i, t, out,
               row):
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
def reference_row(R, i, t, out, row):
    """out[row, :] = the REF_FIELDS of packed reference i at time t [s]."""
    packed_row(R.amplitude_rad, R.n_segments, R.breaks_s, R.coeffs, R.theta0_rad, R.n_terms, R.n_components,
               R.dominant, i, t, out, row)


@njit(cache=True)
def sample_packed(R, i, t):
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


def smoothstep(u):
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
def pack_sine(R, i, amplitude_rad, frequency_hz, phase_rad):
    _constant_segment(R, i, 0, 0, 0.0, frequency_hz)
    _finish_component(R, i, 0, amplitude_rad, phase_rad, 1)
    R.n_components[i] = 1
    R.dominant[i] = 0


@njit(cache=True)
def pack_chirp(R, i, amplitude_rad, f_start_hz, f_end_hz, duration_s):
    _smoothstep_segment(R, i, 0, 0, 0.0, f_start_hz, f_end_hz, duration_s)
    _constant_segment(R, i, 0, 1, duration_s, f_end_hz)
    _finish_component(R, i, 0, amplitude_rad, 0.0, 2)
    R.n_components[i] = 1
    R.dominant[i] = 0


@njit(cache=True)
def pack_steps(R, i, amplitude_rad, frequencies_hz, hold_s, transition_s):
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
def pack_multisine(R, i, amplitudes_rad, frequencies_hz, phases_rad):
    for c in range(amplitudes_rad.shape[0]):
        _constant_segment(R, i, c, 0, 0.0, frequencies_hz[c])
        _finish_component(R, i, c, amplitudes_rad[c], phases_rad[c], 1)
    R.n_components[i] = amplitudes_rad.shape[0]
    R.dominant[i] = np.argmax(amplitudes_rad)


# ----- the training family: kinds and ranges drawn at every reset -----
KIND_CODES = {"sine": 0, "chirp": 1, "steps": 2, "multisine": 3}
K_SINE, K_CHIRP, K_STEPS, K_MULTISINE = range(4)
# Shapes of the drawn non-sine kinds (the ranges are the family's, these are fixed).
FAMILY_CHIRP_DURATION_S = 10.0
FAMILY_STEPS_HOLD_S = 3.0
FAMILY_STEPS_TRANSITION_S = 0.5
FAMILY_STEPS_COUNT = 3
FAMILY_MULTISINE_SHARES = (0.7, 0.3)  # the dominant component carries 70 % of the amplitude
# Uniforms a draw takes per kind: amplitude, frequency, then the kind's own (phase; end frequency;
# three step frequencies; second frequency and two phases).
FAMILY_UNIFORMS = (3, 3, 2 + FAMILY_STEPS_COUNT, 5)
FAMILY_PARAMS = 6  # length of the parameter row a draw writes (see ReferenceFamily.reference)


@njit(cache=True)
def _uniform(lo, hi, u):
    """lo + (hi - lo) u: numpy's Generator.uniform(lo, hi) from its next double u."""
    return lo + (hi - lo) * u


@njit(cache=True)
def family_pack(R, i, kind, u, f_lo, f_hi, a_lo, a_hi, params):
    """Pack the family reference of kind code `kind` drawn from the uniforms u into slot i.

    Writes its parameters to params (amplitude [rad], frequency [Hz], then the kind's own) and
    returns how many uniforms it used (FAMILY_UNIFORMS[kind]).
    """
    amp = math.radians(_uniform(a_lo, a_hi, u[0]))
    f = _uniform(f_lo, f_hi, u[1])
    params[0] = amp
    params[1] = f
    if kind == K_SINE:
        params[2] = _uniform(0.0, TWO_PI, u[2])
        pack_sine(R, i, amp, f, params[2])
        return 3
    if kind == K_CHIRP:
        params[2] = _uniform(f_lo, f_hi, u[2])
        pack_chirp(R, i, amp, f, params[2], FAMILY_CHIRP_DURATION_S)
        return 3
    if kind == K_STEPS:
        for j in range(FAMILY_STEPS_COUNT):
            params[2 + j] = _uniform(f_lo, f_hi, u[2 + j])
        pack_steps(R, i, amp, params[2:2 + FAMILY_STEPS_COUNT], FAMILY_STEPS_HOLD_S, FAMILY_STEPS_TRANSITION_S)
        return 2 + FAMILY_STEPS_COUNT
    params[2] = _uniform(f_lo, f_hi, u[2])
    params[3] = _uniform(0.0, TWO_PI, u[3])
    params[4] = _uniform(0.0, TWO_PI, u[4])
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


class _Packed:
    """A reference held in packed form (one slot); sample(t_s) -> (n, 6) REF_FIELDS."""

    _arrays: ReferenceArrays

    def _pack(self, components, segments):
        arrays = empty_reference_arrays(1, components, segments)
        object.__setattr__(self, "_arrays", arrays)  # the subclasses are frozen dataclasses
        return arrays

    @property
    def packed(self) -> ReferenceArrays:
        return self._arrays

    @property
    def _breaks(self) -> np.ndarray:
        """Segment starts [s] of the first component (where derivatives of f may jump)."""
        return self._arrays.breaks_s[0, 0, :self._arrays.n_segments[0, 0]]

    def sample(self, t_s) -> np.ndarray:
        t = np.ascontiguousarray(np.atleast_1d(np.asarray(t_s, dtype=float)))
        return sample_packed(self._arrays, 0, t)


def _check(name, value, low=None, positive=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise UserError(f"reference {name} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise UserError(f"reference {name} must be > 0, got {value!r}")
    if low is not None and value < low:
        raise UserError(f"reference {name} must be >= {low}, got {value!r}")


@dataclass(frozen=True)
class Sine(_Packed):
    """q_d = A sin(2 pi f t + phase). amplitude_rad [rad], frequency_hz [Hz], phase_rad [rad]."""

    amplitude_rad: float = math.radians(10.0)
    frequency_hz: float = 2.0
    phase_rad: float = 0.0

    def __post_init__(self):
        _check("amplitude_rad", self.amplitude_rad, low=0.0)
        _check("frequency_hz", self.frequency_hz, positive=True)
        _check("phase_rad", self.phase_rad)
        pack_sine(self._pack(1, 1), 0, float(self.amplitude_rad), float(self.frequency_hz), float(self.phase_rad))


@dataclass(frozen=True)
class Chirp(_Packed):
    """Sweep from f_start_hz to f_end_hz over duration_s [s], then held at f_end_hz.

    The frequency follows a quintic smoothstep rather than a straight line so
    that f, f' and f'' are continuous at both ends: a linear chirp that stops
    sweeping makes the reference acceleration jump, which the feedback
    linearization would see as a step in z3.
    """

    amplitude_rad: float = math.radians(10.0)
    f_start_hz: float = 0.5
    f_end_hz: float = 3.5
    duration_s: float = 10.0

    def __post_init__(self):
        _check("amplitude_rad", self.amplitude_rad, low=0.0)
        _check("f_start_hz", self.f_start_hz, positive=True)
        _check("f_end_hz", self.f_end_hz, positive=True)
        _check("duration_s", self.duration_s, positive=True)
        pack_chirp(self._pack(1, 2), 0, float(self.amplitude_rad), float(self.f_start_hz), float(self.f_end_hz),
                   float(self.duration_s))


@dataclass(frozen=True)
class FrequencySteps(_Packed):
    """Sine whose frequency holds each of frequencies_hz for hold_s [s], then moves to
    the next by a quintic smoothstep over transition_s [s] (f, f', f'' continuous)."""

    amplitude_rad: float = math.radians(10.0)
    frequencies_hz: tuple = (1.5, 2.5, 2.0)
    hold_s: float = 3.0
    transition_s: float = 0.5

    def __post_init__(self):
        _check("amplitude_rad", self.amplitude_rad, low=0.0)
        _check("hold_s", self.hold_s, positive=True)
        _check("transition_s", self.transition_s, positive=True)
        freqs = tuple(self.frequencies_hz)
        if len(freqs) < 1:
            raise UserError("reference frequencies_hz must list at least one frequency")
        for f in freqs:
            _check("frequencies_hz entry", f, positive=True)
        object.__setattr__(self, "frequencies_hz", freqs)
        pack_steps(self._pack(1, steps_segments(len(freqs))), 0, float(self.amplitude_rad),
                   np.array(freqs, dtype=float), float(self.hold_s), float(self.transition_s))


@dataclass(frozen=True)
class MultiSine(_Packed):
    """Sum of sines A_j sin(2 pi f_j t + phase_j); dominant frequency = that of the largest A_j."""

    amplitudes_rad: tuple = (math.radians(7.0), math.radians(3.0))
    frequencies_hz: tuple = (1.5, 2.7)
    phases_rad: tuple = (0.0, 0.0)

    def __post_init__(self):
        amps, freqs, phases = (tuple(self.amplitudes_rad), tuple(self.frequencies_hz),
                               tuple(self.phases_rad))
        if not (len(amps) == len(freqs) == len(phases) >= 1):
            raise UserError("reference amplitudes_rad, frequencies_hz and phases_rad must have "
                             f"the same non-zero length, got {len(amps)}, {len(freqs)}, {len(phases)}")
        for a, f, p in zip(amps, freqs, phases):
            _check("amplitudes_rad entry", a, low=0.0)
            _check("frequencies_hz entry", f, positive=True)
            _check("phases_rad entry", p)
        object.__setattr__(self, "amplitudes_rad", amps)
        object.__setattr__(self, "frequencies_hz", freqs)
        object.__setattr__(self, "phases_rad", phases)
        pack_multisine(self._pack(len(amps), 1), 0, np.array(amps, dtype=float), np.array(freqs, dtype=float),
                       np.array(phases, dtype=float))


REFERENCE_KINDS = {"sine": Sine, "chirp": Chirp, "steps": FrequencySteps, "multisine": MultiSine}


def make_reference(spec):
    """Build a reference from a dict such as {"kind": "sine", "frequency_hz": 2, "amplitude_deg": 10}.

    Angles may be given in degrees with `_deg` instead of `_rad` in the key. A `name` key (a suite's
    label) is ignored. Kind "gait" builds the multi-sine of a walking curve (`vts_rl.gait`).

    :param spec: a mapping with `kind` and that kind's fields, or a reference object (anything with
        `sample`), returned unchanged
    :returns: a Sine, Chirp, FrequencySteps or MultiSine
    :raises UserError: one line naming the key and the value
    """
    if hasattr(spec, "sample"):
        return spec
    if not isinstance(spec, dict):
        raise UserError(f"reference must be a dict with a 'kind' key, got {spec!r}")
    spec = dict(spec)
    kind = spec.pop("kind", None)
    if kind == GAIT:
        return _gait_reference(spec)
    if not isinstance(kind, str) or kind not in REFERENCE_KINDS:
        raise UserError(f"reference kind must be one of {sorted(REFERENCE_KINDS)}, got {kind!r}")
    cls = REFERENCE_KINDS[kind]
    kwargs = {}
    spec.pop("name", None)  # a suite's label for the reference, not part of its definition
    for key, value in spec.items():
        values = value if isinstance(value, (list, tuple)) else [value]
        for v in values:
            _check(key + (" entry" if values is value else ""), v)
        if key.endswith("_deg"):
            key = key[:-4] + "_rad"
            value = tuple(math.radians(v) for v in value) if isinstance(value, (list, tuple)) else math.radians(value)
        elif isinstance(value, list):
            value = tuple(value)
        kwargs[key] = value
    fields = cls.__dataclass_fields__
    for key, value in kwargs.items():
        if key not in fields:
            raise UserError(f"reference kind {kind!r} has no key {key!r}; known: {', '.join(sorted(fields))}")
        if isinstance(fields[key].default, tuple) != isinstance(value, tuple):
            shape = "a list of numbers" if isinstance(fields[key].default, tuple) else "a number"
            raise UserError(f"reference {kind} {key} must be {shape}, got {spec[key] if key in spec else value!r}")
    return cls(**kwargs)


GAIT = "gait"  # a multi-sine built from walking data (vts_rl.gait)
GAIT_KEYS = ("joint", "cadence_hz", "amplitude_deg", "phase_rad")


def _gait_reference(spec: dict) -> "MultiSine":
    """{kind: gait, joint: knee, cadence_hz: 1.0, amplitude_deg: 10, phase_rad: 0} as its multi-sine."""
    from .gait import gait_multisine

    spec.pop("name", None)
    for key, value in spec.items():
        if key not in GAIT_KEYS:
            raise UserError(f"reference kind 'gait' has no key {key!r}; known: {', '.join(GAIT_KEYS)}")
        if key != "joint":
            _check(key, value, positive=key in ("cadence_hz", "amplitude_deg"))
    ms = gait_multisine(**spec)
    return MultiSine(ms["amplitudes_rad"], ms["frequencies_hz"], ms["phases_rad"])


@dataclass(frozen=True)
class ReferenceFamily:
    """The training references: a kind uniform over `kinds`, amplitude uniform in amplitude_deg [deg],
    frequencies uniform in frequency_hz [Hz]; sines get a uniform phase, chirps sweep between two
    drawn frequencies over FAMILY_CHIRP_DURATION_S, steps hold three drawn frequencies, multi-sines
    add a second frequency with 30 % of the amplitude (FAMILY_MULTISINE_SHARES), random phases.

    A draw takes `rng.integers(len(kinds))` and then `rng.random(FAMILY_UNIFORMS[kind])`; the env
    draws the same way and packs the reference in its compiled reset (`family_pack`).
    """

    kinds: tuple = ("sine",)
    frequency_hz: tuple = (1.0, 3.0)
    amplitude_deg: tuple = (10.0, 10.0)

    @classmethod
    def from_mapping(cls, mapping: dict) -> "ReferenceFamily":
        """From the env's `reference_family` argument (validated by `EnvConfig`)."""
        return cls(tuple(mapping.get("kinds", cls.kinds)),
                   tuple(float(v) for v in mapping.get("frequency_hz", cls.frequency_hz)),
                   tuple(float(v) for v in mapping.get("amplitude_deg", cls.amplitude_deg)))

    @property
    def kind_codes(self) -> np.ndarray:
        return np.array([KIND_CODES[k] for k in self.kinds], dtype=np.int64)

    @property
    def components(self) -> int:
        """Most components a drawn reference has."""
        return len(FAMILY_MULTISINE_SHARES) if "multisine" in self.kinds else 1

    @property
    def segments(self) -> int:
        """Most frequency segments a drawn reference has."""
        steps = steps_segments(FAMILY_STEPS_COUNT) if "steps" in self.kinds else 1
        return max(steps, 2 if "chirp" in self.kinds else 1)

    def uniforms(self, kind_index: int) -> int:
        """Uniforms a draw of self.kinds[kind_index] takes."""
        return FAMILY_UNIFORMS[KIND_CODES[self.kinds[kind_index]]]

    def reference(self, kind_index: int, params) -> "Sine | Chirp | FrequencySteps | MultiSine":
        """The reference object of a draw: kind index and the parameter row `family_pack` wrote."""
        kind = self.kinds[kind_index]
        amp, f = float(params[0]), float(params[1])
        if kind == "sine":
            return Sine(amp, f, float(params[2]))
        if kind == "chirp":
            return Chirp(amp, f, float(params[2]), FAMILY_CHIRP_DURATION_S)
        if kind == "steps":
            return FrequencySteps(amp, tuple(float(v) for v in params[2:2 + FAMILY_STEPS_COUNT]),
                                  FAMILY_STEPS_HOLD_S, FAMILY_STEPS_TRANSITION_S)
        return MultiSine(tuple(s * amp for s in FAMILY_MULTISINE_SHARES), (f, float(params[2])),
                         (float(params[3]), float(params[4])))

    def draw(self, rng: np.random.Generator):
        """One reference drawn with rng, exactly as an env reset draws it."""
        kind_index = int(rng.integers(len(self.kinds)))
        u = rng.random(self.uniforms(kind_index))
        scratch = empty_reference_arrays(1, self.components, self.segments)
        params = np.zeros(FAMILY_PARAMS)
        family_pack(scratch, 0, self.kind_codes[kind_index], u, self.frequency_hz[0], self.frequency_hz[1],
                    self.amplitude_deg[0], self.amplitude_deg[1], params)
        return self.reference(kind_index, params)
