"""The report's plots: error and power over frequency, the energy-vs-error plane, example traces, fronts."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from .. import analysis
from ..atomic import save_figure
from ..plotting import pyplot
from ..typing_aliases import Row
from .optimal_report import reported_point
from .run import by, column

if TYPE_CHECKING:
    from ..benchmark.suite import Method


POWER_WINDOW_STEPS = 50  # the traces' power is a moving mean over 0.5 s at 100 Hz


def front_plot(out: Path, rows: Sequence[Row], methods: Sequence[Method], fronts: Sequence[dict[str, Any]],
               scenario: str, seed: int) -> Path:
    """Per reference: the optimizer's energy-vs-RMS-error front and every method's point on it."""
    plt = pyplot()
    refs = list(dict.fromkeys(f["reference"] for f in fronts))
    ncol = min(5, len(refs))
    nrow = int(math.ceil(len(refs) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.4 * ncol, 3.0 * nrow), squeeze=False)
    markers = "osD^v<>px*h"
    for ax, ref in zip(axes.ravel(), refs):
        pts = sorted(reported_point(f)[:2] for f in fronts if f["reference"] == ref)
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


def suite_plots(out: Path, rows: Sequence[Row], traces: dict[str, Any], methods: Sequence[Method],
                summary: dict[tuple[str, str], Any]) -> list[Path]:
    plt = pyplot()
    paths = []
    scenario = rows[0]["scenario"]
    # the suite's listed sines (an IID draw is named "iid NN: ..." and has its own amplitude and phase)
    listed = [r for r in rows if r["frequency_hz"] is not None and r["reference"].startswith("sine ")
              and r["scenario"] == scenario]
    sines = sorted({r["frequency_hz"] for r in listed})
    by_point: dict = {}
    for r in listed:
        by_point.setdefault((r["method"], r["frequency_hz"]), []).append(r)
    if sines:
        for key, label, name in (("rms_error_deg", "RMS tracking error [deg]", "error_vs_frequency.png"),
                                 ("mean_power_w", "mean input power [W]", "energy_vs_frequency.png")):
            fig, ax = plt.subplots(figsize=(7.5, 5))
            for m in methods:
                pts = [(f, column(by_point[(m.name, f)], key).mean()) for f in sines if (m.name, f) in by_point]
                if pts:
                    ax.plot(*zip(*pts), "o-", label=m.name)
            if key == "mean_power_w":
                f = np.linspace(min(sines), max(sines), 100)
                ax.plot(f, analysis.motion_power(f, 0.0, "stiff"), "k--", lw=1.5,
                        label="ideal stiff actuator (paper, inverse dynamics)")
                ax.set_yscale("log")
            ax.set_xlabel("reference frequency [Hz]")
            ax.set_ylabel(label)
            ax.set_title(f"{label} vs frequency, scenario {scenario}, the suite's sines")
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
        point_x, point_y = zip(*pts)
        ax.scatter(point_x, point_y, marker=markers[i % len(markers)], s=50, label=m.name)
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
            w = min(POWER_WINDOW_STEPS, len(tr["power_w"]))  # an episode may be shorter than the window
            p = np.convolve(tr["power_w"], np.ones(w) / w, mode="same")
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


def ladder_plots(out: Path, summary: dict[tuple[str, str], Any], methods: Sequence[Method]) -> list[Path]:
    """One figure per perturbation: mean RMS error and energy against the level, one line per method."""
    from .ladders import PERTURBATIONS

    plt = pyplot()
    paths = []
    names = [m.name for m in methods]
    for p, label in PERTURBATIONS.items():
        lines = [(n, summary[(n, p)]) for n in names if (n, p) in summary]
        if not lines:
            continue
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for i, (n, d) in enumerate(lines):
            style = dict(marker="os^vD<>p*h"[i % 10], ls="-" if i < 10 else "--", label=f"{n} (score {d['score']:.2f})")
            axes[0].semilogy(d["levels"], d["rms"], **style)
            axes[1].semilogy(d["levels"], d["energy"], **style)
        axes[0].set_ylabel("RMS tracking error [deg]")
        axes[1].set_ylabel("total energy [J]")
        for ax in axes:
            ax.set_xlabel(label)
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=7)
        fig.suptitle(f"robustness ladder: {label}")
        fig.tight_layout()
        paths.append(out / f"ladder_{p}.png")
        save_figure(fig, paths[-1], dpi=100)
        plt.close(fig)
    return paths
