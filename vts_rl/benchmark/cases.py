"""Per-case numbers of a run's episode rows: means over the evaluation seeds, who passes, the opponent.

A case is one (scenario, reference) pair; the gate is protocol v3's (`gate.py`). Shared by the verdicts,
the targets and the MPC and distillation sections of a report.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np

from ..typing_aliases import Row
from .gate import passes

if TYPE_CHECKING:
    from ..methods import Method

Case = tuple[str, str]  # (scenario, reference label)
CaseMeans = dict[Case, tuple[float, float, bool]]  # case: (energy [J], RMS [deg], terminated any)


def case_means(rows: Sequence[Row], method: str, episodes: set | None = None) -> CaseMeans:
    """{(scenario, reference): (energy [J], RMS [deg], terminated any)} averaged over evaluation seeds
    (with `episodes`, a set of (scenario, reference, seed): over those episodes only)."""
    out: dict = {}
    for r in rows:
        if r["method"] == method and (episodes is None or (r["scenario"], r["reference"], r["seed"]) in episodes):
            out.setdefault((r["scenario"], r["reference"]), []).append(r)
    return {case: (float(np.mean([r["total_energy_j"] for r in rs])), float(np.mean([r["rms_error_deg"] for r in rs])),
                   any(r["terminated"] for r in rs)) for case, rs in out.items()}


def case_passes(rows: Sequence[Row], method: str) -> dict[Case, bool]:
    """{case: whether `method` passes it: no terminated episode and a mean RMS error within the gate (rows
    carry `gate_deg`: gate.annotate)}."""
    per: dict = {}
    for r in rows:
        if r["method"] == method:
            per.setdefault((r["scenario"], r["reference"]), []).append(r)
    return {case: passes(rs) for case, rs in per.items()}


def opponent_names(methods: Sequence[Method]) -> list[str]:
    """The deployable model-based methods (kind "baseline"; not the optimal bound, not agents)."""
    return [m.name for m in methods if m.kind == "baseline"]


def opponents(rows: Sequence[Row], methods: Sequence[Method],
              among: Sequence[str] | None = None) -> dict[Case, tuple[str, float, float]]:
    """{case: (baseline name, energy, RMS)}: the least-energy baseline that passes the gate (cases where
    none passes are absent); with `among`, the least-energy of those baselines only."""
    baselines = [b for b in opponent_names(methods) if among is None or b in among]
    means = {b: case_means(rows, b) for b in baselines}
    passes = {b: case_passes(rows, b) for b in baselines}
    out = {}
    for case in dict.fromkeys((r["scenario"], r["reference"]) for r in rows):  # the suite's order
        alive = [(means[b][case][0], means[b][case][1], b) for b in baselines if passes[b].get(case)]
        if alive:
            e, rms, b = min(alive)
            out[case] = (b, e, rms)
    return out


def score_matrix(member_means: Sequence[CaseMeans], cases: Sequence[Case], opp: dict[Case, tuple[str, float, float]],
                 key: str) -> np.ndarray:
    """(seeds, cases) scores of a group: energy over the opponent's (`key` "energy"), or the RMS error [deg]
    (targets.py); `member_means` are the members' `case_means`, `opp` the `opponents`."""
    s = np.empty((len(member_means), len(cases)))
    for i, means in enumerate(member_means):
        for j, case in enumerate(cases):
            e, rms, _ = means[case]
            s[i, j] = e / opp[case][1] if key == "energy" else rms
    return s
