"""Protocol v3's tracking gate: a method passes an episode only if it tracks.

An episode *passes* when it did not terminate and its RMS error is at most the case's gate,
min(gate.relative x the reference's own RMS, gate.max_deg) (default 10 % and 1 deg; `suite_spec.Gate`).
The reference's own RMS is that of q_d over the episode's control steps, i.e. the error of holding the
link at 0 rad: a gate of 10 % of it says "tracks ten times better than not moving", and the 1 deg
ceiling keeps the gate a tracking standard on large references. A method passes a *case* (scenario,
reference) when none of its episodes there terminated and its mean RMS error over them is within the
gate (`cases.case_passes`). Everything here is computed from the reference and the episode rows.
"""

from __future__ import annotations

import functools
import json
import math
from typing import Any, Mapping, Sequence

import numpy as np

from ..references import make_reference
from ..suite_spec import Gate, Suite
from ..typing_aliases import Row

PROTOCOL_VERSION = 3  # the verdict rules this package applies; results.json and every report record it


@functools.lru_cache(maxsize=512)
def _reference_rms_deg(spec_json: str, steps: int, period_s: float) -> float:
    t = np.arange(1, steps + 1) * period_s
    q = make_reference(json.loads(spec_json)).sample(t)[:, 0]
    return math.degrees(float(np.sqrt(np.mean(q * q))))


def reference_rms_deg(spec: Mapping[str, Any], steps: int, period_s: float | None = None) -> float:
    """RMS of the reference angle q_d over control steps 1..steps [deg] (the error of holding q_o = 0).

    :param spec: a reference spec (suite mapping)
    :param steps: episode length [control periods]
    :param period_s: control period [s] (default: the env's)
    """
    if period_s is None:
        from ..envs.config import EnvConfig

        period_s = EnvConfig.from_kwargs().period_s
    return _reference_rms_deg(json.dumps(dict(spec), sort_keys=True), int(steps), float(period_s))


def gate_deg(gate: Gate, reference_rms: float) -> float:
    """The RMS error an episode may have and pass [deg]."""
    return min(gate.relative * reference_rms, gate.max_deg)


def suite_gates(suite: Suite) -> dict[str, tuple[float, float]]:
    """{reference label: (its own RMS [deg], its gate [deg])} of a suite."""
    out = {}
    for ref in suite.references:
        rms = reference_rms_deg(ref.spec, suite.episode_steps)
        out[ref.label] = (rms, gate_deg(suite.gate, rms))
    return out


def episode_passes(row: Row, gate: float) -> bool:
    return not row["terminated"] and row["rms_error_deg"] <= gate


def passes(rows: Sequence[Row]) -> bool:
    """Whether a method passes with these episodes of one reference (a case, or a ladder level's episodes of
    one reference): none terminated and their mean RMS error is within the gate the rows carry."""
    return (not any(r["terminated"] for r in rows)
            and float(np.mean([r["rms_error_deg"] for r in rows])) <= rows[0]["gate_deg"])


def annotate(rows: Sequence[Row], suite: Suite) -> None:
    """Add reference_rms_deg, gate_deg and passed to every episode row (in place)."""
    gates = suite_gates(suite)
    for r in rows:
        ref_rms, g = gates[r["reference"]]
        r["reference_rms_deg"] = ref_rms
        r["gate_deg"] = g
        r["passed"] = episode_passes(r, g)
