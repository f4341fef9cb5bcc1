"""The report's representability check: each distilled agent group (imitation, no RL) against its teacher.

A policy cloned from a model-based teacher (`vts-rl distill`) shows what a network of the student's size
can represent of that teacher's behaviour on the suite's episodes, apart from whether RL finds it. Per
group and scenario, over the cases both were evaluated on (means over the evaluation seeds per case,
protocol v3's gate, `cases.case_passes`):

- cases the teacher passes, and the student's passes (mean over its training seeds);
- the student's energy over the teacher's on the cases the teacher passes and *every* training seed of the
  student passes (a ratio where one side does not track compares nothing), as rliable's IQM over
  (training seeds x cases) with its stratified-bootstrap 95 % interval (`rliable_stats.iqm_interval`);
- the median RMS error of each side over the same cases.

A teacher the suite does not run (not among its baselines) is listed, without numbers.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ..methods import Method
from ..typing_aliases import Row
from .cases import case_means, case_passes
from .markdown import fmt, table
from .rliable_stats import iqm_interval


def distilled_checks(rows: Sequence[Row], methods: Sequence[Method], groups: dict[str, list[str]],
                     scenarios: Sequence[str]) -> list[dict[str, Any]]:
    """One record per (distilled group, scenario): the numbers of the module docstring.

    :param groups: {group name: [agent method names]} (`groups.seed_groups`)
    """
    by_name = {m.name: m for m in methods}
    present = {r["method"] for r in rows}
    out: list[dict[str, Any]] = []
    for group, members in groups.items():
        first = by_name[members[0]]
        if first.category != "imitation" or not first.teacher:
            continue
        teacher = first.teacher
        if teacher not in present:
            out.append({"group": group, "teacher": teacher, "scenario": None, "seeds": len(members)})
            continue
        t_means, t_pass = case_means(rows, teacher), case_passes(rows, teacher)
        s_means = [case_means(rows, m) for m in members]
        s_pass = [case_passes(rows, m) for m in members]
        for sc in scenarios:
            cases = [c for c in t_means if c[0] == sc and all(c in means for means in s_means)]
            if not cases:
                continue
            taught = [c for c in cases if t_pass.get(c)]
            both = [c for c in taught if all(p.get(c) for p in s_pass)]
            record: dict[str, Any] = {
                "group": group, "teacher": teacher, "scenario": sc, "seeds": len(members), "cases": len(cases),
                "teacher_passes": len(taught),
                "student_passes": float(np.mean([sum(bool(p.get(c)) for c in cases) for p in s_pass])),
                "compared_cases": len(both)}
            if both:
                ratios = np.array([[means[c][0] / t_means[c][0] for c in both] for means in s_means])
                record["energy_ratio_iqm"], record["energy_ratio_lo"], record["energy_ratio_hi"] = iqm_interval(ratios)
                record["student_rms_deg_median"] = float(np.median([[m[c][1] for c in both] for m in s_means]))
                record["teacher_rms_deg_median"] = float(np.median([t_means[c][1] for c in both]))
            out.append(record)
    return out


def md_distilled(records: Sequence[dict[str, Any]]) -> list[str]:
    """## Distilled agents against their teachers (nothing where the suite has no distilled agent)."""
    if not records:
        return []
    body = []
    for r in records:
        if r["scenario"] is None:
            body.append([r["group"], r["teacher"], "-", r["seeds"], "teacher not in the suite's baselines",
                         "-", "-", "-", "-"])
            continue
        ratio = "-"
        if r["compared_cases"]:
            ratio = f"{fmt(r['energy_ratio_iqm'])} [{fmt(r['energy_ratio_lo'])}, {fmt(r['energy_ratio_hi'])}]"
        rms = (f"{fmt(r['student_rms_deg_median'])} / {fmt(r['teacher_rms_deg_median'])}"
               if r["compared_cases"] else "-")
        body.append([r["group"], r["teacher"], r["scenario"], r["seeds"], f"{r['teacher_passes']} / {r['cases']}",
                     f"{r['student_passes']:.1f} / {r['cases']}", r["compared_cases"], ratio, rms])
    header = ["distilled group", "teacher", "scenario", "training seeds", "teacher passes",
              "student passes (mean over seeds)", "cases compared", "energy / teacher's, IQM [95 % CI]",
              "RMS [deg] median, student / teacher"]
    return ["", "## Distilled agents against their teachers", "",
            "What a network of the student's size represents of its teacher (`vts-rl distill`: behaviour cloning "
            "+ DAgger, no RL), on the same episodes. Energy ratios only on the cases the teacher passes and "
            "every training seed of the student passes (`cases compared`); IQM over training seeds x cases "
            "with rliable's stratified-bootstrap interval.", "", table(header, body)]
