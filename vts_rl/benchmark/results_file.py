"""The fixed-schema results file (results.json), leaderboard.md and the report's verdict sentences.

Every sentence and table row here is generated from the verdicts (`verdicts.verdicts`); none is typed by
hand. `leaderboard_md` reads the results file alone, so a leaderboard can be rebuilt from it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

from ..typing_aliases import Row
from .cases import case_means, case_passes
from .gate import PROTOCOL_VERSION
from .markdown import table
from .verdicts import SPLITS, case_table

if TYPE_CHECKING:
    from ..methods import Method
    from ..suite_spec import Suite

RESULTS_SCHEMA = "vts_rl.results/3"


def interval_text(v: Sequence[float], digits: str = ".3g") -> str:
    return f"{v[0]:{digits}} [{v[1]:{digits}}, {v[2]:{digits}}]"


def count_text(v: Sequence[float]) -> str:
    return f"{v[0]:.1f} [{v[1]:.1f}, {v[2]:.1f}]"


def verdict_lines(vs: Sequence[dict[str, Any]]) -> list[str]:
    """The report's generated sentences, one per agent group (model-based rows are in the leaderboard)."""
    lines = []
    for v in vs:
        if v["kind"] != "agent":
            continue
        parts = []
        for split in SPLITS:
            d = v.get(split)
            if not d or not d["cases"]:
                continue
            score = (f"; normalized energy score {interval_text(d['iqm_normalized_score'])} over "
                     f"{d['score_cases']} cases" if d.get("score_cases") else "")
            parts.append(f"{split} ({d['cases']} cases): passes the gate in {count_text(d['passed'])}, wins "
                         f"{count_text(d['won'])}, ties {count_text(d['tied'])}, loses {count_text(d['lost'])}, "
                         f"tracks where no model-based method does in {count_text(d['alone'])}" + score)
        lines.append(f"**{v['group']}** ({v['seeds']} training seed{'s' if v['seeds'] > 1 else ''}): "
                     + "; ".join(parts) + f". Wins (most seeds): {_by_reference(v['won_cases'])}.")
    return lines


def _by_reference(cases) -> str:
    """'sine 4 Hz [nominal, noise]; gait knee 1 Hz [friction]' (or 'none')."""
    refs: dict = {}
    for c in cases:
        refs.setdefault(c["reference"], []).append(c["scenario"])
    return "; ".join(f"{ref} [{', '.join(scs)}]" for ref, scs in refs.items()) or "none"


def results_json(suite: Suite, rows: Sequence[Row], methods: Sequence[Method],
                 vs: Sequence[dict[str, Any]], cases: Sequence[dict[str, Any]] | None = None) -> dict[str, Any]:
    """The fixed-schema results file: protocol, suite identity, methods, per-case means, verdicts.

    :param cases: the run's `case_table`, where the caller has it (computed here otherwise)"""
    from .provenance import episodes_key

    passes = {m.name: case_passes(rows, m.name) for m in methods}
    return {"schema": RESULTS_SCHEMA, "protocol": PROTOCOL_VERSION, "episodes_key": episodes_key(suite),
            "suite": {"version": suite.version, "protocol": suite.protocol, "gate": suite.gate.as_dict(),
                      "references": suite.reference_specs(), "splits": {r.label: r.split for r in suite.references},
                      "scenarios": list(suite.scenarios), "seeds": list(suite.seeds),
                      "episode_steps": suite.episode_steps, "training_family": suite.training_family},
            "methods": [{"name": m.name, "kind": m.kind, "env_id": m.env_id, "description": m.description,
                         "training_seed": m.training_seed, "held_out": m.held_out,
                         **({"category": m.category, "teacher": m.teacher} if m.category else {})} for m in methods],
            "cases": [{"method": m.name, "scenario": c[0], "reference": c[1], "total_energy_j": e,
                       "rms_error_deg": rms, "terminated": t, "passed": passes[m.name][c]}
                      for m in methods for c, (e, rms, t) in sorted(case_means(rows, m.name).items())],
            "case_table": list(cases) if cases is not None else case_table(rows, methods),
            "verdicts": vs}


LEADERBOARD_COLUMNS = ["method", "kind", "seeds", "cases passed [CI]", "won [CI]", "tied", "lost [CI]",
                       "tracks alone", "normalized energy score [CI]", "RMS error deg [CI]", "x opponent [CI]",
                       "x optimal [CI]"]


