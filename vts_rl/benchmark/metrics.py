"""Per-episode metrics and their aggregates (means with bootstrap intervals, IQM over seeds)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable, Sequence

import numpy as np

from ..methods import is_mpc
from ..typing_aliases import ArrayLike

if TYPE_CHECKING:
    from ..evaluation import Episode
    from ..methods import Method
    from ..suite_spec import ReferenceSpec


EPISODE_METRICS = (
    ("rms_error_deg", "RMS tracking error [deg]"),
    ("max_error_deg", "max abs tracking error [deg]"),
    ("motion_energy_j", "motion energy E_m [J]"),
    ("setting_energy_j", "setting energy E_s [J]"),
    ("stiffness_work_j", "stiffness-change work W_k [J]"),
    ("total_energy_j", "total energy [J]"),
    ("mean_power_w", "mean input power [W]"),
    ("peak_torque_nm", "peak abs torque tau_i [Nm]"),
    ("torque_limit_fraction", "steps at the torque limit [-]"),
    ("mean_stiffness_nm_per_rad", "mean stiffness [Nm/rad]"),
    ("terminated", "terminated early [0/1]"),
    ("nonfinite_controls", "steps with a non-finite control, replaced by 0 [-]"),
)
METRIC_NAMES = tuple(name for name, _ in EPISODE_METRICS)
BOOTSTRAP_RESAMPLES = 2000


def episode_metrics(ep: Episode, torque_limit_nm: float) -> dict[str, Any]:
    """The EPISODE_METRICS of one `evaluation.Episode`."""
    err = ep.info["tracking_error_rad"]
    tau = np.abs(ep.info["input_torque_nm"])
    total = float(ep.info["motion_energy_j"].sum() + ep.info["setting_energy_j"].sum()
                  + ep.info["stiffness_work_j"].sum())
    duration = ep.steps * ep.period_s
    return {
        "rms_error_deg": math.degrees(float(np.sqrt(np.mean(err ** 2)))),
        "max_error_deg": math.degrees(float(np.max(np.abs(err)))),
        "motion_energy_j": float(ep.info["motion_energy_j"].sum()),
        "setting_energy_j": float(ep.info["setting_energy_j"].sum()),
        "stiffness_work_j": float(ep.info["stiffness_work_j"].sum()),
        "total_energy_j": total,
        "mean_power_w": total / duration,
        "peak_torque_nm": float(tau.max()),
        "torque_limit_fraction": float(np.mean(tau >= 0.999 * torque_limit_nm)),
        "mean_stiffness_nm_per_rad": float(ep.info["stiffness_nm_per_rad"].mean()),
        "terminated": int(ep.terminated),
        # the policy's action (evaluation loop) or the env's computed torque (kernel) was NaN/inf
        "nonfinite_controls": int(np.sum((ep.info["nonfinite_action"] > 0) | (ep.info["nonfinite_torque"] > 0))),
    }


def batch_metrics(env_id: str, references: Sequence[ReferenceSpec], seeds: Sequence[int],
                  make_policy: Callable[[Any], Any], episode_steps: int,
                  env_kwargs: dict[str, Any]) -> list[tuple[ReferenceSpec, int, Episode, dict[str, Any]]]:
    """Every (reference, seed) episode, reference-major, as copies of one batch (`evaluation_batch.run_batch`):
    (reference, seed, episode, its EPISODE_METRICS at the torque limit of the env's nominal parameters)."""
    from ..evaluation_batch import env_params, run_batch

    pairs = [(ref, seed) for ref in references for seed in seeds]
    episodes = run_batch(env_id, [r.as_dict() for r, _ in pairs], [s for _, s in pairs], make_policy, episode_steps,
                         env_kwargs)
    torque_limit = env_params(env_kwargs).torque_limit_nm
    return [(ref, seed, ep, episode_metrics(ep, torque_limit)) for (ref, seed), ep in zip(pairs, episodes)]


def method_metrics(method: Method, references: Sequence[ReferenceSpec], seeds: Sequence[int], episode_steps: int,
                   env_kwargs: dict[str, Any]) -> list[tuple[ReferenceSpec, int, Episode, dict[str, Any]]]:
    """`batch_metrics` of one method. An MPC baseline's episodes are replays of its cached ones (computed
    and cached where missing, `mpc.episodes`), and their metrics gain the solver's per-episode summary
    (solve time median / 99th percentile / max [ms], iterations, steps not converged or fallen back)."""
    if not is_mpc(method.name):
        return batch_metrics(method.env_id, references, seeds, method.batch_policy, episode_steps, env_kwargs)
    from ..mpc.episodes import ensure, problem_of, replay_factory

    problems = [problem_of(method.name, method.env_id, env_kwargs, ref.as_dict(), seed, episode_steps)
                for ref in references for seed in seeds]
    stored = ensure(problems)
    out = batch_metrics(method.env_id, references, seeds, replay_factory(stored), episode_steps, env_kwargs)
    for (_, _, _, metrics), ep in zip(out, stored):
        metrics.update(ep.solver_summary())
    return out


def mean_ci(values: ArrayLike, seed: int = 0) -> tuple[float, float, float]:
    """Mean and 95 % percentile-bootstrap interval (deterministic under `seed`)."""
    x = np.asarray(values, dtype=float)
    if x.size == 1:
        return float(x[0]), float(x[0]), float(x[0])
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, x.size, size=(BOOTSTRAP_RESAMPLES, x.size))].mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    return float(x.mean()), float(lo), float(hi)


def iqm(values: ArrayLike) -> float:
    """Interquartile mean: the mean of the middle 50 % (rliable's aggregate_iqm)."""
    from rliable import metrics

    return float(metrics.aggregate_iqm(np.asarray(values, dtype=float).ravel()))


def iqm_stratified_ci(scores: np.ndarray, seed: int = 0) -> tuple[float, float, float]:
    """IQM over (training seeds x cases) with rliable's stratified bootstrap (seeds resampled within
    each case, its recommendation for few runs). `scores` is (n_seeds, n_cases)."""
    from .rliable_stats import iqm_interval

    return iqm_interval(scores, seed)
