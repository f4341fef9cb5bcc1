"""Run a suite: every method x scenario x reference x seed through the one evaluation loop."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from ..methods import OPTIMAL
from ..suite_spec import ReferenceSpec, Suite
from ..typing_aliases import PathLike, Row
from .gate import annotate
from .ladders import ladder_batch, ladder_tasks
from .metrics import method_metrics
from .suite import methods_for

# The report's example time traces: the nominal 2 Hz sine of seed 0.
TRACE_SCENARIO, TRACE_SEED, TRACE_FREQUENCY_HZ = "nominal", 0, 2.0


def is_trace_case(scenario: str, ref: ReferenceSpec, seed: int) -> bool:
    """Whether an episode is the report's example (matched on the reference spec, not its label)."""
    return (scenario == TRACE_SCENARIO and seed == TRACE_SEED and ref.kind == "sine"
            and float(ref.spec.get("frequency_hz", -1.0)) == TRACE_FREQUENCY_HZ)


@dataclass
class SuiteResult:
    """What a suite run produced: one row per episode, example traces per method, the methods, and
    for the optimal method its per-episode solver records and the energy-vs-error fronts."""

    rows: list
    traces: dict
    methods: list
    optimal: list = field(default_factory=list)
    fronts: list = field(default_factory=list)
    ladders: list = field(default_factory=list)  # one row per robustness-ladder episode (ladders.py)
    # {(scenario, reference, seed): [(RMS [deg], energy [J])]}: what each method is placed against
    # (`optimal_report.optimum_points`), computed once with the rows' energy_x_optimal
    optimum_points: dict = field(default_factory=dict)


def run_suite(suite: Suite, extra_agents: Sequence[PathLike] = (), root: PathLike | None = None,
              progress: Callable[[int, int], None] | None = None, optimal_cache: PathLike | None = None,
              jobs: int | None = None, solve_progress: bool = True, backend: str = "local",
              address: str | None = None, agent_algo: str | None = None,
              agent_env_id: str | None = None) -> SuiteResult:
    """Run every method of `suite` and the `extra_agents`; solutions of the optimal method come from the
    caches (the shipped ones and `optimal_cache`) or are solved into `optimal_cache` in `jobs` worker processes.

    :param suite: a validated suite (`load_suite` / `validate_suite`)
    :param extra_agents: agent paths (run or agent folders, model .zip) beside the suite's own
    :param root: folder the suite's relative agent paths are read from (the project root)
    :param progress: callback(done, total) per finished episode, or None
    :param optimal_cache: folder for optimal-control solutions the shipped ones lack
    :param jobs: worker processes for missing solves (default: cores)
    :param solve_progress: show a progress bar while solving
    :param backend: "local" or "ray"
    :param address: a running Ray cluster (default: a local Ray)
    :param agent_algo: algorithm of bare SB3 .zip files among `extra_agents`
    :param agent_env_id: env id of bare SB3 .zip files among `extra_agents`
    :returns: the rows, traces, methods, optimal records, fronts and ladder rows

    With backend "ray" the episodes and the missing solves are Ray tasks (`distributed.ray_map`;
    `address`: a running cluster, default a local Ray); the result is the same as the local run's."""
    import torch

    # One torch thread: a 128x128 MLP predicts 40x faster on this 2-core machine than with two
    # threads that contend with anything else running (measured 0.18 s vs 8 s per episode).
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        methods = methods_for(suite, extra_agents, root, algo=agent_algo, env_id=agent_env_id)
        return _run_suite(suite, methods, progress, optimal_cache, jobs, solve_progress, backend, address)
    finally:
        torch.set_num_threads(threads)


def _row(method, scenario, ref, seed, ep, metrics):
    row = {"method": method.name, "kind": method.kind, "env_id": method.env_id, "scenario": scenario,
           "reference": ref.label,
           "frequency_hz": float(ref.spec["frequency_hz"]) if ref.kind == "sine" else None,
           "seed": seed, "training_seed": method.training_seed, "steps": ep.steps}
    row.update(metrics)
    return row


