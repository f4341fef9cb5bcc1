"""Write a benchmark report: report.md (tables), episodes.csv/json, summary.json and PNG plots."""

from __future__ import annotations

import csv
import io
import json
import math
import re
from pathlib import Path

import numpy as np

from .. import analysis
from ..atomic import save_figure, write_text
from ..plotting import pyplot
from .metrics import EPISODE_METRICS, METRIC_NAMES, iqm_stratified_ci, mean_ci
from .run import by, column

ROW_KEYS = ("method", "kind", "env_id", "scenario", "reference", "frequency_hz", "seed", "training_seed", "steps")
EXTRA_KEYS = ("energy_x_optimal",)  # total energy over the optimal method's on the same episode


def _fmt(x, digits=3):
    if x is None:
        return "-"
    if abs(x) >= 100:
        return f"{x:.0f}"
    if abs(x) >= 10:
        return f"{x:.1f}"
    return f"{x:.{digits}f}"


def summarize(rows, methods, scenarios):
    """Mean and 95 % CI of every metric per (method, scenario)."""
    summary = {}
    for m in methods:
        for sc in scenarios:
            sel = by(rows, method=m.name, scenario=sc)
            if sel:
                summary[(m.name, sc)] = {k: mean_ci(column(sel, k)) for k in METRIC_NAMES}
    return summary


def seed_groups(methods):
    """Agents trained with several seeds: folder names ending in seed_N / _seedN grouped by the rest."""
    groups = {}
    for m in methods:
        if m.kind != "agent" or m.agent_path is None:
            continue
        p = Path(m.agent_path)
        key = p.parent.name if re.fullmatch(r"seed_?\d+", p.name) else re.sub(r"_seed_?\d+$", "", p.name)
        groups.setdefault(key, []).append(m.name)
    return {k: v for k, v in groups.items() if len(v) >= 3}


def honest_answer(rows, methods, scenarios, summary):
    """Sentences comparing each agent with the strongest model-based baseline, computed from the rows.

    Per scenario the competitor is the model-based baseline (every method of kind "baseline": the
    laws, the stiffest spring, the oracle) with the least mean energy, whichever it is.
    """
    agents = [m for m in methods if m.kind == "agent"]
    baselines = [m.name for m in methods if m.kind == "baseline"]
    if not agents:
        return ["No trained agents were evaluated: this report compares the baselines only."]
    if not baselines:
        return ["No model-based baseline was evaluated, so agents are not compared with one."]
    lines = []
    for a in agents:
        parts = []
        wins_track = wins_energy = 0
        for sc in scenarios:
            if (a.name, sc) not in summary:
                continue
            best = min(baselines, key=lambda name: summary[(name, sc)]["total_energy_j"][0])
            ae, be = summary[(a.name, sc)]["total_energy_j"][0], summary[(best, sc)]["total_energy_j"][0]
            at, bt = summary[(a.name, sc)]["rms_error_deg"][0], summary[(best, sc)]["rms_error_deg"][0]
            wins_track += at < bt
            wins_energy += ae < be
            parts.append(f"{sc} (vs {best}): RMS error {_fmt(at)} vs {_fmt(bt)} deg, energy {_fmt(ae)} vs {_fmt(be)} J "
                         f"({'+' if ae >= be else ''}{100 * (ae - be) / max(be, 1e-12):.0f} %)")
        n = len(parts)
        lines.append(f"**{a.name}** ({a.description}) against the model-based baseline with the least energy "
                     f"in each scenario (of {' / '.join(baselines)}): better tracking in {wins_track} of {n} "
                     f"scenarios, lower energy in {wins_energy} of {n}. " + "; ".join(parts) + ".")
    return lines


def _table(header, body):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in body]
    return "\n".join(out)


def geometric_mean(values) -> float:
    x = np.asarray(values, dtype=float)
    return float(np.exp(np.mean(np.log(x))))


