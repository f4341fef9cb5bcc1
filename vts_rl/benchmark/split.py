"""Train/test split of a suite: the family the agents may train on, and references outside it.

A suite may declare `training_family` (the env's `reference_family` format:
kinds, frequency_hz [Hz], amplitude_deg [deg]). Its references are then a test
set: none may lie inside the family, and an agent is *held out* from them
only if everything it trained on lies inside the family.

"Inside" is read generously, so that "outside" is strict: a reference lies
inside when the family draws its kind and every one of its frequencies and
its amplitude (a multi-sine's summed amplitudes) fall in the family's ranges,
whatever its phases, durations or shares. A family with the "fourier" kind
(random Fourier series) draws every multi-sine and gait curve this way too:
their shape is a sum of sines, read generously as a Fourier series. Without it
a gait reference is never inside: no other kind draws five harmonics of a
walking curve.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from ..envs.registry import registered_spec
from ..errors import UserError
from ..references import Chirp, FrequencySteps, MultiSine, ReferenceFamily, Sine, make_reference

if TYPE_CHECKING:
    from ..references import Reference


SPLIT_KEY = "training_family"
SUMS_OF_SINES = ("multisine", "gait")  # what a "fourier" family is read as drawing (see the module docstring)


def reference_extent(spec: Mapping[str, Any] | Reference) -> tuple[str, tuple[float, ...], float]:
    """(kind, frequencies [Hz], amplitude [deg]) of a reference spec, as the family draws them."""
    kind = spec["kind"] if isinstance(spec, dict) else None
    ref = make_reference(spec)
    if isinstance(ref, Sine):
        return kind or "sine", (ref.frequency_hz,), math.degrees(ref.amplitude_rad)
    if isinstance(ref, Chirp):
        return kind or "chirp", (ref.f_start_hz, ref.f_end_hz), math.degrees(ref.amplitude_rad)
    if isinstance(ref, FrequencySteps):
        return kind or "steps", tuple(ref.frequencies_hz), math.degrees(ref.amplitude_rad)
    if isinstance(ref, MultiSine):
        return kind or "multisine", tuple(ref.frequencies_hz), math.degrees(sum(ref.amplitudes_rad))
    raise UserError(f"reference {spec!r}: not a kind the split can place")


def family_draws(family: ReferenceFamily, spec: Mapping[str, Any] | Reference) -> bool:
    """Whether `spec` lies inside `family` (see the module docstring)."""
    kind, freqs, amp = reference_extent(spec)
    if "fourier" in family.kinds and kind in SUMS_OF_SINES:
        kind = "fourier"
    lo_f, hi_f = family.frequency_hz
    lo_a, hi_a = family.amplitude_deg
    tol = 1e-9
    return (kind in family.kinds and all(lo_f - tol <= f <= hi_f + tol for f in freqs)
            and lo_a - tol <= amp <= hi_a + tol)


def family_within(inner: ReferenceFamily, outer: ReferenceFamily) -> bool:
    """Whether every reference `inner` draws, `outer` draws too."""
    return (set(inner.kinds) <= set(outer.kinds) and outer.frequency_hz[0] <= inner.frequency_hz[0]
            and inner.frequency_hz[1] <= outer.frequency_hz[1] and outer.amplitude_deg[0] <= inner.amplitude_deg[0]
            and inner.amplitude_deg[1] <= outer.amplitude_deg[1])


def validate_split(fam: Any, references: Sequence[Mapping[str, Any]], origin: str) -> None:
    """A suite's training_family is a valid family and none of its references lies inside it.

    :param fam: the suite's `training_family` (None: no split declared)
    :param references: the suite's reference specs
    :param origin: the suite file, for the errors
    """
    from ..envs.config import EnvConfig
    from ..suite_spec import reference_label

    if fam is None:
        return
    try:
        EnvConfig.from_kwargs(reference_family=fam)
    except UserError as exc:
        raise UserError(f"{origin}: {SPLIT_KEY}: {exc}") from None
    family = ReferenceFamily.from_mapping(fam)
    for j, ref in enumerate(references):
        if family_draws(family, ref):
            raise UserError(f"{origin}: references[{j}] ({reference_label(ref)!r}) lies inside {SPLIT_KEY}; a test "
                            "reference must differ in kind, a frequency or its amplitude")


def trained_within(env_id: str, env_kwargs: dict, family: ReferenceFamily) -> bool:
    """Whether an agent trained on `env_id` with `env_kwargs` saw only references inside `family`."""
    from ..envs.config import EnvConfig

    cfg = EnvConfig.from_kwargs(**{**registered_spec(env_id).kwargs, **(env_kwargs or {})})
    if cfg.reference is not None:
        return family_draws(family, cfg.reference)
    return family_within(ReferenceFamily.from_mapping(cfg.reference_family), family)


def _rounded(value: float) -> float:
    return round(float(value), 4)


def reference_as_spec(ref: Reference) -> dict[str, Any]:
    """A suite spec (deg, Hz, s; 4 decimals) of a built-in reference object."""
    if isinstance(ref, Sine):
        return {"kind": "sine", "frequency_hz": _rounded(ref.frequency_hz),
                "amplitude_deg": _rounded(math.degrees(ref.amplitude_rad)), "phase_rad": _rounded(ref.phase_rad)}
    if isinstance(ref, Chirp):
        return {"kind": "chirp", "f_start_hz": _rounded(ref.f_start_hz), "f_end_hz": _rounded(ref.f_end_hz),
                "duration_s": float(ref.duration_s), "amplitude_deg": _rounded(math.degrees(ref.amplitude_rad))}
    if isinstance(ref, FrequencySteps):
        return {"kind": "steps", "frequencies_hz": [_rounded(f) for f in ref.frequencies_hz],
                "hold_s": float(ref.hold_s), "transition_s": float(ref.transition_s),
                "amplitude_deg": _rounded(math.degrees(ref.amplitude_rad))}
    if isinstance(ref, MultiSine):
        return {"kind": "multisine", "amplitudes_deg": [_rounded(math.degrees(a)) for a in ref.amplitudes_rad],
                "frequencies_hz": [_rounded(f) for f in ref.frequencies_hz],
                "phases_rad": [_rounded(p) for p in ref.phases_rad]}
    raise UserError(f"reference {ref!r}: not a built-in kind")


def draw_iid_references(family_mapping: Mapping[str, Any], count: int, seed: int) -> list[dict[str, Any]]:
    """`count` references drawn from the training family by one numpy Generator seeded with `seed` (as an
    env reset draws them, `ReferenceFamily.draw`), as named suite specs ("iid 01: sine 1.93 Hz").

    Training envs draw from generators seeded by their training seed and copy index (small integers);
    a suite's IID seed is a large number no training config uses, so these are fresh draws."""
    from ..suite_spec import reference_label

    family = ReferenceFamily.from_mapping(dict(family_mapping))
    rng = np.random.default_rng(seed)
    out = []
    for j in range(count):
        spec = reference_as_spec(family.draw(rng))
        if not family_draws(family, spec):  # rounding to 4 decimals kept it inside (a bug otherwise)
            raise AssertionError(f"drawn reference {spec!r} left the family {family!r}")
        spec["name"] = f"iid {j + 1:02d}: {reference_label(spec)}"
        out.append(spec)
    return out


