"""Write a benchmark report: report.md (tables), episodes.csv.gz/json.gz, summary.json and PNG plots."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

from .. import analysis
from ..atomic import atomic_folder, replaceable_folder, write_gzip_text, write_text
from ..errors import UserError
from ..mpc.episodes import SOLVER_KEYS
from ..suite_spec import Suite
from ..typing_aliases import PathLike, Row
from .cases_report import md_cases, md_friction, md_plants, md_split, md_spread, md_training_plants
from .distill_report import distilled_checks, md_distilled
from .gate import PROTOCOL_VERSION
from .ladders import PERTURBATIONS, ladder_summary, ladder_wins
from .markdown import fmt, table
from .metrics import EPISODE_METRICS, METRIC_NAMES, mean_ci
from .mpc_report import md_mpc
from .optimal_report import front_records, md_fronts, optimal_checks
from .plots import front_plot, ladder_plots, suite_plots
from .results_file import LEADERBOARD_COLUMNS, leaderboard_rows, verdict_lines, write_results
from .run import column
from .targets import evaluate_targets, score_pairs, target_lines
from .verdicts import SPLITS, case_table, paired_scores
from .verdicts import verdicts as compute_verdicts

if TYPE_CHECKING:
    from ..benchmark.run import SuiteResult
    from ..methods import Method


REPORT_FILE = "report.md"
EPISODES_JSON, EPISODES_CSV = "episodes.json.gz", "episodes.csv.gz"


def read_episodes(folder: PathLike) -> list[Row]:
    """The episode rows of a report folder (its episodes.json.gz)."""
    import gzip

    with gzip.open(Path(folder) / EPISODES_JSON, "rt", encoding="utf-8") as fh:
        return json.load(fh)
ROW_KEYS = ("method", "kind", "env_id", "scenario", "reference", "frequency_hz", "seed", "training_seed", "steps")
EXTRA_KEYS = ("energy_x_optimal", "optimum_position", "reference_rms_deg", "gate_deg", "passed", *SOLVER_KEYS)
ENERGY_METRICS = ("motion_energy_j", "setting_energy_j", "stiffness_work_j", "total_energy_j", "mean_power_w")


def summarize(rows: Sequence[Row], methods: Sequence[Method], scenarios: Sequence[str]) -> dict[tuple[str, str], Any]:
    """Mean and 95 % CI of every metric per (method, scenario)."""
    summary = {}
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["method"], r["scenario"]), []).append(r)
    for m in methods:
        for sc in scenarios:
            sel = groups.get((m.name, sc), [])
            if sel:
                alive = [r for r in sel if not r["terminated"]]  # a terminated episode has no energy (protocol v3)
                summary[(m.name, sc)] = {k: (mean_ci(column(alive if k in ENERGY_METRICS else sel, k))
                                             if alive or k not in ENERGY_METRICS else (float("nan"),) * 3)
                                         for k in METRIC_NAMES}
    return summary


def check_report_folder(out_dir: PathLike) -> None:
    """A report may replace `out_dir` only if it is absent, empty or a previous report."""
    if not replaceable_folder(out_dir, REPORT_FILE):
        raise UserError(f"--out {out_dir}: exists and is not a report folder (no {REPORT_FILE}, or it holds "
                        "subfolders); give a new or empty folder")


def write_report(out_dir: PathLike, suite: Suite, result: SuiteResult, command: str | None = None) -> Path:
    """Write the episodes (CSV, JSON), the summary, results.json, leaderboard.md, the plots and report.md
    into out_dir, atomically: into a temporary folder that then replaces out_dir.

    :param out_dir: the report folder (absent, empty or a previous report)
    :param suite: the suite that was run
    :param result: what `run_suite` returned
    :param command: the command line shown in the report
    :returns: the path of report.md
    """
    out_dir = Path(out_dir)
    check_report_folder(out_dir)
    with atomic_folder(out_dir) as tmp:
        _write_report(tmp, suite, result, command)
    return out_dir / REPORT_FILE


def _write_report(out, suite, result, command) -> None:
    rows, methods = result.rows, result.methods
    scenarios = list(suite.scenarios)
    summary = summarize(rows, methods, scenarios)
    _write_data(out, rows, summary, result)
    verdicts = compute_verdicts(rows, methods, suite, result.optimum_points)
    groups = {v["group"]: v["members"] for v in verdicts if v["kind"] == "agent"}  # the verdicts' seed groups
    lsum = ladder_summary(result.ladders) if result.ladders else {}
    paired = paired_scores(rows, methods, suite, result.optimum_points, groups, score_pairs(suite, groups))
    targets = evaluate_targets(suite, rows, methods, groups, lsum, paired)
    cases = case_table(rows, methods)
    distilled = distilled_checks(rows, methods, groups, scenarios)
    write_results(out, suite, rows, methods, verdicts, targets, cases, distilled)
    plots = suite_plots(out, rows, result.traces, methods, summary)
    front_scenario, front_seed = (cases[0] for cases in suite.optimal_cases())  # the first case it solves
    # the table and plot show that case's fronts (with `front_episodes: all` the verdicts use every one)
    shown = [f for f in result.fronts if f["scenario"] == front_scenario and f["seed"] == front_seed]
    if shown:
        plots.append(front_plot(out, rows, methods, front_records(shown, result.optimal, front_scenario,
                                                                  front_seed), front_scenario, front_seed))
    md = _md_head(suite, result, command, verdicts) + target_lines(targets)
    md += md_cases(cases, methods, suite) + md_friction(cases, methods, suite, lsum) + md_spread(rows, methods)
    md += md_plants(suite)
    for sc in scenarios:
        md += _md_scenario(sc, methods, summary)
    md += _md_per_reference(rows, methods, scenarios[0])
    md += _md_nonfinite(rows)
    md += md_mpc(rows, methods, suite) + md_distilled(distilled)
    if result.ladders:
        write_text(out / "ladders.json", json.dumps(result.ladders, indent=1) + "\n")
        plots += ladder_plots(out, lsum, methods)
        labels = [suite.references[j].label for j in suite.ladders.references]
        md += _md_ladders(lsum, methods, suite.ladders, labels)
    md += md_fronts(shown, result.optimal, front_scenario, front_seed)
    checks = optimal_checks(result.optimal + result.fronts)
    if checks:
        md += ["", "## Optimal-control checks", ""] + [f"- {line}" for line in checks]
    md += _md_paper_points() + ["", "## Plots", ""] + [f"![{p.stem}]({p.name})" for p in plots]
    md += ["", "Files: `episodes.csv.gz`, `episodes.json.gz` (one row per episode, with its gate and whether it "
           "passed; gzip: `read_episodes`), "
           "`summary.json` (means and intervals), `results.json` (protocol, cases, verdicts), `leaderboard.md`"
           + (", `optimal.json` (the optimal method's solves: status, starts, times, replay agreement)."
              if result.optimal else ".")]
    write_text(out / REPORT_FILE, "\n".join(md) + "\n")


def _score_line(suite: Suite) -> str:
    """What the normalized score and x optimal are measured against, for this suite's optimum."""
    line = ("Normalized energy score: (E_stiff - E) / (E_stiff - E*), the stiff actuator 0 and the optimal-control "
            "optimum 1, per case over the episodes the optimum was solved for")
    opt = suite.optimal
    if opt is None:
        return line + " (this suite names no optimum: no score). x opponent: over the cases where both pass."
    scenarios, seeds = suite.optimal_cases()
    refs = len(suite.optimal_references())
    line += (f" ({refs} of {len(suite.references)} references; scenarios {', '.join(scenarios)}; seeds "
             f"{', '.join(map(str, seeds))}), E* the least energy at the method's own RMS error on that episode, "
             "through its replayed solves (log-log between them, the loosest one's energy beyond), never a "
             "looser optimum: a method that tracks better than every solved bound gets no score there")
    if opt.front_rms_deg:
        line += (f". The solves: the episode's own at the {opt.tolerance} law's error and a front at "
                 f"{', '.join(f'{b:g}' for b in opt.front_rms_deg)} deg"
                 + (" on every solved episode" if opt.front_episodes == "all" else
                    f" on the first solved scenario and seed ({scenarios[0]}, seed {seeds[0]})"))
    else:
        line += (f". The only solve per episode is at the {opt.tolerance} law's error (no front), so the score is "
                 "an upper bound of the score at a method's own error")
    return line + ". x opponent: over the cases where both pass. x optimal: E / E*, same cases as the score."