def energy_multiples(rows, methods, scenarios):
    """{(method, scenario): (geometric mean, min, max, n)} of energy_x_optimal over the episodes."""
    out = {}
    for m in methods:
        for sc in scenarios:
            x = [r["energy_x_optimal"] for r in by(rows, method=m.name, scenario=sc)
                 if r.get("energy_x_optimal") is not None]
            if x:
                out[(m.name, sc)] = (geometric_mean(x), float(min(x)), float(max(x)), len(x))
    return out


def distance_to_optimum(methods, scenarios, multiples):
    """Sentences: how far the best law and the best agent are from the optimum, per scenario."""
    if not multiples:
        return []
    lines = []
    for sc in scenarios:
        parts = []
        for label, group in (("best model-based baseline", [m.name for m in methods if m.kind == "baseline"]),
                             ("best agent", [m.name for m in methods if m.kind == "agent"])):
            group = [name for name in group if (name, sc) in multiples]
            if not group:
                continue
            best = min(group, key=lambda name: multiples[(name, sc)][0])
            g, lo, hi, n = multiples[(best, sc)]
            parts.append(f"{label} {best} {_fmt(g)}x optimal ({n} episodes, {_fmt(lo)}x-{_fmt(hi)}x)")
        if parts:
            lines.append(f"`{sc}`: " + "; ".join(parts) + " (geometric mean of the per-episode energy "
                         "over the optimum's)")
    return lines


def optimal_checks(records):
    """Lines on the optimal method's own solves: convergence, replay agreement, solve times."""
    if not records:
        return []
    conv = [r for r in records if r["converged"]]
    rel = [abs(r["replay_energy_j"] - r["optimizer_energy_j"]) / max(r["optimizer_energy_j"], 1e-12) for r in records]
    times = [r["solve_time_s"] for r in records]
    lines = [f"{len(conv)} of {len(records)} solves converged (IPOPT `Solve_Succeeded` or acceptable level from "
             "at least one start); the rest are listed below and their rows are the last iterate's replay.",
             f"Replayed open loop in the env, energy agrees with the optimizer's within {100 * max(rel):.2g} % "
             f"(largest relative difference), RMS error at most {_fmt(max(r['replay_rms_error_deg'] for r in records))}"
             f" deg; {sum(r['replay_terminated'] for r in records)} replays terminated early.",
             f"Solve time per case (all starts): median {np.median(times):.0f} s, max {max(times):.0f} s."]
    for r in records:
        if not r["converged"]:
            lines.append(f"not converged: {r['purpose']} {r['scenario']} / {r['reference']} / seed {r['seed']}: "
                         f"{r['solver_status']}")
    return lines


def write_report(out_dir, suite, result, command=None, suite_path=None):
    """Write the episodes (CSV, JSON), the summary, the plots and report.md into out_dir."""
    rows, methods = result.rows, result.methods
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scenarios = suite["scenarios"]
    summary = summarize(rows, methods, scenarios)
    multiples = energy_multiples(rows, methods, scenarios)
    _write_data(out, rows, summary, result)
    plots = _plots(out, rows, result.traces, methods, summary)
    if result.fronts:
        plots.append(_front_plot(out, rows, methods, result.fronts, scenarios[0], suite["seeds"][0]))
    md = _md_head(suite, result, command, summary, multiples)
    for sc in scenarios:
        md += _md_scenario(sc, methods, summary, multiples)
    md += _md_per_reference(rows, methods, scenarios[0], multiples)
    md += _md_seed_groups(rows, methods)
    md += _md_fronts(result.fronts, scenarios[0], suite["seeds"][0])
    checks = optimal_checks(result.optimal + result.fronts)
    if checks:
        md += ["", "## Optimal-control checks", ""] + [f"- {line}" for line in checks]
    md += _md_paper_points() + ["", "## Plots", ""] + [f"![{p.stem}]({p.name})" for p in plots]
    md += ["", "Files: `episodes.csv`, `episodes.json` (one row per episode), `summary.json` (means and intervals)"
           + (", `optimal.json` (the optimal method's solves: status, starts, times, replay agreement)."
              if result.optimal else ".")]
    write_text(out / "report.md", "\n".join(md) + "\n")
    return out / "report.md"


