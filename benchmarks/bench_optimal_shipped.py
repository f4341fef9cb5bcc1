"""Re-solve shipped optimal-control problems with `stage_ipm` and compare with the shipped IPOPT answers.

    python benchmarks/bench_optimal_shipped.py --sample 12          # a stratified sample (scenario, bound)
    python benchmarks/bench_optimal_shipped.py --keys KEY1,KEY2     # given problems
    python benchmarks/bench_optimal_shipped.py --all                # all of them (hours)
    python benchmarks/bench_optimal_shipped.py --keys KEY --compare-ipopt   # both solvers in the same run

Per problem: the shipped energy (IPOPT, formulation 2) and its solve time on the campaign machine, the
new energy, the relative difference (negative: the new solve found a lower local optimum), whether
both converged, the new solve time on this machine (all starts, one process) and the replayed energy
of the new solution. The shipped solve times come from their records; the ratio of medians is
therefore across machines and loads (the campaign ran 2 jobs on 2 cores), which the printout says.
Writes the rows to bench_optimal_shipped.json (or --json PATH), one line per problem as it finishes.
With --compare-ipopt each problem is also solved by IPOPT (`method="ipopt"`, building its problem
included) in the same run, and the ratio of the two wall times is reported: the speed-up on this
machine, not across machines.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from vts_rl import optimal
from vts_rl.optimal import cache
from vts_rl.optimal.starts import solution_key


def shipped() -> dict[str, optimal.OptimalSolution]:
    return {path.stem: cache.load(path) for path in sorted(cache.SHIPPED.glob("*/*.npz"))}


def sample(solutions: dict[str, optimal.OptimalSolution], n: int) -> list[str]:
    """n keys spread over scenarios and bound kinds (episode bound vs front point), fixed order."""
    groups: dict[tuple, list[str]] = {}
    for key, sol in solutions.items():
        pr = sol.problem
        front = any(solution_key(s) for s in (pr.get("starts") or []))
        groups.setdefault((pr["env_kwargs"].get("scenario", "nominal"), front), []).append(key)
    picks: list[str] = []
    while len(picks) < n and any(groups.values()):
        for name in sorted(groups):
            if groups[name] and len(picks) < n:
                picks.append(groups[name].pop(0))
    return picks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=8)
    parser.add_argument("--keys", default=None)
    parser.add_argument("--all", action="store_true")
    parser.add_argument("--compare-ipopt", action="store_true")
    parser.add_argument("--json", default=str(Path(__file__).with_name("bench_optimal_shipped.json")))
    args = parser.parse_args()
    solutions = shipped()
    keys = sorted(solutions) if args.all else args.keys.split(",") if args.keys else sample(solutions, args.sample)
    rows = []
    for key in keys:
        old = solutions[key]
        prob = cache.solve_arguments(old)
        needed = {k: solutions[k] for k in (solution_key(s) for s in prob["starts"]) if k}
        t0 = time.perf_counter()
        new = optimal.solve(**prob, start_solutions=needed, method="stage_ipm")
        seconds = time.perf_counter() - t0
        _, metrics = optimal.replay(new)
        row = {"key": key, "scenario": prob["env_kwargs"].get("scenario", "nominal"),
               "reference": prob["reference"].get("kind"), "tracking": prob["tracking"],
               "shipped_energy_j": old.total_energy_j, "shipped_converged": old.converged,
               "shipped_solve_time_s": old.solve_time_s, "energy_j": new.total_energy_j,
               "relative_difference": (new.total_energy_j - old.total_energy_j) / old.total_energy_j,
               "converged": new.converged, "status": new.solver_status, "solve_time_s": seconds,
               "iterations": sum(a["iterations"] for a in new.attempts), "rms_error_deg": new.rms_error_deg,
               "replayed_energy_j": metrics["total_energy_j"], "replayed_rms_error_deg": metrics["rms_error_deg"],
               "replay_terminated": bool(metrics["terminated"])}
        if args.compare_ipopt:
            t0 = time.perf_counter()
            ref = optimal.solve(**prob, start_solutions=needed, method="ipopt")
            row.update(ipopt_energy_j=ref.total_energy_j, ipopt_converged=ref.converged,
                       ipopt_solve_time_s=time.perf_counter() - t0,
                       speedup=(time.perf_counter() - t0) / seconds)
        rows.append(row)
        print(json.dumps(row), flush=True)
    times = np.array([r["solve_time_s"] for r in rows])
    old_times = np.array([r["shipped_solve_time_s"] for r in rows])
    both = [r for r in rows if r["converged"] and r["shipped_converged"]]
    diffs = np.array([r["relative_difference"] for r in both])
    summary = {"problems": len(rows), "converged": sum(r["converged"] for r in rows),
               "median_solve_time_s": float(np.median(times)), "p99_solve_time_s": float(np.percentile(times, 99)),
               "shipped_median_solve_time_s": float(np.median(old_times)),
               "max_relative_difference_both_converged": float(diffs.max()) if len(diffs) else None,
               "min_relative_difference_both_converged": float(diffs.min()) if len(diffs) else None,
               "note": "shipped times: campaign machine, 2 jobs on 2 cores; new times: this machine, one process"}
    print(json.dumps(summary, indent=1))
    Path(args.json).write_text(json.dumps({"rows": rows, "summary": summary}, indent=1) + "\n")


if __name__ == "__main__":
    main()
