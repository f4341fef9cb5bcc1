"""Verdicts from per-case statistics over training seeds (rliable), and the results file they live in.

A *case* is one (scenario, reference) pair, its episodes averaged over the
suite's evaluation seeds. Per case the model-based opponent is the baseline
(laws, stiffest spring, oracle: every method of kind "baseline") with the
least energy among those that did not terminate. The `optimal` method is not
an opponent: it knows the episode's plant and start exactly and is the bound
every method is measured against ("x optimal" in the report). An agent
*wins* a case when its energy is lower than that opponent's at no worse RMS
error.

An agent *group* is the training seeds of one config: agents whose resolved
training configs are equal but for the seed (`seed_groups`). For each group:

- cases won, per training seed, and their mean with a 95 % interval from a
  bootstrap over the seeds; the cases it loses in a majority of seeds, by name;
- IQM over (seeds x cases) of the energy as a multiple of the opponent's and of
  the RMS error [deg], with rliable's stratified-bootstrap 95 % intervals;
- rliable's probability of improvement over each baseline (lower energy is
  better), with its interval;
- with the optimal method: the IQM of the energy as a multiple of the optimum's,
  over the cases (and evaluation seeds) it was solved in.

`results_json` gathers them in a fixed schema (RESULTS_SCHEMA) and
`leaderboard_md` writes docs/leaderboard.md from that file alone, so any user's
agent evaluated with `vts-rl benchmark --agents RUN` yields rows that can be
added. No sentence here is written by hand: every number comes from the rows.
"""

from __future__ import annotations

import contextlib
import json
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Sequence

import numpy as np
from rliable import metrics
from scipy import stats

from ..typing_aliases import ArrayLike, Row

if TYPE_CHECKING:
    from ..methods import Method
    from ..suite_spec import Suite


RESULTS_SCHEMA = "vts_rl.results/1"
BOOTSTRAP_REPS = 2000
EPS_J = 1e-9  # energies are floored here before ratios (an optimum can be ~0 J on a lossless mode)


def _case_means(rows, method, episodes=None):
    """{(scenario, reference): (energy [J], RMS [deg], terminated any)} averaged over evaluation seeds
    (with `episodes`, a set of (scenario, reference, seed): over those episodes only)."""
    out: dict = {}
    for r in rows:
        if r["method"] == method and (episodes is None or (r["scenario"], r["reference"], r["seed"]) in episodes):
            out.setdefault((r["scenario"], r["reference"]), []).append(r)
    return {case: (float(np.mean([r["total_energy_j"] for r in rs])), float(np.mean([r["rms_error_deg"] for r in rs])),
                   any(r["terminated"] for r in rs)) for case, rs in out.items()}


def _opponent_names(methods) -> list:
    """The deployable model-based methods (kind "baseline"; not the optimal bound, not agents)."""
    return [m.name for m in methods if m.kind == "baseline"]


def opponents(rows: Sequence[Row], methods: Sequence[Method]) -> dict[tuple[str, str], tuple[str, float, float]]:
    """{case: (baseline name, energy, RMS)}: the least-energy baseline that did not terminate."""
    baselines = _opponent_names(methods)
    means = {b: _case_means(rows, b) for b in baselines}
    out = {}
    for case in dict.fromkeys((r["scenario"], r["reference"]) for r in rows):  # the suite's order
        if not any(case in means[b] for b in baselines):
            continue
        alive = [(means[b][case][0], means[b][case][1], b) for b in baselines
                 if case in means[b] and not means[b][case][2]]
        if alive:
            e, rms, b = min(alive)
            out[case] = (b, e, rms)
    return out


def group_name(agent_path: str) -> str:
    """A group's name from its first member's path: the folder, or the folder holding seed_N folders."""
    import re

    path = Path(agent_path)
    return path.parent.name if re.fullmatch(r"seed_?\d+", path.name) else path.name


def seed_groups(methods: Sequence[Method]) -> dict[str, list[str]]:
    """{group name: [agent method names]}: agents whose training configs are equal but for the seed.
    The group is named after its first member's folder (or the folder holding seed_N folders)."""
    import yaml

    from ..agents import _run_config

    groups: dict = {}
    names: dict = {}
    for m in methods:
        if m.kind != "agent" or m.agent_path is None:
            continue
        config, _ = _run_config(Path(m.agent_path) if Path(m.agent_path).is_file() else _model_in(m.agent_path))
        key = yaml.safe_dump({k: v for k, v in config.items() if k != "seed"}, sort_keys=True) if config else m.name
        names.setdefault(key, group_name(m.agent_path))
        groups.setdefault(key, []).append(m.name)
    return {names[k]: v for k, v in groups.items()}


def _model_in(folder) -> Path:
    from ..agents import _model_file

    return _model_file(Path(folder))