def _trace(ep):
    return {"time_s": ep.time_s.tolist(), "reference_rad": ep.reference_rad.tolist(),
            "link_angle_rad": ep.link_angle_rad.tolist(),
            "stiffness_nm_per_rad": ep.info["stiffness_nm_per_rad"].tolist(),
            "power_w": (ep.info["motion_energy_j"] / ep.period_s).tolist()}


def _scenario_batch(method, scenario, refs, seeds, episode_steps):
    """Every (reference, seed) episode of one method in one scenario as copies of one batch
    (`evaluation_batch.run_batch`): [(row, traces if it is the report's example case, else None)]."""
    return [(_row(method, scenario, ref, seed, ep, metrics), _trace(ep) if is_trace_case(scenario, ref, seed) else None)
            for ref, seed, ep, metrics in method_metrics(method, refs, seeds, episode_steps, {"scenario": scenario})]


def _run_suite(suite, methods, progress, optimal_cache, jobs, solve_progress, backend, address):
    refs, seeds, steps = list(suite.references), list(suite.seeds), suite.episode_steps
    tasks = [(method, scenario, refs, seeds, steps) for method in methods if method.kind != OPTIMAL
             for scenario in suite.scenarios]
    if backend == "ray":
        from ..distributed import ray_map

        batches = ray_map(_scenario_batch, tasks, address=address, desc="batches", progress=progress is not None)
    else:
        batches = []
        for task in tasks:
            batches.append(_scenario_batch(*task))
            if progress is not None:
                progress(len(batches), len(tasks))
    results = [episode for batch in batches for episode in batch]
    rows, traces = [], {}
    for row, trace in results:
        rows.append(row)
        if trace is not None:
            traces[row["method"]] = trace
    result = SuiteResult(rows, traces, methods)
    lad = [(*task, suite.episode_steps) for task in ladder_tasks(suite, methods)]
    if lad and backend == "ray":
        from ..distributed import ray_map

        ladder_batches = ray_map(ladder_batch, lad, address=address, desc="ladders", progress=progress is not None)
    else:
        ladder_batches = [ladder_batch(*task) for task in lad]
    result.ladders = [row for batch in ladder_batches for row in batch]
    optimal = [m for m in methods if m.kind == OPTIMAL]
    if optimal:
        _run_optimal(suite, optimal[0], result, optimal_cache, jobs, solve_progress, backend, address)
        result.optimum_points = _add_energy_multiples(result.rows, result.fronts)
    annotate(result.rows, suite)
    annotate(result.ladders, suite)
    return result


def rms_error_by_episode(rows: Sequence[Row], method: str) -> dict[tuple[str, str, int], float]:
    """{(scenario, reference label, seed): RMS error [deg]} of `method`'s episodes (the optimal method's
    tolerance table, `optimal.batch.suite_problems`)."""
    return {(r["scenario"], r["reference"], r["seed"]): r["rms_error_deg"] for r in by(rows, method=method)}


def optimal_problems(suite: Suite) -> list:
    """[(purpose, problem)] of the suite's optimal method (`optimal.batch.suite_problems`), the
    tolerances measured on its tolerance baseline's episodes, which this runs (seconds)."""
    from ..optimal.batch import suite_problems

    assert suite.optimal is not None, "optimal_problems: the suite names no optimal method"
    tolerance = suite.optimal.tolerance
    # the tolerances come from the episodes alone
    rows = run_suite(suite.replace(baselines=[tolerance], agents=[], ladders=None)).rows
    return suite_problems(suite, rms_error_by_episode(rows, tolerance))


def _problem_reference(reference: dict[str, Any]) -> str:
    """A reference as the optimal problems hold it (`optimal.batch.problem_reference`), as canonical JSON."""
    from ..optimal.batch import problem_reference

    return json.dumps(problem_reference(reference), sort_keys=True)


