"""Reproductions of the paper's figures as PNG files (`vts-rl figures --out DIR`)."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from . import analysis
from .atomic import save_figure
from .dynamics import drive_state_on_reference
from .experiments import FIG6_REFERENCE, period_mean, stiffness_transition_run
from .params import VTSParams, resolve
from .plotting import pyplot
from .typing_aliases import PathLike

# Grid of Fig. 3-5: the paper's extended ranges (Section III).
FIG3_FREQ_HZ = np.linspace(0.1, 3.5, 69)
FIG3_STIFFNESS = np.linspace(5.0, 350.0, 70)


def power_grid(params: VTSParams | None = None, freq_hz: np.ndarray = FIG3_FREQ_HZ,
               stiffness: np.ndarray = FIG3_STIFFNESS) -> dict[str, np.ndarray]:
    """Fig. 3 data: dict of mean motion power [W] on the (freq, stiffness) grid per model."""
    f, k = np.meshgrid(freq_hz, stiffness, indexing="ij")
    return {model: analysis.motion_power(f, k, model, params=params) for model in analysis.MODELS}


def _surface(ax, f, k, power, title):
    ax.plot_surface(f, k, np.log10(power), cmap="viridis", alpha=0.75, linewidth=0.2, edgecolor="k")
    ax.set_xlabel("frequency f_s [Hz]")
    ax.set_ylabel("stiffness k [Nm/rad]")
    ax.set_zlabel("log10 mean |P_m,i| [W]")
    ax.set_title(title)


def figure3(out_dir: PathLike, params: VTSParams | None = None) -> Path:
    """Power of ideal stiff actuator, basic and extended model over f and k."""
    plt = pyplot()
    grids = power_grid(params)
    f, k = np.meshgrid(FIG3_FREQ_HZ, FIG3_STIFFNESS, indexing="ij")
    fig = plt.figure(figsize=(13, 5.5))
    for i, model in enumerate(("basic", "extended")):
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        _surface(ax, f, k, grids[model], f"{model} VTS model")
        stiff = grids["stiff"][:, 0]
        ax.plot(FIG3_FREQ_HZ, np.full_like(FIG3_FREQ_HZ, FIG3_STIFFNESS[-1]), np.log10(stiff),
                color="black", lw=2.5, label="ideal stiff actuator")
        ax.view_init(elev=28, azim=-125)
        ax.legend(loc="upper left")
    fig.suptitle("Fig. 3: mean input power, 10 deg sinusoid, inverse dynamics")
    path = Path(out_dir) / "fig3_power.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def figure4(out_dir: PathLike, params: VTSParams | None = None) -> Path:
    """Setting power P_s over f and k (eq. 7, assumptions in analysis.setting_power)."""
    plt = pyplot()
    f, k = np.meshgrid(FIG3_FREQ_HZ, FIG3_STIFFNESS, indexing="ij")
    ps = analysis.setting_power(f, k, params=params)
    fig = plt.figure(figsize=(7.5, 6))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    ax.plot_surface(f, k, np.log10(ps), cmap="magma", alpha=0.8, linewidth=0.2, edgecolor="k")
    ax.set_xlabel("frequency f_s [Hz]")
    ax.set_ylabel("stiffness k [Nm/rad]")
    ax.set_zlabel("log10 P_s [W]")
    ax.view_init(elev=28, azim=-125)
    ax.set_title("Fig. 4: setting power (1 Nm/rad step per second)")
    path = Path(out_dir) / "fig4_setting_power.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def figure5(out_dir: PathLike, params: VTSParams | None = None) -> Path:
    """Natural frequencies and antiresonance over stiffness, on the extended power contour."""
    plt = pyplot()
    # A finer grid than Fig. 3: the valleys are narrow and a contour needs to resolve them.
    freq = np.linspace(FIG3_FREQ_HZ[0], FIG3_FREQ_HZ[-1], 240)
    stiffness = np.linspace(FIG3_STIFFNESS[0], FIG3_STIFFNESS[-1], 240)
    power = power_grid(params, freq, stiffness)["extended"]
    fig, ax = plt.subplots(figsize=(7.5, 6))
    levels = np.linspace(-2.0, 3.0, 26)
    cs = ax.contourf(stiffness, freq, np.clip(np.log10(power), levels[0], levels[-1]), levels=levels,
                     cmap="viridis")
    fig.colorbar(cs, ax=ax, label="log10 mean |P_m,i| [W] (extended model)")
    k = np.linspace(FIG3_STIFFNESS[0], FIG3_STIFFNESS[-1], 400)
    f1, f2 = analysis.natural_frequencies(k, params)
    # three curves in three colours and styles; the legend box is grey so a white curve would be
    # lost on it, hence none is white
    ax.plot(k, f1, color="tab:cyan", ls="--", lw=2, label="first natural frequency f_0,e1")
    ax.plot(k, f2, "r-", lw=2, label="second natural frequency f_0,e2")
    ax.plot(k, analysis.antiresonance_frequency(k, params), color="magenta", ls="-.", lw=2,
            label="antiresonance f_a,e = f_0,b")
    ax.set_ylim(FIG3_FREQ_HZ[0], FIG3_FREQ_HZ[-1])
    ax.set_xlabel("stiffness k [Nm/rad]")
    ax.set_ylabel("frequency f [Hz]")
    ax.set_title("Fig. 5: linearized frequencies vs power contour")
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9, facecolor="0.85")
    path = Path(out_dir) / "fig5_frequencies.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def figure6(out_dir: PathLike, params: VTSParams | None = None) -> Path:
    """Positions, errors, stiffness trajectory and input power during the 160 -> 60 transition."""
    plt = pyplot()
    p = resolve(params)
    ep, _ = stiffness_transition_run(p)
    t = ep.time_s
    k = ep.info["stiffness_nm_per_rad"]
    # the drive angle the reference asks for at the current stiffness (inverse dynamics)
    from .references import make_reference

    r = make_reference(FIG6_REFERENCE).sample(t)
    q_i_desired, _ = np.vectorize(drive_state_on_reference)(r[:, 0], r[:, 1], r[:, 2], r[:, 3], p.I_rp, p.mgla, k)
    power = ep.info["motion_energy_j"] / ep.period_s
    steps_per_period = int(round(1.0 / (2.0 * ep.period_s)))
    k_a = float(analysis.antiresonance_stiffness(2.0, p))
    k_02 = float(analysis.second_mode_stiffness(2.0, p))
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    ax = axes[0, 0]
    ax.plot(t, np.degrees(ep.reference_rad), color="0.6", lw=3, label="reference q_d")
    ax.plot(t, np.degrees(ep.link_angle_rad), "k", lw=1, label="output q_o")
    ax.plot(t, np.degrees(ep.drive_angle_rad), color="tab:gray", lw=1, ls="--", label="input q_i")
    ax.set_ylabel("angle [deg]")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[1, 0]
    ax.plot(t, np.degrees(ep.reference_rad - ep.link_angle_rad), "k", lw=1, label="output error q_d - q_o")
    ax.plot(t, np.degrees(q_i_desired - ep.drive_angle_rad), color="tab:gray", lw=1, label="input error q_i,d - q_i")
    ax.set_ylabel("error [deg]")
    ax.set_xlabel("time [s]")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[0, 1]
    ax.plot(t, k, "k")
    ax.axhline(k_a, ls=":", color="tab:blue", label=f"antiresonance k_a = {k_a:.2f} Nm/rad")
    ax.axhline(k_02, ls="-.", color="tab:red", label=f"second mode k_02 = {k_02:.2f} Nm/rad")
    ax.set_ylabel("stiffness [Nm/rad]")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[1, 1]
    ax.semilogy(t, np.maximum(power, 1e-4), color="0.7", lw=0.8, label="|tau_i dq_i| per step")
    ax.semilogy(t, np.maximum(period_mean(power, steps_per_period), 1e-4), "k", label="mean over one period")
    for k_mark, style, colour in ((k_a, ":", "tab:blue"), (k_02, "-.", "tab:red")):
        ax.axvline(t[np.argmin(np.abs(k - k_mark))], ls=style, color=colour)
    ax.axhline(float(analysis.motion_power(2.0, 0.0, "stiff", params=p)), color="tab:green", lw=1,
               label="ideal stiff actuator (15 W)")
    ax.set_ylabel("input power [W]")
    ax.set_xlabel("time [s]")
    ax.legend(loc="lower left", fontsize=8)
    fig.suptitle("Fig. 6: feedback linearization with stiffness adaptation, 2 Hz, 10 deg, 160 -> 60 Nm/rad")
    fig.tight_layout()
    path = Path(out_dir) / "fig6_stiffness_transition.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


FIGURES = {"fig3": figure3, "fig4": figure4, "fig5": figure5, "fig6": figure6}


def write_figures(out_dir: PathLike, names: Sequence[str] | None = None,
                  params: VTSParams | None = None) -> list[Path]:
    """Write the named figures (all by default) into out_dir; returns their paths.

    :param out_dir: the folder (created if missing)
    :param names: figure names from `FIGURES` (fig3_power, ...), default all
    :param params: the model's `VTSParams` (default: Table I)
    """
    names = list(FIGURES) if names is None else list(names)
    for name in names:
        if name not in FIGURES:
            raise ValueError(f"unknown figure {name!r}; known: {', '.join(FIGURES)}")
    resolve(params)
    return [FIGURES[name](out_dir, params) for name in names]