def _episode_count_line(suite, rows, methods) -> str:
    """"N episodes: M methods x ...", the optimal method's episodes counted apart where it solves a subset."""
    n_sc, n_ref, n_seed = len(suite.scenarios), len(suite.references), len(suite.seeds)
    opt = [m for m in methods if m.kind == "optimal"]
    n_opt = len([r for r in rows if r["kind"] == "optimal"])
    size = f"{n_sc} scenarios x {n_ref} references x {n_seed} seeds ({suite.episode_steps} steps each)"
    if opt and n_opt != n_sc * n_ref * n_seed:
        scenarios, seeds = suite.optimal_cases()
        return (f"{len(rows)} episodes: {len(methods) - 1} methods x {size}, and the optimal method's "
                f"{n_opt} (scenarios {', '.join(scenarios)}; seeds {', '.join(map(str, seeds))}).")
    return f"{len(rows)} episodes: {len(methods)} methods x {size}."


def _write_data(out, rows, summary, result) -> None:
    """episodes.csv.gz, episodes.json.gz (gzip: ten evaluation seeds make tens of MB of rows), summary.json
    and (with the optimal method) optimal.json."""
    buf = io.StringIO()
    extra = [k for k in EXTRA_KEYS if any(k in r for r in rows)]
    writer = csv.DictWriter(buf, fieldnames=list(ROW_KEYS) + list(METRIC_NAMES) + extra, lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: ("" if r.get(k) is None else r[k]) for k in writer.fieldnames})
    write_gzip_text(out / EPISODES_CSV, buf.getvalue())
    write_gzip_text(out / EPISODES_JSON, json.dumps(rows, indent=1) + "\n")
    write_text(out / "summary.json", json.dumps(
        [{"method": m, "scenario": s, **{k: {"mean": v[0], "ci95": [v[1], v[2]]} for k, v in d.items()}}
         for (m, s), d in summary.items()], indent=1) + "\n")
    if result.optimal:
        write_text(out / "optimal.json", json.dumps({"episodes": result.optimal, "fronts": result.fronts},
                                                    indent=1) + "\n")


