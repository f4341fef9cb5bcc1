"""Train/test split of a suite: the family the agents may train on, and references outside it.

A suite may declare `training_family` (the env's `reference_family` format:
kinds, frequency_hz [Hz], amplitude_deg [deg]). Its references are then a test
set: none may lie inside the family, and an agent is *held out* from them
only if everything it trained on lies inside the family.

"Inside" is read generously, so that "outside" is strict: a reference lies
inside when the family draws its kind and every one of its frequencies and
its amplitude (a multi-sine's summed amplitudes) fall in the family's ranges,
whatever its phases, durations or shares. A gait reference is never inside:
no family draws its kind (five harmonics of a walking curve).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import gymnasium as gym

from ..errors import UserError
from ..references import Chirp, FrequencySteps, MultiSine, ReferenceFamily, Sine, make_reference

if TYPE_CHECKING:
    from ..references import Reference


SPLIT_KEY = "training_family"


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

    cfg = EnvConfig.from_kwargs(**{**gym.spec(env_id).kwargs, **(env_kwargs or {})})
    if cfg.reference is not None:
        return family_draws(family, cfg.reference)
    return family_within(ReferenceFamily.from_mapping(cfg.reference_family), family)
