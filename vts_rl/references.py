"""Reference trajectories q_d(t) for the link angle, with analytic derivatives.

Every reference answers `sample(t_s) -> array (n, 6)` with the columns of
REF_FIELDS: q_d [rad] and its 1st-4th time derivatives [rad/s^k] (the
feedback linearization needs the 4th), and the current dominant frequency
[Hz] (the stiffness laws need it).

Sine, chirp and smooth frequency steps are all q_d = A sin(theta(t)) with a
piecewise-polynomial frequency profile f(t), theta = 2 pi int f dt; the
derivatives follow from Faa di Bruno's formula with theta', ..., theta''''.
A multi-sine is a sum of fixed sines.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

REF_FIELDS = ("q_d_rad", "dq_d_rad_per_s", "ddq_d_rad_per_s2", "d3q_d_rad_per_s3",
              "d4q_d_rad_per_s4", "frequency_hz")
R_Q, R_DQ, R_DDQ, R_D3Q, R_D4Q, R_FREQ = range(len(REF_FIELDS))

TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _profile_sine_table(t, breaks, coeffs, theta0, amplitude):
    """(n, 6) table of A sin(theta) and derivatives 1-4 plus f, for a piecewise-polynomial f.

    Compiled: the environments build a table of ~1000 samples at every reset.
    Derivatives by Faa di Bruno with theta^(j) = 2 pi f^(j-1).
    """
    n = t.shape[0]
    n_seg, deg = coeffs.shape
    out = np.empty((n, 6))
    for m in range(n):
        seg = np.searchsorted(breaks, t[m], side="right") - 1
        seg = min(max(seg, 0), n_seg - 1)
        tau = t[m] - breaks[seg]
        f = 0.0
        df = 0.0
        ddf = 0.0
        d3f = 0.0
        integ = 0.0
        p = 1.0  # tau ** k
        for k in range(deg):
            a = coeffs[seg, k]
            integ += a * p * tau / (k + 1)
            f += a * p
            if k + 1 < deg:
                df += (k + 1) * coeffs[seg, k + 1] * p
            if k + 2 < deg:
                ddf += (k + 2) * (k + 1) * coeffs[seg, k + 2] * p
            if k + 3 < deg:
                d3f += (k + 3) * (k + 2) * (k + 1) * coeffs[seg, k + 3] * p
            p *= tau
        theta = theta0[seg] + TWO_PI * integ
        th1 = TWO_PI * f
        th2 = TWO_PI * df
        th3 = TWO_PI * ddf
        th4 = TWO_PI * d3f
        sn = math.sin(theta)
        cs = math.cos(theta)
        out[m, 0] = amplitude * sn
        out[m, 1] = amplitude * cs * th1
        out[m, 2] = amplitude * (-sn * th1 * th1 + cs * th2)
        out[m, 3] = amplitude * (-cs * th1 ** 3 - 3.0 * sn * th1 * th2 + cs * th3)
        out[m, 4] = amplitude * (sn * th1 ** 4 - 6.0 * cs * th1 * th1 * th2 - 3.0 * sn * th2 * th2
                                 - 4.0 * sn * th1 * th3 + cs * th4)
        out[m, 5] = f
    return out


class _ProfileSine:
    """A sin(2 pi int_0^t f + phase) with f piecewise polynomial in local time."""

    def _build(self, amplitude_rad, breaks_s, freq_polys, phase_rad=0.0):
        # freq_polys[j]: coefficients of f on segment j in local time, lowest order first.
        deg = max(len(p) for p in freq_polys)
        coeffs = np.zeros((len(freq_polys), deg))
        for j, p in enumerate(freq_polys):
            coeffs[j, :len(p)] = p
        breaks = np.asarray(breaks_s, dtype=float)
        theta0 = np.zeros(len(freq_polys))
        theta0[0] = phase_rad
        for j in range(1, len(freq_polys)):
            span = breaks[j] - breaks[j - 1]
            integral = sum(coeffs[j - 1, n] * span ** (n + 1) / (n + 1) for n in range(deg))
            theta0[j] = theta0[j - 1] + TWO_PI * integral
        # The subclasses are frozen dataclasses: set the derived tables directly.
        object.__setattr__(self, "_amplitude", float(amplitude_rad))
        object.__setattr__(self, "_breaks", breaks)
        object.__setattr__(self, "_coeffs", coeffs)
        object.__setattr__(self, "_theta0", theta0)

    def sample(self, t_s) -> np.ndarray:
        t = np.ascontiguousarray(np.atleast_1d(np.asarray(t_s, dtype=float)))
        return _profile_sine_table(t, self._breaks, self._coeffs, self._theta0, self._amplitude)


def _smoothstep_poly(f_from, f_to, span_s):
    """Coefficients (lowest first, local time) of f_from + d (10u^3 - 15u^4 + 6u^5), u = t/span."""
    d, T = f_to - f_from, span_s
    return [f_from, 0.0, 0.0, 10 * d / T ** 3, -15 * d / T ** 4, 6 * d / T ** 5]


def _check(name, value, low=None, positive=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"reference {name} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ValueError(f"reference {name} must be > 0, got {value!r}")
    if low is not None and value < low:
        raise ValueError(f"reference {name} must be >= {low}, got {value!r}")


@dataclass(frozen=True)
class Sine(_ProfileSine):
    """q_d = A sin(2 pi f t + phase). amplitude_rad [rad], frequency_hz [Hz], phase_rad [rad]."""

    amplitude_rad: float = math.radians(10.0)
    frequency_hz: float = 2.0
    phase_rad: float = 0.0

    def __post_init__(self):
        _check("amplitude_rad", self.amplitude_rad, low=0.0)
        _check("frequency_hz", self.frequency_hz, positive=True)
        _check("phase_rad", self.phase_rad)
        self._build(self.amplitude_rad, [0.0], [[self.frequency_hz]], self.phase_rad)


@dataclass(frozen=True)
class Chirp(_ProfileSine):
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
        self._build(self.amplitude_rad, [0.0, self.duration_s],
                    [_smoothstep_poly(self.f_start_hz, self.f_end_hz, self.duration_s), [self.f_end_hz]])


@dataclass(frozen=True)
class FrequencySteps(_ProfileSine):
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
            raise ValueError("reference frequencies_hz must list at least one frequency")
        for f in freqs:
            _check("frequencies_hz entry", f, positive=True)
        object.__setattr__(self, "frequencies_hz", freqs)
        breaks, polys, t = [], [], 0.0
        T = self.transition_s
        for j, f in enumerate(freqs):
            breaks.append(t)
            polys.append([f])
            t += self.hold_s
            if j + 1 < len(freqs):
                breaks.append(t)
                polys.append(_smoothstep_poly(f, freqs[j + 1], T))
                t += T
        self._build(self.amplitude_rad, breaks, polys)


@dataclass(frozen=True)
class MultiSine:
    """Sum of sines A_j sin(2 pi f_j t + phase_j); dominant frequency = that of the largest A_j."""

    amplitudes_rad: tuple = (math.radians(7.0), math.radians(3.0))
    frequencies_hz: tuple = (1.5, 2.7)
    phases_rad: tuple = (0.0, 0.0)

    def __post_init__(self):
        amps, freqs, phases = (tuple(self.amplitudes_rad), tuple(self.frequencies_hz),
                               tuple(self.phases_rad))
        if not (len(amps) == len(freqs) == len(phases) >= 1):
            raise ValueError("reference amplitudes_rad, frequencies_hz and phases_rad must have "
                             f"the same non-zero length, got {len(amps)}, {len(freqs)}, {len(phases)}")
        for a, f, p in zip(amps, freqs, phases):
            _check("amplitudes_rad entry", a, low=0.0)
            _check("frequencies_hz entry", f, positive=True)
            _check("phases_rad entry", p)
        object.__setattr__(self, "amplitudes_rad", amps)
        object.__setattr__(self, "frequencies_hz", freqs)
        object.__setattr__(self, "phases_rad", phases)
        object.__setattr__(self, "_parts", tuple(Sine(a, f, p) for a, f, p in zip(amps, freqs, phases)))

    def sample(self, t_s) -> np.ndarray:
        out = sum(part.sample(t_s) for part in self._parts)
        out[:, R_FREQ] = self.frequencies_hz[int(np.argmax(self.amplitudes_rad))]
        return out


REFERENCE_KINDS = {"sine": Sine, "chirp": Chirp, "steps": FrequencySteps, "multisine": MultiSine}


def make_reference(spec):
    """Build a reference from a dict such as {"kind": "sine", "frequency_hz": 2, "amplitude_deg": 10}.

    Angles may be given in degrees with `_deg` instead of `_rad` in the key.
    A reference object (anything with `sample`) is returned unchanged.
    """
    if hasattr(spec, "sample"):
        return spec
    if not isinstance(spec, dict):
        raise ValueError(f"reference must be a dict with a 'kind' key, got {spec!r}")
    spec = dict(spec)
    kind = spec.pop("kind", None)
    if kind not in REFERENCE_KINDS:
        raise ValueError(f"reference kind must be one of {sorted(REFERENCE_KINDS)}, got {kind!r}")
    cls = REFERENCE_KINDS[kind]
    kwargs = {}
    for key, value in spec.items():
        if key.endswith("_deg"):
            key = key[:-4] + "_rad"
            value = tuple(math.radians(v) for v in value) if isinstance(value, (list, tuple)) else math.radians(value)
        elif isinstance(value, list):
            value = tuple(value)
        kwargs[key] = value
    fields = set(cls.__dataclass_fields__)
    for key in kwargs:
        if key not in fields:
            raise ValueError(f"reference kind {kind!r} has no key {key!r}; known: {', '.join(sorted(fields))}")
    return cls(**kwargs)