def _write_data(out, rows, summary, result) -> None:
    """episodes.csv, episodes.json, summary.json and (with the optimal method) optimal.json."""
    buf = io.StringIO()
    extra = [k for k in EXTRA_KEYS if any(k in r for r in rows)]
    writer = csv.DictWriter(buf, fieldnames=list(ROW_KEYS) + list(METRIC_NAMES) + extra, lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: ("" if r.get(k) is None else r[k]) for k in writer.fieldnames})
    write_text(out / "episodes.csv", buf.getvalue())
    write_text(out / "episodes.json", json.dumps(rows, indent=1) + "\n")
    write_text(out / "summary.json", json.dumps(
        [{"method": m, "scenario": s, **{k: {"mean": v[0], "ci95": [v[1], v[2]]} for k, v in d.items()}}
         for (m, s), d in summary.items()], indent=1) + "\n")
    if result.optimal:
        write_text(out / "optimal.json", json.dumps({"episodes": result.optimal, "fronts": result.fronts},
                                                    indent=1) + "\n")


def _md_head(suite, result, command, summary, multiples) -> list:
    """Title, command, the honest answer, the distance to the optimum, the size and the methods."""
    rows, methods, scenarios = result.rows, result.methods, suite["scenarios"]
    md = [f"# vts_rl benchmark report (suite v{suite['version']})", ""]
    if command:
        md += [f"Produced by: `{command}`", ""]
    md += ["## The honest answer", ""] + [f"- {line}" for line in honest_answer(rows, methods, scenarios, summary)]
    distance = distance_to_optimum(methods, scenarios, multiples)
    if distance:
        md += ["", "How far from the least energy the hardware allows (the `optimal` method: trajectory "
               "optimization with the episode's true plant and start, at an RMS error no larger than the "
               f"{suite['optimal']['tolerance']} baseline's on the same episode):", ""]
        md += [f"- {line}" for line in distance]
    md += ["", f"{len(rows)} episodes: {len(methods)} methods x {len(scenarios)} scenarios x "
           f"{len(suite['references'])} references x {len(suite['seeds'])} seeds "
           f"({suite['episode_steps']} steps each). "
           "Means with 95 % bootstrap intervals over the episodes of a scenario.", "", "## Methods", ""]
    md.append(_table(["method", "kind", "env", "what it is"],
                     [[m.name, m.kind, m.env_id, m.description] for m in methods]))
    return md


def _md_scenario(sc, methods, summary, multiples) -> list:
    """The table of one scenario: every metric's mean (intervals for RMS error and energy)."""
    body = []
    for m in methods:
        d = summary.get((m.name, sc))
        if d is None:
            continue
        cells = [m.name]
        for k in METRIC_NAMES:
            mean, lo, hi = d[k]
            cells.append(f"{_fmt(mean)} [{_fmt(lo)}, {_fmt(hi)}]" if k in ("rms_error_deg", "total_energy_j")
                         else _fmt(mean))
        if multiples:
            g = multiples.get((m.name, sc))
            cells.append(f"{_fmt(g[0])} [{_fmt(g[1])}, {_fmt(g[2])}]" if g else "-")
        body.append(cells)
    header = ["method"] + [label for _, label in EPISODE_METRICS]
    return ["", f"## Scenario `{sc}`", "",
            _table(header + (["x optimal: geometric mean [min, max]"] if multiples else []), body)]


def _md_per_reference(rows, methods, scenario, multiples) -> list:
    """RMS error / energy / mean stiffness (/ x optimal) per method and reference, first scenario."""
    md = ["", f"## Per reference (scenario `{scenario}`, mean over seeds): RMS error [deg] / total energy [J] "
          "/ mean stiffness [Nm/rad]" + (" / x optimal (geometric mean)" if multiples else ""), ""]
    refs = list(dict.fromkeys(r["reference"] for r in rows))
    body = []
    for m in methods:
        cells = [m.name]
        for ref in refs:
            sel = by(rows, method=m.name, scenario=scenario, reference=ref)
            ratio = [r["energy_x_optimal"] for r in sel if r.get("energy_x_optimal") is not None]
            cells.append(f"{_fmt(column(sel, 'rms_error_deg').mean())} / {_fmt(column(sel, 'total_energy_j').mean())}"
                         f" / {_fmt(column(sel, 'mean_stiffness_nm_per_rad').mean())}"
                         + (f" / {_fmt(geometric_mean(ratio))}x" if ratio else "") if sel else "-")
        body.append(cells)
    md.append(_table(["method"] + refs, body))
    return md


