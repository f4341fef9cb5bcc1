"""Reference trajectories q_d(t) for the link angle, with analytic derivatives.

Every reference answers `sample(t_s) -> array (n, 6)` with the columns of
REF_FIELDS: q_d [rad] and its 1st-4th time derivatives [rad/s^k] (the
feedback linearization needs the 4th), and the current dominant frequency
[Hz] (the stiffness laws need it).

Sine, chirp and smooth frequency steps are all q_d = A sin(theta(t)) with a
piecewise-polynomial frequency profile f(t), theta = 2 pi int f dt; the
derivatives follow from Faa di Bruno's formula with theta', ..., theta''''.
A multi-sine is a sum of fixed sines. Every kind is held in one packed form
(`reference_packing.ReferenceArrays`) that the Python `sample` and the env's compiled kernel
evaluate with the same code; `ReferenceFamily` draws training references.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Mapping, Protocol, Union

import numpy as np

from .errors import UserError
from .reference_packing import (
    F_AMPS,
    FAMILY_CHIRP_DURATION_S,
    FAMILY_FOURIER_HARMONICS,
    FAMILY_MULTISINE_SHARES,
    FAMILY_PARAMS,
    FAMILY_STEPS_COUNT,
    FAMILY_STEPS_HOLD_S,
    FAMILY_STEPS_TRANSITION_S,
    FAMILY_UNIFORMS,
    KIND_CODES,
    ReferenceArrays,
    empty_reference_arrays,
    family_pack,
    pack_chirp,
    pack_multisine,
    pack_sine,
    pack_steps,
    sample_packed,
    steps_segments,
)
from .typing_aliases import ArrayLike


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

    def sample(self, t_s: ArrayLike) -> np.ndarray:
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
# what a training family may draw: the kinds above and "fourier", a random Fourier series (drawn as a MultiSine)
FAMILY_KINDS = (*REFERENCE_KINDS, "fourier")
BuiltinReference = Union[Sine, Chirp, FrequencySteps, MultiSine]


class Reference(Protocol):
    """What the package asks of a reference: at times t_s [s], rows of REF_FIELDS (q_d [rad], its
    derivatives 1-4 [rad/s^j] and the dominant frequency [Hz]). The built-in kinds also carry `packed`
    (the env's compiled layout)."""

    def sample(self, t_s: ArrayLike) -> np.ndarray:
        ...


class PackedReference(Reference, Protocol):
    """A reference the env can run: with its compiled layout (the built-in kinds)."""

    @property
    def packed(self) -> ReferenceArrays:
        ...


def make_reference(spec: Mapping[str, Any] | Reference) -> Reference:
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
    fields = {f.name: f for f in dataclasses.fields(cls)}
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
    add a second frequency with 30 % of the amplitude (FAMILY_MULTISINE_SHARES), random phases;
    "fourier" draws 1 to FAMILY_FOURIER_HARMONICS harmonics of a fundamental, every harmonic inside the
    frequency range, amplitude shares falling off as u_j / j (summing to the drawn amplitude), random
    phases (a MultiSine).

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
        if "fourier" in self.kinds:
            return FAMILY_FOURIER_HARMONICS
        return len(FAMILY_MULTISINE_SHARES) if "multisine" in self.kinds else 1

    @property
    def segments(self) -> int:
        """Most frequency segments a drawn reference has."""
        steps = steps_segments(FAMILY_STEPS_COUNT) if "steps" in self.kinds else 1
        return max(steps, 2 if "chirp" in self.kinds else 1)

    def uniforms(self, kind_index: int) -> int:
        """Uniforms a draw of self.kinds[kind_index] takes."""
        return FAMILY_UNIFORMS[KIND_CODES[self.kinds[kind_index]]]

    def reference(self, kind_index: int, params: np.ndarray) -> BuiltinReference:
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
        if kind == "fourier":
            n, h = int(params[2]), FAMILY_FOURIER_HARMONICS
            return MultiSine(tuple(float(a) for a in params[F_AMPS:F_AMPS + n]), tuple((j + 1) * f for j in range(n)),
                             tuple(float(p) for p in params[F_AMPS + h:F_AMPS + h + n]))
        return MultiSine(tuple(s * amp for s in FAMILY_MULTISINE_SHARES), (f, float(params[2])),
                         (float(params[3]), float(params[4])))

    def draw(self, rng: np.random.Generator) -> BuiltinReference:
        """One reference drawn with rng, exactly as an env reset draws it."""
        kind_index = int(rng.integers(len(self.kinds)))
        u = rng.random(self.uniforms(kind_index))
        scratch = empty_reference_arrays(1, self.components, self.segments)
        params = np.zeros(FAMILY_PARAMS)
        family_pack(scratch, 0, self.kind_codes[kind_index], u, self.frequency_hz[0], self.frequency_hz[1],
                    self.amplitude_deg[0], self.amplitude_deg[1], params)
        return self.reference(kind_index, params)