def kind_text(verdict: dict) -> str:
    """A verdict group's kind with how it learned: "agent (imitation, mpc_h0.25 (...))", "baseline"."""
    kind = verdict["kind"]
    if verdict.get("category"):  # reports written before agents carried their lineage show the bare kind
        kind += f" ({verdict['category']}{', ' + verdict['teacher'] if verdict.get('teacher') else ''})"
    return kind


def leaderboard_rows(results: dict, split: str = "all") -> list[list[str]]:
    """One row per method group of a results file, on one split (model-based methods included)."""
    body = []
    for v in results["verdicts"]:
        d = v.get(split)
        if not d or not d["cases"]:
            continue
        agent = v["kind"] == "agent"
        n = d["cases"]
        body.append([v["group"], kind_text(v), str(v["seeds"]), f"{count_text(d['passed'])} / {n}",
                     count_text(d["won"]) if agent else "-", f"{d['tied'][0]:.1f}" if agent else "-",
                     count_text(d["lost"]) if agent else "-", f"{d['alone'][0]:.1f}",
                     (interval_text(d["iqm_normalized_score"], ".2f") + f" ({d['score_cases']} cases)"
                      if d.get("score_cases") else "-") + _better_than_optimum(d),
                     interval_text(d["iqm_rms_error_deg"]),
                     interval_text(d["iqm_energy_x_opponent"]) + f" ({d['x_opponent_cases']} cases)"
                     if agent and d["x_opponent_cases"] else "-",
                     interval_text(d["iqm_x_optimal"]) + f" ({d['x_optimal_cases']} cases)"
                     if d.get("x_optimal_cases") else "-"])
    return body


def _better_than_optimum(d: dict) -> str:
    """'; 2 cases track better than every solved bound' where a method has such cases (no score there)."""
    n = len(d.get("tracks_better_than_optimum", []))
    return f"; {n} case{'s' if n > 1 else ''} better than every solved optimum" if n else ""


def leaderboard_md(results: dict, results_name: str = "results.json") -> str:
    """leaderboard.md from a results file: per split, one row per method group (baselines included)."""
    s = results["suite"]
    g = s.get("gate", {})
    head = [f"# vts_rl leaderboard (protocol v{results.get('protocol', '?')})", "",
            f"Generated from `{results_name}` (schema `{results['schema']}`): {len(s['references'])} references x "
            f"{len(s['scenarios'])} scenarios ({', '.join(s['scenarios'])}), evaluation seeds {s['seeds']}. "
            "A case is a (scenario, reference) pair. A method passes a case when none of its episodes terminated "
            f"and its mean RMS error is within the gate, min({g.get('relative', 0.1):g} x the reference's own RMS, "
            f"{g.get('max_deg', 1.0):g} deg). The opponent is the least-energy model-based method that passes; a "
            f"win needs the agent to pass and spend less than {1 - g.get('tie_energy', 0.01):g}x the opponent's "
            f"energy at an RMS error at most {g.get('tie_rms_deg', 0.01):g} deg above it; 'tracks alone': passes "
            "where no model-based method does. Normalized energy score: stiff actuator 0, optimal-control optimum "
            "1, where the optimum was solved and tracks no better than the method. IQM over (training seeds x "
            "cases); 95 % intervals from a bootstrap over training seeds and evaluation seeds.", ""]
    md = head
    for split in SPLITS:
        body = leaderboard_rows(results, split)
        if not body:
            continue
        md += [f"## Split `{split}`", "", table(LEADERBOARD_COLUMNS, body), ""]
    return "\n".join(md)


def write_results(out: Path, suite: Suite, rows: Sequence[Row], methods: Sequence[Method],
                  vs: Sequence[dict[str, Any]], targets: Sequence[dict[str, Any]] = (),
                  cases: Sequence[dict[str, Any]] | None = None, distilled: Sequence[dict[str, Any]] = ()) -> None:
    """results.json and leaderboard.md into `out` (a report folder being built) from the `verdicts`.
    With the suite's measured `targets` (`targets.evaluate_targets`) the file has a "targets" key too, with
    distilled agents' checks against their teachers (`distill_report.distilled_checks`) a "distilled" key."""
    from ..atomic import write_text

    data = results_json(suite, rows, methods, vs, cases)
    if targets:
        data["targets"] = list(targets)
    if distilled:
        data["distilled"] = list(distilled)
    write_text(out / "results.json", json.dumps(data, indent=1) + "\n")
    write_text(out / "leaderboard.md", leaderboard_md(data))