def _run_optimal(suite, method, result, optimal_cache, jobs, solve_progress, backend="local", address=None):
    """Replay the optimal solution of every episode (solving the missing ones) and of every front point."""
    from ..optimal import cache
    from ..optimal.batch import least_energy_found, solve_all, suite_problems
    from ..optimal.replay import replay_many

    problems = suite_problems(suite, rms_error_by_episode(result.rows, suite.optimal.tolerance))
    folder = optimal_cache if optimal_cache is not None else cache.default_cache_dir()
    solutions = solve_all([p for _, p in problems], folder, jobs=jobs, progress=solve_progress, backend=backend,
                          address=address)
    # a bound's least energy found: its own solve or that of a tighter bound on the same episode
    chosen = least_energy_found([p for _, p in problems], solutions)
    # a problem's reference is the suite's without its `name` (a label, no part of the problem): an IID draw's
    # label ("iid 01: sine 3.1 Hz") is found through the reference itself
    refs = {_problem_reference(ref.as_dict()): ref for ref in suite.references}
    keys = sorted({cache.problem_key(p) for _, p in problems} | set(chosen.values()))
    replays = dict(zip(keys, replay_many([solutions[k] for k in keys])))  # every replay as batches
    for purpose, prob in problems:
        key = cache.problem_key(prob)
        sol = solutions[key]
        ep, metrics = replays[key]
        spec = refs[_problem_reference(prob["reference"])]
        label = spec.label
        scenario, seed = prob["env_kwargs"]["scenario"], prob["seed"]
        record = {"purpose": purpose, "scenario": scenario, "reference": label, "seed": seed,
                  "tolerance_rms_deg": prob["tracking"]["rms_deg"], "solver_status": sol.solver_status,
                  "converged": sol.converged, "start": sol.start, "solve_time_s": sol.solve_time_s,
                  "optimizer_energy_j": sol.total_energy_j, "replay_energy_j": metrics["total_energy_j"],
                  "replay_rms_error_deg": metrics["rms_error_deg"], "replay_terminated": metrics["terminated"],
                  "attempts": sol.attempts}
        if chosen[key] != key:  # the record stays its own solve's; what the report shows is the better one
            better = solutions[chosen[key]]
            ep, metrics = replays[chosen[key]]
            record["reported"] = {"from_rms_deg": better.problem["tracking"]["rms_deg"],
                                  "converged": better.converged, "optimizer_energy_j": better.total_energy_j,
                                  "replay_energy_j": metrics["total_energy_j"],
                                  "replay_rms_error_deg": metrics["rms_error_deg"],
                                  "replay_terminated": metrics["terminated"]}
        if purpose == "front":
            result.fronts.append(record)
            continue
        result.optimal.append(record)
        result.rows.append(_row(method, scenario, spec, seed, ep, metrics))
        if is_trace_case(scenario, spec, seed):
            result.traces[method.name] = _trace(ep)


def _add_energy_multiples(rows, fronts) -> dict:
    """energy_x_optimal: each episode's total energy over the least energy at its own RMS error on the
    episode's front (the optimum's solves through `optimal_report.optimum_points`, as the verdicts place a
    method), and optimum_position: where that error lies on the front. None where the episode has no
    optimum, or where the method tracks better than every solved point (never a looser optimum).
    Returns those optimum points (`SuiteResult.optimum_points`)."""
    from ..optimal.front import RMS_MATCH_REL, TIGHTER, least_energy_through
    from .optimal_report import optimum_points

    points = optimum_points(rows, fronts)
    for r in rows:
        episode = points.get((r["scenario"], r["reference"], r["seed"]))
        r["energy_x_optimal"], r["optimum_position"] = None, None
        if not episode or not np.isfinite(r["rms_error_deg"]):
            continue
        e_star, position = least_energy_through(episode, r["rms_error_deg"] * (1.0 + RMS_MATCH_REL))
        r["optimum_position"] = position
        if position != TIGHTER:  # E* > 0: the front floors its energies at ENERGY_FLOOR_J
            r["energy_x_optimal"] = r["total_energy_j"] / e_star
    return points


def by(rows: Sequence[Row], **match: Any) -> list[Row]:
    return [r for r in rows if all(r[k] == v for k, v in match.items())]


def column(rows: Sequence[Row], key: str) -> np.ndarray:
    return np.array([r[key] for r in rows], dtype=float)