def _md_head(suite, result, command, verdicts) -> list:
    """Title, command, the verdicts and leaderboard of protocol v3, the size, the methods, the split."""
    rows, methods = result.rows, result.methods
    md = [f"# vts_rl benchmark report (suite v{suite.version}, protocol v{PROTOCOL_VERSION})", ""]
    if command:
        md += [f"Produced by: `{command}`", ""]
    g = suite.gate
    md += ["## Verdicts", "",
           f"Protocol v{PROTOCOL_VERSION} (`vts_rl/benchmark/gate.py`, `verdicts.py`): a method passes a case "
           "(scenario x reference) when none of its episodes terminated and its RMS error (the mean over the "
           f"evaluation episodes) is within min({g.relative:g} x the reference's own RMS, {g.max_deg:g} deg); the "
           "opponent is the least-energy "
           f"model-based method that passes; a win needs the agent to pass and spend less than "
           f"{1 - g.tie_energy:g}x the opponent's energy at an RMS error at most {g.tie_rms_deg:g} deg above it "
           f"(within {100 * g.tie_energy:g} %: a tie). Intervals: 95 %, bootstrap over training seeds and the "
           f"{len(suite.seeds)} evaluation seeds.", ""]
    md += [f"- {line}" for line in verdict_lines(verdicts)]
    results = {"verdicts": verdicts}
    for split in SPLITS:
        body = leaderboard_rows(results, split)
        if body:
            md += ["", f"### Leaderboard, split `{split}`", "", table(LEADERBOARD_COLUMNS, body)]
    md += ["", _score_line(suite)]
    md += ["", _episode_count_line(suite, rows, methods), "", "## Methods", ""]
    if suite.training_family is None:
        md.append(table(["method", "kind", "env", "what it is"],
                         [[m.name, m.kind, m.env_id, m.description] for m in methods]))
        return md
    held = {True: "yes", False: "NO: trained outside training_family", None: "unknown (no config)"}
    md.append(table(["method", "kind", "env", "what it is", "held out from the OOD references"],
                     [[m.name, m.kind, m.env_id, m.description, held[m.held_out] if m.kind == "agent" else "-"]
                      for m in methods]))
    return md + md_split(suite) + md_training_plants(suite, methods)


def _md_ladders(lsum, methods, lad, labels) -> list:
    """The robustness score per method and perturbation, then per ladder the mean RMS error per level."""
    perts = [p for p in PERTURBATIONS if p in lad.perturbations]
    names = [m.name for m in methods if any((m.name, p) in lsum for p in perts)]
    md = ["", "## Robustness ladders", "",
          f"Each perturbation alone on the nominal plant, at each level: references "
          f"{', '.join(labels)}, evaluation seeds as the suite's; score = fraction of levels at which every episode "
          "passes the tracking gate (`ladders.json`).", "",
          table(["method"] + [f"{p} score" for p in perts],
                 [[n] + [f"{lsum[(n, p)]['score']:.2f}" if (n, p) in lsum else "-" for p in perts] for n in names])]
    for p in perts:
        levels = lsum[(names[0], p)]["levels"]
        body = []
        for n in names:
            d = lsum.get((n, p))
            if d:
                body.append([n] + [fmt(r) + (f" ({t})" if t else "") for r, t in zip(d["rms"], d["terminations"])])
        md += ["", f"### {PERTURBATIONS[p]}: mean RMS error [deg] (terminated episodes)", "",
               table(["method"] + [f"{v:g}" for v in levels], body)]
    return md + _md_ladder_wins(lsum, methods, perts)