def distance_from_family(spec: Mapping[str, Any], family_mapping: Mapping[str, Any], duration_s: float,
                         period_s: float) -> dict[str, Any]:
    """How far a reference lies outside the training family, computed from its samples over the episode.

    - `power_outside`: share of the (mean-free, Hann-windowed) reference's spectral power outside the
      family's frequency band [-];
    - `octaves_outside`: the power-weighted mean distance of its spectrum from the band, in octaves
      (0 inside the band; a sine at twice the band's top frequency: 1);
    - `amplitude_octaves`: log2 of its amplitude over the family's range (0 inside; 20 deg against
      5-15 deg: 0.42); for a multi-sine the summed amplitudes (as `family_draws` reads it);
    - `offset_deg`: its mean [deg] (the family's references have none);
    - `kind_in_family`: whether the family draws its kind.
    """
    family = ReferenceFamily.from_mapping(dict(family_mapping))
    t = np.arange(1, int(round(duration_s / period_s)) + 1) * period_s
    q = make_reference(dict(spec)).sample(t)[:, 0]
    offset = float(np.mean(q))
    x = (q - offset) * np.hanning(len(q))
    power = (np.abs(np.fft.rfft(x)) ** 2)[1:]  # the mean is taken out: no DC bin
    freq = np.fft.rfftfreq(len(q), period_s)[1:]
    lo, hi = family.frequency_hz
    octaves = np.where(freq < lo, np.log2(lo / freq), np.where(freq > hi, np.log2(freq / hi), 0.0))
    total = float(power.sum())
    kind, _, amp = reference_extent(dict(spec))
    a_lo, a_hi = family.amplitude_deg
    amp_oct = math.log2(a_lo / amp) if amp < a_lo else (math.log2(amp / a_hi) if amp > a_hi else 0.0)
    return {"power_outside": float(power[octaves > 0].sum() / total) if total > 0 else 0.0,
            "octaves_outside": float((power * octaves).sum() / total) if total > 0 else 0.0,
            "amplitude_octaves": amp_oct, "offset_deg": math.degrees(offset), "kind_in_family": kind in family.kinds}


def plant_inside(train_kwargs: Mapping[str, Any], test_kwargs: Mapping[str, Any]) -> bool:
    """Whether an agent trained with env kwargs `train_kwargs` saw the plants of a test scenario (env
    kwargs `test_kwargs`): the same delay and torque limit, drive friction where the test has it (with
    the test's level within the trained scale range), every mismatch half-range and sensor-noise
    standard deviation of the test at most the trained one, nothing perturbed in the test that training
    left nominal."""
    from ..envs.config import EnvConfig

    train = EnvConfig.from_kwargs(**dict(train_kwargs))
    test = EnvConfig.from_kwargs(**dict(test_kwargs))
    if train.action_delay_steps != test.action_delay_steps:
        return False
    if train.params.torque_limit_nm != test.params.torque_limit_nm:
        return False
    if test.friction:
        scale = tuple(train.friction_scale_range) if train.friction_scale_range is not None else (1.0, 1.0)
        if not train.friction or not scale[0] <= 1.0 <= scale[1]:
            return False
    test_mm, train_mm = dict(test.mismatch or {}), dict(train.mismatch or {})
    if any(v > train_mm.get(k, 0.0) + 1e-12 for k, v in test_mm.items() if v > 0):
        return False
    test_noise, train_noise = dict(test.sensor_noise or {}), dict(train.sensor_noise or {})
    return not any(v > train_noise.get(k, 0.0) + 1e-12 for k, v in test_noise.items() if v > 0)