def _score_matrix(member_means, cases, opp, key):
    """(seeds, cases) scores of a group: energy over the opponent's, or the RMS error [deg]."""
    s = np.empty((len(member_means), len(cases)))
    for i, means in enumerate(member_means):
        for j, case in enumerate(cases):
            e, rms, _ = means[case]
            s[i, j] = max(e, EPS_J) / max(opp[case][1], EPS_J) if key == "energy" else rms
    return s


@contextlib.contextmanager
def _rliable_random(seed: int):
    """rliable's stratified bootstrap draws its indices from numpy's *global* generator
    (`StratifiedBootstrap.update_indices` calls np.random.choice; the random_state it takes is not used
    there), so the same intervals on every run need that generator seeded: it is, and restored after.
    arch's warning that RandomState is deprecated is silenced here only."""
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            yield np.random.RandomState(seed)
    finally:
        np.random.set_state(state)


def iqm_interval(scores: np.ndarray, seed: int = 0) -> tuple[float, float, float]:
    """rliable: IQM of a (runs x tasks) matrix and its stratified-bootstrap 95 % interval.

    The numbers of `rliable.library.get_interval_estimates` (stratified bootstrap, percentile method,
    BOOTSTRAP_REPS, indices drawn from numpy's generator seeded with `seed`, as `_rliable_random` seeds
    it), bit for bit (tests/test_verdicts.py), with the resamples drawn and reduced as arrays: rliable
    loops in Python over them (1.2 s per interval of 5 x 44 here, 27 ms this way)."""
    x = np.asarray(scores, dtype=float)
    results = _stratified_resamples(x, seed, lambda boot: stats.trim_mean(boot.reshape(len(boot), -1), 0.25, axis=1))
    return (float(metrics.aggregate_iqm(x)), *_percentile_interval(results))