def _md_seed_groups(rows, methods) -> list:
    """IQM with stratified bootstrap intervals over the training seeds of each agent group."""
    groups = seed_groups(methods)
    if not groups:
        return []
    body = []
    for name, members in groups.items():
        cases = sorted({(r["scenario"], r["reference"], r["seed"]) for r in rows if r["method"] in members})
        for key in ("rms_error_deg", "total_energy_j"):
            scores = [[by(rows, method=m, scenario=c[0], reference=c[1], seed=c[2])[0][key] for c in cases]
                      for m in members]
            v, lo, hi = iqm_stratified_ci(scores)
            body.append([name, len(members), key, f"{_fmt(v)} [{_fmt(lo)}, {_fmt(hi)}]"])
    return ["", "## Over training seeds (IQM, stratified bootstrap 95 %)", "",
            _table(["agent", "seeds", "metric", "IQM [95 % CI]"], body)]


def _md_fronts(fronts, scenario, seed) -> list:
    """The optimizer's least energy at each RMS-error bound, per reference."""
    if not fronts:
        return []
    md = ["", f"## The optimizer's energy-vs-error front (scenario `{scenario}`, seed {seed}, "
          "episode start): least energy [J] at each RMS-error bound, replayed in the env", ""]
    bounds = sorted({f["tolerance_rms_deg"] for f in fronts})
    body = []
    for ref in dict.fromkeys(f["reference"] for f in fronts):
        cells = [ref]
        for b in bounds:
            f = [x for x in fronts if x["reference"] == ref and x["tolerance_rms_deg"] == b][0]
            cells.append(f"{_fmt(f['replay_energy_j'])}" + ("" if f["converged"] else " (not converged)"))
        body.append(cells)
    md.append(_table(["reference"] + [f"RMS <= {b:g} deg" for b in bounds], body))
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


def _front_plot(out, rows, methods, fronts, scenario, seed):
    """Per reference: the optimizer's energy-vs-RMS-error front and every method's point on it."""
    plt = pyplot()
    refs = list(dict.fromkeys(f["reference"] for f in fronts))
    ncol = min(5, len(refs))
    nrow = int(math.ceil(len(refs) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.4 * ncol, 3.0 * nrow), squeeze=False)
    markers = "osD^v<>px*h"
    for ax, ref in zip(axes.ravel(), refs):
        pts = sorted((f["replay_rms_error_deg"], f["replay_energy_j"]) for f in fronts if f["reference"] == ref)
        ax.plot(*zip(*pts), "k-", lw=1.2, marker=".", label="optimal front")
        for i, m in enumerate(methods):
            sel = by(rows, method=m.name, scenario=scenario, reference=ref, seed=seed)
            if sel:
                ax.scatter(sel[0]["rms_error_deg"], sel[0]["total_energy_j"], marker=markers[i % len(markers)],
                           s=30, label=m.name, zorder=3)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(ref, fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.tick_params(labelsize=7)
    for ax in axes.ravel()[len(refs):]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("RMS error [deg]", fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel("total energy [J]", fontsize=8)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 6), fontsize=8)
    fig.suptitle(f"least energy at a bounded RMS error (optimizer, replayed) and each method; {scenario}, seed {seed}")
    fig.tight_layout(rect=(0, 0.07, 1, 0.96))
    path = out / "fronts.png"
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path


