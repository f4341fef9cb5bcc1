"""The README's tables: shipped energy, stage_ipm at the default barrier and at mu X, from the result files.

    python studies/barrier_start/table.py benchmarks/results/bench_optimal_shipped_sample24.json \
        studies/barrier_start/results_sample24_mu100.jsonl
    python studies/barrier_start/table.py - studies/barrier_start/results_v2_sample12_mu100.jsonl

The first file is `benchmarks/bench_optimal_shipped.py`'s output (the default barrier, mu 0.1, from the
same starts); "-" where the shipped solutions are themselves stage_ipm's at the default barrier.
"""

from __future__ import annotations

import json
import sys

from vts_rl.benchmark.markdown import table


def fmt(x: float) -> str:
    return f"{x:.5g}"


def main() -> None:
    default_path, barrier_path = sys.argv[1], sys.argv[2]
    default = ({} if default_path == "-" else
               {r["key"]: r for r in json.load(open(default_path))["rows"]})
    rows, lower, higher = [], 0, 0
    for line in open(barrier_path):
        r = json.loads(line)
        d = default.get(r["key"])
        if d is None and r["shipped_solver"] != "stage_ipm":  # no default-barrier stage_ipm answer to compare
            rows.append([r["key"][:8], r["scenario"], r["reference"], fmt(r["tracking"]["rms_deg"]),
                         r["shipped_solver"], fmt(r["shipped_energy_j"]), "-", fmt(r["energy_j"]), "-",
                         f"{min(r['shipped_energy_j'], r['energy_j']) / r['shipped_energy_j'] - 1.0:+.4f}"])
            continue
        base = d["energy_j"] if d else r["shipped_energy_j"]
        base_ok = d["converged"] if d else r["shipped_converged"]
        both = base_ok and r["converged"]
        rel = r["energy_j"] / base - 1.0 if base > 1e-6 else float("nan")
        if both and rel < -1e-3:
            lower += 1
        elif both and rel > 1e-3:
            higher += 1
        rows.append([r["key"][:8], r["scenario"], r["reference"], fmt(r["tracking"]["rms_deg"]),
                     r["shipped_solver"], fmt(r["shipped_energy_j"]), fmt(base) + ("" if base_ok else " (stopped)"),
                     fmt(r["energy_j"]) + ("" if r["converged"] else " (stopped)"),
                     "" if rel != rel else f"{rel:+.4f}",
                     f"{min(base, r['energy_j']) / r['shipped_energy_j'] - 1.0:+.4f}" if r["shipped_energy_j"] > 1e-6
                     else ""])
    mu = json.loads(open(barrier_path).readline())["mu_init"]
    print(table(["key", "scenario", "reference", "RMS bound [deg]", "shipped by", "shipped [J]",
                 "stage_ipm, mu 0.1 [J]", f"stage_ipm, mu {mu:g} [J]", f"mu {mu:g} / mu 0.1 - 1",
                 "best of both / shipped - 1"], rows))
    print(f"\nBoth stage_ipm answers converged and mu {mu:g} lower than mu 0.1 by more than 1e-3 relative: {lower}; "
          f"higher: {higher}; of {len(rows)} problems.")


if __name__ == "__main__":
    main()
