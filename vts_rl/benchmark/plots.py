"""The report's plots, one thing each: error and power over frequency, the energy-vs-error plane, example
traces, the robustness ladders and the optimizer's fronts.

Every plot draws method *groups* (an agent's training seeds are one group: `groups.seed_groups`; each
model-based method is its own), an agent group as the IQM over its seeds with a 95 % interval band
(`rliable_stats.iqm_interval`, rliable's stratified bootstrap). Model-based methods and agents are drawn on
separate axes, so no axes holds more than 8 series; the legend sits outside the data; one colour per
group in every plot (`group_colour`); energies on log axes; units on every axis.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from .. import analysis
from ..atomic import save_figure
from ..optimal.front import Front
from ..plotting import pyplot
from ..typing_aliases import Row
from .optimal_report import reported_point, reported_terminated

if TYPE_CHECKING:
    from ..benchmark.suite import Method


POWER_WINDOW_STEPS = 50  # the traces' power is a moving mean over 0.5 s at 100 Hz
MAX_SERIES = 8
# fixed colours for the shipped groups (the same in every report); other groups take the rest in order
_COLOURS = {"antiresonance": "#1f77b4", "second_mode": "#ff7f0e", "stiff": "#7f7f7f", "oracle": "#2ca02c",
            "dominant_sine": "#bcbd22", "optimal": "#000000", "ppo_vts": "#d62728", "ppo_stiffness": "#9467bd",
            "ppo_residual": "#8c564b", "ppo_robust": "#e377c2", "sac_stiffness": "#17becf",
            "td3_stiffness": "#393b79", "tqc_stiffness": "#ad494a"}
_SPARE = ("#637939", "#8c6d31", "#843c39", "#7b4173", "#5254a3", "#6b6ecf", "#b5cf6b", "#e7ba52")


def method_groups(methods: Sequence[Method]) -> list[tuple[str, str, list[str]]]:
    """(group name, kind, member method names): each model-based method alone, agents by training seeds."""
    from .groups import seed_groups

    out = [(m.name, m.kind, [m.name]) for m in methods if m.kind != "agent"]
    return out + [(name, "agent", members) for name, members in seed_groups(methods).items()]


def group_colour(name: str, groups: Sequence[tuple[str, str, list[str]]]) -> str:
    if name in _COLOURS:
        return _COLOURS[name]
    others = [g for g, _, _ in groups if g not in _COLOURS]
    return _SPARE[others.index(name) % len(_SPARE)] if name in others else "#333333"


def _iqm_band(values: Sequence[float]) -> tuple[float, float, float]:
    from .rliable_stats import iqm_interval

    x = np.asarray([v for v in values if np.isfinite(v)], dtype=float)
    if not len(x):
        return (math.nan,) * 3
    return iqm_interval(x[:, None]) if len(x) > 1 else (float(x[0]),) * 3


def _panels(plt, groups, width=12.0, height=4.6, sharey=True):
    """Two axes: model-based methods (left) and agent groups (right), with the groups each shows."""
    model = [g for g in groups if g[1] != "agent"]
    agents = [g for g in groups if g[1] == "agent"]
    sets = [s for s in (model, agents) if s]
    fig, axes = plt.subplots(1, len(sets), figsize=(width if len(sets) > 1 else width / 2, height), squeeze=False,
                             sharey=sharey)
    titles = ["model-based methods" if s is model else "agents (IQM over training seeds, 95 % band)" for s in sets]
    return fig, list(zip(axes[0], sets, titles))


def _log(ax, x: bool = False) -> None:
    """Log energy / error axes, labelled at the decades only (minor labels overlap on short ranges)."""
    from matplotlib.ticker import NullFormatter

    ax.set_yscale("log")
    ax.yaxis.set_minor_formatter(NullFormatter())
    if x:
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())


def _legend_below(ax, ncol=3):
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=ncol, frameon=False)


def _save(fig, out: Path, name: str, plt) -> Path:
    fig.tight_layout()
    path = out / name
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path


def _series(ax, groups, all_groups, points) -> None:
    """points(member) -> {x: value}; one line per group (an agent group: IQM and band over its seeds)."""
    for name, kind, members in groups[:MAX_SERIES]:
        per = [points(m) for m in members]
        xs = sorted({x for p in per for x in p})
        if not xs:
            continue
        bands = [_iqm_band([p[x] for p in per if x in p]) for x in xs]
        colour = group_colour(name, all_groups)
        ax.plot(xs, [b[0] for b in bands], "o-", color=colour, ms=4,
                label=name + (f" ({len(members)} seeds)" if len(members) > 1 else ""))
        if len(members) > 1:
            ax.fill_between(xs, [b[1] for b in bands], [b[2] for b in bands], color=colour, alpha=0.2, lw=0)


def suite_plots(out: Path, rows: Sequence[Row], traces: dict[str, Any], methods: Sequence[Method],
                summary: dict[tuple[str, str], Any]) -> list[Path]:
    plt = pyplot()
    groups = method_groups(methods)
    paths = []
    scenario = rows[0]["scenario"]
    # the suite's listed sines (an IID draw is named "iid NN: ..." and has its own amplitude and phase)
    listed = [r for r in rows if r["frequency_hz"] is not None and r["reference"].startswith("sine ")
              and r["scenario"] == scenario]
    by_point: dict = {}
    for r in listed:
        by_point.setdefault((r["method"], r["frequency_hz"]), []).append(r)
    if listed:
        for key, label, name in (("rms_error_deg", "RMS tracking error [deg]", "error_vs_frequency.png"),
                                 ("mean_power_w", "mean input power [W]", "energy_vs_frequency.png")):
            fig, panels = _panels(plt, groups)
            for ax, shown, title in panels:
                _series(ax, shown, groups, lambda m, key=key: {f: float(np.mean([r[key] for r in rs]))
                                                              for (n, f), rs in by_point.items() if n == m})
                if key == "mean_power_w":
                    f = np.linspace(min(r["frequency_hz"] for r in listed), max(r["frequency_hz"] for r in listed), 100)
                    ax.plot(f, analysis.motion_power(f, 0.0, "stiff"), "k--", lw=1, label="ideal stiff actuator")
                _log(ax)
                ax.set_xlabel("reference frequency [Hz]")
                ax.set_ylabel(label)
                ax.set_title(title, fontsize=9)
                ax.grid(alpha=0.3, which="both")
                _legend_below(ax)
            fig.suptitle(f"{label} against frequency: scenario {scenario}, the suite's sines (mean over seeds)")
            paths.append(_save(fig, out, name, plt))
    paths.append(_pareto(out, summary, groups, plt))
    if traces:
        paths.append(_traces(out, traces, groups, plt))
    return paths


def _pareto(out, summary, groups, plt) -> Path:
    """Energy against tracking: one point per group and scenario (agents: IQM over seeds, with bars)."""
    scenarios = list(dict.fromkeys(sc for _, sc in summary))
    markers = dict(zip(scenarios, "osD^v<>p"))
    fig, panels = _panels(plt, groups)
    for ax, shown, title in panels:
        for name, _, members in shown[:MAX_SERIES]:
            colour = group_colour(name, groups)
            for sc in scenarios:
                pts = [summary[(m, sc)] for m in members if (m, sc) in summary]
                if not pts:
                    continue
                x = _iqm_band([p["rms_error_deg"][0] for p in pts])
                y = _iqm_band([p["total_energy_j"][0] for p in pts])
                ax.errorbar(x[0], y[0], xerr=[[x[0] - x[1]], [x[2] - x[0]]], yerr=[[y[0] - y[1]], [y[2] - y[0]]],
                            fmt=markers[sc], color=colour, ms=6, capsize=2)
            ax.plot([], [], "s", color=colour, label=name)
        for sc in scenarios:
            ax.plot([], [], markers[sc], color="#999999", label=f"scenario {sc}")
        _log(ax, x=True)
        ax.set_xlabel("RMS tracking error [deg]")
        ax.set_ylabel("total energy per episode [J]")
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, which="both")
        _legend_below(ax, ncol=4)
    fig.suptitle("energy against tracking: one point per method group and scenario (mean over the scenario)")
    return _save(fig, out, "pareto.png", plt)


def _traces(out, traces, groups, plt) -> Path:
    """The example episode: error, stiffness and power over time; model-based left, agents right (an agent
    group's first training seed)."""
    sets = [[(g, m[0]) for g, k, m in groups if k != "agent" and m[0] in traces],
            [(g, m[0]) for g, k, m in groups if k == "agent" and m[0] in traces]]
    sets = [s[:MAX_SERIES] for s in sets if s]
    fig, axes = plt.subplots(3, len(sets), figsize=(6.5 * len(sets), 9), sharex=True, squeeze=False)
    k_a, k_02 = float(analysis.antiresonance_stiffness(2.0)), float(analysis.second_mode_stiffness(2.0))
    for col, shown in enumerate(sets):
        ax_e, ax_k, ax_p = axes[:, col]
        for name, member in shown:
            tr = traces[member]
            colour = group_colour(name, groups)
            t = np.array(tr["time_s"])
            ax_e.plot(t, np.degrees(np.array(tr["reference_rad"]) - np.array(tr["link_angle_rad"])), lw=0.8,
                      color=colour, label=name)
            ax_k.plot(t, tr["stiffness_nm_per_rad"], color=colour, label=name)
            w = min(POWER_WINDOW_STEPS, len(tr["power_w"]))  # an episode may be shorter than the window
            ax_p.semilogy(t, np.maximum(np.convolve(tr["power_w"], np.ones(w) / w, mode="same"), 1e-4), color=colour,
                          label=name)
        ax_k.axhline(k_a, color="k", ls=":", lw=1, label=f"k_a(2 Hz) = {k_a:.2f}")
        ax_k.axhline(k_02, color="k", ls="-.", lw=1, label=f"k_02(2 Hz) = {k_02:.2f}")
        ax_p.axhline(analysis.motion_power(2.0, 0.0, "stiff"), color="k", ls="--", lw=1, label="ideal stiff actuator")
        ax_e.set_ylabel("error q_d - q_o [deg]")
        ax_k.set_ylabel("stiffness [Nm/rad]")
        ax_p.set_ylabel("input power, 0.5 s mean [W]")
        ax_p.set_xlabel("time [s]")
        ax_e.set_title("model-based methods" if col == 0 and len(sets) > 1 or not any(
            k == "agent" for _, k, _ in groups) else "agents (first training seed)", fontsize=9)
        for ax in (ax_e, ax_k, ax_p):
            ax.grid(alpha=0.3)
        _legend_below(ax_p)
    fig.suptitle("example traces: nominal, 10 deg sine at 2 Hz, seed 0")
    return _save(fig, out, "traces.png", plt)


def ladder_plots(out: Path, summary: dict[tuple[str, str], Any], methods: Sequence[Method]) -> list[Path]:
    """One figure per perturbation: mean RMS error against the level (energy in the report's tables), model-based
    methods and agent groups (IQM over seeds, band) on separate axes; the score in the legend."""
    from .ladders import PERTURBATIONS

    plt = pyplot()
    groups = method_groups(methods)
    paths = []
    for p, label in PERTURBATIONS.items():
        if not any((m, p) in summary for _, _, members in groups for m in members):
            continue
        fig, panels = _panels(plt, groups, height=4.2)
        for ax, shown, title in panels:
            shown = [g for g in shown if any((m, p) in summary for m in g[2])][:MAX_SERIES]
            _series(ax, shown, groups, lambda m: dict(zip(summary[(m, p)]["levels"], summary[(m, p)]["rms"]))
                    if (m, p) in summary else {})
            scores = {name: np.mean([summary[(m, p)]["score"] for m in members if (m, p) in summary])
                      for name, _, members in shown}
            handles, labels = ax.get_legend_handles_labels()
            names = [g[0] for g in shown if any((m, p) in summary for m in g[2])]
            ax.legend(handles, [f"{lab} (score {scores[n]:.2f})" for lab, n in zip(labels, names)], fontsize=7,
                      loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2, frameon=False)
            _log(ax)
            ax.set_xlabel(label)
            ax.set_ylabel("mean RMS tracking error [deg]")
            ax.set_title(title, fontsize=9)
            ax.grid(alpha=0.3, which="both")
        fig.suptitle(f"robustness ladder: {label}")
        paths.append(_save(fig, out, f"ladder_{p}.png", plt))
    return paths


def front_points(fronts: Sequence[dict[str, Any]], reference: str) -> list[tuple[float, float]]:
    """The front of one reference as (RMS error [deg], energy [J]) points by increasing error (what the
    report shows for each: `optimal_report.reported_point`, which returns the energy first); a solve whose
    replay terminated is no point of it (`optimal_report.optimum_points` leaves it out too)."""
    return sorted((reported_point(f)[1], reported_point(f)[0]) for f in fronts
                  if f["reference"] == reference and not reported_terminated(f))


def front_plot(out: Path, rows: Sequence[Row], methods: Sequence[Method], fronts: Sequence[dict[str, Any]],
               scenario: str, seed: int) -> Path:
    """Per reference: the optimizer's energy-vs-RMS-error front and each method group's point (an agent
    group: the IQM over its training seeds), model-based methods as filled markers, agents as open ones."""
    plt = pyplot()
    groups = method_groups(methods)
    at: dict = {}
    for r in rows:
        if r["scenario"] == scenario and r["seed"] == seed:
            at[(r["method"], r["reference"])] = r
    refs = list(dict.fromkeys(f["reference"] for f in fronts))
    ncol = min(5, len(refs))
    nrow = int(math.ceil(len(refs) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.4 * ncol, 3.0 * nrow + 1.0), squeeze=False)
    for ax, ref in zip(axes.ravel(), refs):
        pts = front_points(fronts, ref)
        if pts:
            # the solves as dots, the front the verdicts use as the line: made monotone (the least energy at an
            # error or tighter), straight between points on these log axes as the log-log interpolation is
            errors, energies = zip(*pts)
            front = Front.from_points(errors, energies, np.ones(len(pts), bool), errors)
            ax.plot(front.bounds_deg, front.energies_j, "k-", lw=1.2, label="optimal front")
            ax.scatter(errors, energies, s=9, c="k", zorder=2, label="optimizer's solves (replayed)")
        else:  # every solve's replay terminated: the solver found no trajectory within the env's limits
            ax.text(0.5, 0.5, "no trajectory found\nwithin the env's limits", transform=ax.transAxes,
                    ha="center", va="center", fontsize=8)
        for name, kind, members in groups:
            sel = [at[(m, ref)] for m in members if (m, ref) in at]
            if not sel or kind == "optimal":
                continue
            x = _iqm_band([r["rms_error_deg"] for r in sel])[0]
            y = _iqm_band([r["total_energy_j"] for r in sel])[0]
            colour = group_colour(name, groups)
            ax.scatter(x, y, s=30, zorder=3, label=name, marker="o" if kind != "agent" else "D",
                       facecolors=colour if kind != "agent" else "none", edgecolors=colour)
        _log(ax, x=True)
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
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 7), fontsize=8, frameon=False)
    fig.suptitle(f"least energy at a bounded RMS error (optimizer, replayed) and each method; {scenario}, seed {seed}")
    fig.tight_layout(rect=(0, 0.1, 1, 0.96))
    path = out / "fronts.png"
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path