def _stratified_resamples(x: np.ndarray, seed: int, statistic: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """`statistic` of each of BOOTSTRAP_REPS stratified resamples of x (runs x tasks): runs drawn with
    replacement within each task, in the order rliable's `StratifiedBootstrap.update_indices` draws them
    (one np.random.choice of shape (runs, tasks) per resample, consecutively from the seeded generator)."""
    runs, tasks = x.shape
    idx = np.random.RandomState(seed).choice(runs, (BOOTSTRAP_REPS, runs, tasks), replace=True)
    return statistic(x[idx, np.arange(tasks)])


def _percentile_interval(results: np.ndarray, size: float = 0.95) -> tuple[float, float]:
    """arch's percentile interval of bootstrap results (its alpha arithmetic, so the same bits)."""
    alpha = (1.0 - size) / 2.0
    lo, hi = np.percentile(results, [100 * alpha, 100 * (1.0 - alpha)])
    return float(lo), float(hi)


def probability_of_improvement(scores_x: ArrayLike, scores_y: ArrayLike) -> float:
    """rliable's `metrics.probability_of_improvement` (higher is better; the Mann-Whitney U statistic per
    task over n x m, averaged over tasks), vectorized: rliable's loops scipy over the tasks, 32 s per
    bootstrap of 2000 here, this is the same number (tested) in milliseconds."""
    x = np.asarray(scores_x, dtype=float)[:, None, :]
    y = np.asarray(scores_y, dtype=float)[None, :, :]
    return float(np.mean((x > y) + 0.5 * (x == y)))


def improvement_probability(lower_x: np.ndarray, lower_y: np.ndarray, seed: int = 0) -> tuple[float, float, float]:
    """rliable: P(X better than Y) for scores where lower is better, with its 95 % interval.

    Against a single run Y (a baseline: one "seed") rliable's `StratifiedIndependentBootstrap` draws
    nothing for Y, so its resamples are X's stratified ones: computed as arrays, the same bits
    (tests/test_verdicts.py); otherwise rliable's own loop."""
    x, y = -np.asarray(lower_x, dtype=float), -np.asarray(lower_y, dtype=float)
    point = probability_of_improvement(x, y)
    if y.shape[0] == 1:
        results = _stratified_resamples(x, seed, lambda boot: np.mean(
            (boot[:, :, None, :] > y[None, None]) + 0.5 * (boot[:, :, None, :] == y[None, None]), axis=(1, 2, 3)))
        return (point, *_percentile_interval(results))
    from rliable import library as rly

    with _rliable_random(seed) as rs:
        _, ci = rly.get_interval_estimates({"xy": (x, y)}, probability_of_improvement, reps=BOOTSTRAP_REPS,
                                           random_state=rs)
    lo, hi = np.ravel(ci["xy"])
    return point, float(lo), float(hi)


def _won(means, cases, opp) -> list:
    return [means[c][0] < opp[c][1] and means[c][1] <= opp[c][2] and not means[c][2] for c in cases]


def group_verdict(rows: Sequence[Row], methods: Sequence[Method], name: str, members: Sequence[str],
                  seed: int = 0) -> dict[str, Any]:
    """The verdict of one agent group (see the module docstring)."""
    opp = opponents(rows, methods)
    member_means = [_case_means(rows, m) for m in members]  # once per member: every score below reads them
    cases = [c for c in opp if all(c in means for means in member_means)]
    won = np.array([_won(means, cases, opp) for means in member_means], dtype=bool)  # (seeds, cases)
    counts = won.sum(axis=1).astype(float)
    rng = np.random.default_rng(seed)
    boot = counts[rng.integers(0, len(counts), size=(BOOTSTRAP_REPS, len(counts)))].mean(axis=1)
    lo, hi = (np.percentile(boot, [2.5, 97.5]) if len(counts) > 1 else (counts[0], counts[0]))
    energy = _score_matrix(member_means, cases, opp, "energy")
    rms = _score_matrix(member_means, cases, opp, "rms")
    improvement = {}
    for b in _opponent_names(methods):
        bm = _case_means(rows, b)
        if all(c in bm for c in cases):
            base = np.array([[max(bm[c][0], EPS_J) / max(opp[c][1], EPS_J) for c in cases]])
            improvement[b] = improvement_probability(energy, base, seed)
    def case(c):
        return {"scenario": c[0], "reference": c[1], "opponent": opp[c][0]}

    return {"agent": name, "members": list(members), "seeds": len(members), "cases": len(cases),
            "won_per_seed": counts.astype(int).tolist(), "won_mean": float(counts.mean()),
            "won_ci95": [float(lo), float(hi)],
            "won_cases": [case(c) for c, w in zip(cases, won.mean(axis=0)) if w > 0.5],
            "lost_cases": [case(c) for c, w in zip(cases, won.mean(axis=0)) if w <= 0.5],
            "iqm_energy_x_opponent": iqm_interval(energy, seed), "iqm_rms_error_deg": iqm_interval(rms, seed),
            "probability_of_lower_energy": improvement, **_x_optimal(rows, methods, members, cases, seed)}


def _x_optimal(rows, methods, members, cases, seed) -> dict:
    """{"iqm_energy_x_optimal": IQM interval of energy / the optimal-control bound's} over the cases where
    the suite ran the optimal method, each case's energies averaged over the episodes the bound has (a
    suite may solve a subset: `optimal.scenarios` / `seeds`; then "x_optimal_cases" says how many cases);
    {} without an optimal method or case (the keys are absent: results files without them stay as they were)."""
    bound = next((m.name for m in methods if m.kind == "optimal"), None)
    if bound is None:
        return {}
    solved = {(r["scenario"], r["reference"], r["seed"]) for r in rows if r["method"] == bound}
    om = _case_means(rows, bound)
    covered = [c for c in cases if c in om]
    if not covered:
        return {}
    means = [_case_means(rows, m, solved) for m in members]
    x = np.array([[max(mm[c][0], EPS_J) / max(om[c][0], EPS_J) for c in covered] for mm in means])
    partial = {"x_optimal_cases": len(covered)} if len(covered) != len(cases) else {}
    return {"iqm_energy_x_optimal": iqm_interval(x, seed), **partial}


def verdicts(rows: Sequence[Row], methods: Sequence[Method]) -> list[dict[str, Any]]:
    return [group_verdict(rows, methods, name, members) for name, members in seed_groups(methods).items()]


def verdict_lines(vs: Sequence[dict[str, Any]]) -> list[str]:
    """The report's generated sentences, one per agent group."""
    lines = []
    for v in vs:
        lo, hi = v["won_ci95"]
        e, elo, ehi = v["iqm_energy_x_opponent"]
        lines.append(f"**{v['agent']}** ({v['seeds']} training seed{'s' if v['seeds'] > 1 else ''}): beats the "
                     f"least-energy model-based method on energy at no worse tracking in {v['won_mean']:.1f} of "
                     f"{v['cases']} cases (95 % CI over seeds [{lo:.1f}, {hi:.1f}]; per seed "
                     f"{v['won_per_seed']}); IQM energy {e:.3g}x the opponent's [{elo:.3g}, {ehi:.3g}]"
                     + _x_optimal_phrase(v) + ". "
                     f"Wins (in most seeds): {_by_reference(v['won_cases'])}. "
                     f"Loses: {_by_reference(v['lost_cases'])}.")
    return lines


def _x_optimal_phrase(v: dict[str, Any]) -> str:
    """' and 1.5x the optimum [1.4, 1.6]' (+ ' over the N cases it was solved in' where that is not all)."""
    if "iqm_energy_x_optimal" not in v:
        return ""
    n = v.get("x_optimal_cases", v["cases"])
    return (" and {:.3g}x the optimum [{:.3g}, {:.3g}]".format(*v["iqm_energy_x_optimal"])
            + (f" (over the {n} cases it was solved in)" if n != v["cases"] else ""))


def _by_reference(cases) -> str:
    """'sine 4 Hz [nominal, noise]; gait knee 1 Hz [friction]' (or 'none')."""
    refs: dict = {}
    for c in cases:
        refs.setdefault(c["reference"], []).append(c["scenario"])
    return "; ".join(f"{ref} [{', '.join(scs)}]" for ref, scs in refs.items()) or "none"


def results_json(suite: Suite, rows: Sequence[Row], methods: Sequence[Method],
                 vs: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The fixed-schema results file: suite identity, methods, per-case means, verdicts."""
    from .provenance import episodes_key

    return {"schema": RESULTS_SCHEMA, "episodes_key": episodes_key(suite),
            "suite": {"version": suite.version, "references": suite.reference_specs(),
                      "scenarios": list(suite.scenarios), "seeds": list(suite.seeds),
                      "episode_steps": suite.episode_steps, "training_family": suite.training_family},
            "methods": [{"name": m.name, "kind": m.kind, "env_id": m.env_id, "description": m.description,
                         "training_seed": m.training_seed, "held_out": m.held_out} for m in methods],
            "cases": [{"method": m.name, "scenario": c[0], "reference": c[1], "total_energy_j": e,
                       "rms_error_deg": rms, "terminated": t}
                      for m in methods for c, (e, rms, t) in sorted(_case_means(rows, m.name).items())],
            "verdicts": vs}


def leaderboard_md(results: dict, results_name: str = "results.json") -> str:
    """docs/leaderboard.md from a results file: one row per agent group, baselines for scale."""
    s = results["suite"]
    head = ["# vts_rl leaderboard", "",
            f"Generated from `{results_name}` (schema `{results['schema']}`): {len(s['references'])} references x "
            f"{len(s['scenarios'])} scenarios ({', '.join(s['scenarios'])}), evaluation seeds {s['seeds']}. "
            "A case is a (scenario, reference) pair; the opponent in each case is the model-based method with the "
            "least energy that did not terminate. Intervals: 95 %, stratified bootstrap over training seeds "
            "(rliable).", ""]
    body = []
    for v in sorted(results["verdicts"], key=lambda v: -v["won_mean"]):
        e, elo, ehi = v["iqm_energy_x_opponent"]
        r, rlo, rhi = v["iqm_rms_error_deg"]
        best_p = max(v["probability_of_lower_energy"].items(), key=lambda kv: kv[1][0], default=None)
        worst = min(v["probability_of_lower_energy"].items(), key=lambda kv: kv[1][0], default=None)
        body.append([v["agent"], v["seeds"], f"{v['won_mean']:.1f} / {v['cases']} [{v['won_ci95'][0]:.1f}, "
                     f"{v['won_ci95'][1]:.1f}]", f"{e:.3g} [{elo:.3g}, {ehi:.3g}]", f"{r:.3g} [{rlo:.3g}, {rhi:.3g}]",
                     f"{worst[0]}: {worst[1][0]:.2f}" if worst else "-", f"{best_p[0]}: {best_p[1][0]:.2f}"
                     if best_p else "-"])
        if any("iqm_energy_x_optimal" in w for w in results["verdicts"]):
            n = v.get("x_optimal_cases", v["cases"])
            body[-1].append("{:.3g} [{:.3g}, {:.3g}]".format(*v["iqm_energy_x_optimal"])
                            + (f" ({n} cases)" if n != v["cases"] else "") if "iqm_energy_x_optimal" in v else "-")
    columns = ["agent", "seeds", "cases won [CI]", "IQM energy x opponent [CI]", "IQM RMS error deg [CI]",
               "P(lower energy), hardest baseline", "easiest baseline"]
    if any("iqm_energy_x_optimal" in w for w in results["verdicts"]):
        columns.append("IQM energy x optimal [CI]")
    table = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    table += ["| " + " | ".join(str(c) for c in row) + " |" for row in body]
    return "\n".join(head + table) + "\n"


def write_results(out: Path, suite: Suite, rows: Sequence[Row], methods: Sequence[Method],
                  vs: Sequence[dict[str, Any]], targets: Sequence[dict[str, Any]] = ()) -> None:
    """results.json and leaderboard.md into `out` (a report folder being built) from the `verdicts`.
    With the suite's measured `targets` (`targets.evaluate_targets`) the file has a "targets" key too."""
    from ..atomic import write_text

    data = results_json(suite, rows, methods, vs)
    if targets:
        data["targets"] = list(targets)
    write_text(out / "results.json", json.dumps(data, indent=1) + "\n")
    write_text(out / "leaderboard.md", leaderboard_md(data))