def _plots(out, rows, traces, methods, summary):
    plt = pyplot()
    paths = []
    scenario = rows[0]["scenario"]
    sines = sorted({r["frequency_hz"] for r in rows if r["frequency_hz"] is not None})
    if sines:
        for key, label, name in (("rms_error_deg", "RMS tracking error [deg]", "error_vs_frequency.png"),
                                 ("mean_power_w", "mean input power [W]", "energy_vs_frequency.png")):
            fig, ax = plt.subplots(figsize=(7.5, 5))
            for m in methods:
                ys = [column(by(rows, method=m.name, scenario=scenario, frequency_hz=f), key).mean() for f in sines]
                ax.plot(sines, ys, "o-", label=m.name)
            if key == "mean_power_w":
                f = np.linspace(min(sines), max(sines), 100)
                ax.plot(f, analysis.motion_power(f, 0.0, "stiff"), "k--", lw=1.5,
                        label="ideal stiff actuator (paper, inverse dynamics)")
                ax.set_yscale("log")
            ax.set_xlabel("reference frequency [Hz]")
            ax.set_ylabel(label)
            ax.set_title(f"{label} vs frequency, scenario {scenario}, 10 deg sines")
            ax.legend(fontsize=8)
            ax.grid(alpha=0.3)
            paths.append(out / name)
            save_figure(fig, paths[-1], dpi=100)
            plt.close(fig)
    # Pareto front: energy against tracking, one point per method and scenario
    fig, ax = plt.subplots(figsize=(7.5, 5))
    markers = "osD^v<>px*h"
    for i, m in enumerate(methods):
        pts = [(summary[(m.name, sc)]["rms_error_deg"][0], summary[(m.name, sc)]["total_energy_j"][0])
               for (name, sc) in summary if name == m.name]
        xs, ys = zip(*pts)
        ax.scatter(xs, ys, marker=markers[i % len(markers)], s=50, label=m.name)
    allpts = sorted((v["rms_error_deg"][0], v["total_energy_j"][0]) for v in summary.values())
    front, best = [], np.inf
    for x, y in allpts:
        if y < best:
            front.append((x, y))
            best = y
    ax.plot(*zip(*front), "k:", lw=1, label="Pareto front")
    ax.set_xlabel("RMS tracking error [deg]")
    ax.set_ylabel("total energy per episode [J]")
    ax.set_yscale("log")
    ax.set_title("energy against tracking (each point: one method in one scenario)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    paths.append(out / "pareto.png")
    save_figure(fig, paths[-1], dpi=100)
    plt.close(fig)
    if traces:
        fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
        for name, tr in traces.items():
            t = np.array(tr["time_s"])
            axes[0].plot(t, np.degrees(np.array(tr["reference_rad"]) - np.array(tr["link_angle_rad"])), lw=0.8,
                         label=name)
            axes[1].plot(t, tr["stiffness_nm_per_rad"], label=name)
            p = np.convolve(tr["power_w"], np.ones(50) / 50, mode="same")
            axes[2].semilogy(t, np.maximum(p, 1e-4), label=name)
        k_a, k_02 = float(analysis.antiresonance_stiffness(2.0)), float(analysis.second_mode_stiffness(2.0))
        axes[1].axhline(k_a, color="k", ls=":", label=f"k_a(2 Hz) = {k_a:.2f}")
        axes[1].axhline(k_02, color="k", ls="-.", label=f"k_02(2 Hz) = {k_02:.2f}")
        axes[2].axhline(analysis.motion_power(2.0, 0.0, "stiff"), color="k", ls="--", label="ideal stiff actuator")
        axes[0].set_ylabel("error q_d - q_o [deg]")
        axes[1].set_ylabel("stiffness [Nm/rad]")
        axes[2].set_ylabel("input power, 0.5 s mean [W]")
        axes[2].set_xlabel("time [s]")
        for ax in axes:
            ax.legend(fontsize=7, loc="upper right")
            ax.grid(alpha=0.3)
        fig.suptitle("example traces: nominal, 10 deg sine at 2 Hz, seed 0")
        fig.tight_layout()
        paths.append(out / "traces.png")
        save_figure(fig, paths[-1], dpi=100)
        plt.close(fig)
    return paths
