"""Re-solve shipped optimal-control problems with every start's barrier begun at another mu.

    OPENBLAS_NUM_THREADS=1 python studies/barrier_start/run.py --mu 100 --keys KEY1,KEY2 --out results_mu100.jsonl

Each problem is solved again by `stage_ipm` from the starts its shipped solution used, each start
renamed `with_barrier(start, mu)` (the control entry IF_NOT_CONVERGED kept), and one JSON line per
problem is appended to --out as it finishes: the shipped energy [J] and solver, the new energy, the
relative difference, convergence, the RMS error reached [deg], iterations and wall time [s] (one
process; the machine and its load are the reader's to note). Key prefixes are enough.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from vts_rl import optimal
from vts_rl.optimal import cache
from vts_rl.optimal.starts import IF_NOT_CONVERGED, solution_key, with_barrier


def shipped(prefix: str) -> tuple[str, optimal.OptimalSolution]:
    paths = sorted(cache.SHIPPED.glob(f"*/{prefix}*.npz"))
    if len(paths) != 1:
        raise SystemExit(f"run.py: --keys: {prefix!r} names {len(paths)} shipped solutions, not one")
    return paths[0].stem, cache.load(paths[0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mu", type=float, required=True, help="the barrier's first value (scaled units)")
    parser.add_argument("--keys", required=True, help="comma-separated shipped problem keys (or prefixes)")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    problems = [shipped(prefix) for prefix in args.keys.split(",")]
    for key, old in problems:
        prob = cache.solve_arguments(old)
        starts = prob["starts"]
        prob["starts"] = [s if s == IF_NOT_CONVERGED else with_barrier(s, args.mu) for s in starts]
        needed = {k: shipped(k)[1] for k in (solution_key(s) for s in starts) if k}
        t0 = time.perf_counter()
        new = optimal.solve(**prob, start_solutions=needed, method="stage_ipm")
        row = {"key": key, "mu_init": args.mu, "scenario": prob["env_kwargs"].get("scenario", "nominal"),
               "reference": prob["reference"].get("kind"), "tracking": prob["tracking"],
               "shipped_energy_j": old.total_energy_j, "shipped_converged": old.converged,
               "shipped_solver": old.attempts[0].get("solver", "ipopt"), "energy_j": new.total_energy_j,
               "relative_difference": new.total_energy_j / old.total_energy_j - 1.0, "converged": new.converged,
               "rms_error_deg": new.rms_error_deg, "iterations": sum(a["iterations"] for a in new.attempts),
               "solve_time_s": time.perf_counter() - t0}
        print(json.dumps(row), flush=True)
        with Path(args.out).open("a") as out:
            out.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    main()