def _md_ladder_wins(lsum, methods, perts) -> list:
    """Per agent and ladder: the levels at which it beats every model-based method (`ladders.ladder_wins`)."""
    wins = ladder_wins(lsum, methods)
    agents = [m.name for m in methods if m.kind == "agent" and any((m.name, p) in wins for p in perts)]
    if not agents:
        return []
    baselines = ", ".join(m.name for m in methods if m.kind == "baseline")

    def cell(name, p):
        if (name, p) not in wins:
            return "-"
        won, n = wins[(name, p)], len(lsum[(name, p)]["levels"])
        return f"{len(won)}/{n}" + (f" ({', '.join(f'{v:g}' for v in won)})" if won else "")

    return ["", "### Levels at which an agent beats every model-based method", "",
            f"The agent passes the gate at that level and each of {baselines} fails it or spends more mean energy at "
            "no better mean RMS error (won levels in brackets).", "",
            table(["agent"] + list(perts), [[n] + [cell(n, p) for p in perts] for n in agents])]


def _md_nonfinite(rows) -> list:
    """Episodes in which a control was NaN/inf (applied as 0), by name, or a line saying there were none."""
    bad = [r for r in rows if r.get("nonfinite_controls")]
    md = ["", "## Non-finite controls", ""]
    if not bad:
        return md + ["None: every torque and stiffness command of every episode was finite."]
    return md + [f"- {r['method']}, {r['scenario']}, {r['reference']}, seed {r['seed']}: "
                 f"{r['nonfinite_controls']} of {r['steps']} steps (0 applied instead)" for r in bad]


def _md_scenario(sc, methods, summary) -> list:
    """The table of one scenario: every metric's mean (intervals for RMS error and energy)."""
    body = []
    for m in methods:
        d = summary.get((m.name, sc))
        if d is None:
            continue
        cells = [m.name]
        for k in METRIC_NAMES:
            mean, lo, hi = d[k]
            cells.append(f"{fmt(mean)} [{fmt(lo)}, {fmt(hi)}]" if k in ("rms_error_deg", "total_energy_j")
                         else fmt(mean))
        body.append(cells)
    header = ["method"] + [label for _, label in EPISODE_METRICS]
    return ["", f"## Scenario `{sc}`", "", "Means over the scenario's episodes with 95 % bootstrap intervals; energies "
            "over the episodes that did not terminate.", "", table(header, body)]


def _md_per_reference(rows, methods, scenario) -> list:
    """RMS error / energy / mean stiffness per method and reference, first scenario."""
    md = ["", f"## Per reference (scenario `{scenario}`, mean over seeds): RMS error [deg] / total energy [J] "
          "/ mean stiffness [Nm/rad]", ""]
    refs = list(dict.fromkeys(r["reference"] for r in rows))
    groups: dict = {}
    for r in rows:
        if r["scenario"] == scenario:
            groups.setdefault((r["method"], r["reference"]), []).append(r)
    body = []
    for m in methods:
        cells = [m.name]
        for ref in refs:
            sel = groups.get((m.name, ref), [])
            cells.append(f"{fmt(column(sel, 'rms_error_deg').mean())} / {fmt(column(sel, 'total_energy_j').mean())}"
                         f" / {fmt(column(sel, 'mean_stiffness_nm_per_rad').mean())}" if sel else "-")
        body.append(cells)
    md.append(table(["method"] + refs, body))
    return md


def _md_paper_points() -> list:
    """The paper's reference values beside the ones this package computes."""
    k_a = float(analysis.antiresonance_stiffness(2.0))
    k_02 = float(analysis.second_mode_stiffness(2.0))
    p_stiff = float(analysis.motion_power(2.0, 0.0, "stiff"))
    return ["", "## Paper reference points", "",
            f"- ideal stiff actuator, 10 deg at 2 Hz: {p_stiff:.2f} W (inverse dynamics, `analysis.motion_power`)",
            f"- antiresonance stiffness k_a(2 Hz) = {k_a:.3f} Nm/rad (paper: {analysis.PAPER_K_A_2HZ_NM_PER_RAD:.2f}), "
            f"second-mode stiffness k_02(2 Hz) = {k_02:.3f} Nm/rad (paper: {analysis.PAPER_K_02_2HZ_NM_PER_RAD:.2f})"]
