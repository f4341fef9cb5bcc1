"""Against the shipped IPOPT solutions, per barrier: which of the sample's problems stage_ipm answers within
1e-3 (relative) of them or lower, converged (issue 31's "same answers" target). The problems: those
shipped by IPOPT, converged, above 1e-6 J (the ~0 J noise sine left out, as in README.md).

    python studies/barrier_start/compare.py benchmarks/results/bench_optimal_shipped_sample24_acceptable.json \\
        1=studies/barrier_start/results_sample24_mu1.jsonl 10=studies/barrier_start/results_sample24_mu10.jsonl \\
        100=studies/barrier_start/results_sample24_mu100.jsonl
"""

from __future__ import annotations

import argparse
import json

TOLERANCE = 1e-3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("default", help="bench_optimal_shipped.py's JSON: the default barrier (mu 0.1)")
    parser.add_argument("runs", nargs="+", help="MU=run.py's JSONL, one per barrier")
    args = parser.parse_args()
    rows = {"0.1": {r["key"]: r for r in json.load(open(args.default))["rows"]}}
    shipped = {}
    for spec in args.runs:
        mu, path = spec.split("=", 1)
        rows[mu] = {}
        for line in open(path):
            r = json.loads(line)
            rows[mu][r["key"]] = r
            shipped[r["key"]] = (r["shipped_energy_j"], r["shipped_converged"], r["shipped_solver"])
    mus = list(rows)
    print("| key | shipped [J] | " + " | ".join(f"mu {m}" for m in mus) + " |")
    print("|---|---|" + "---|" * len(mus))
    met = dict.fromkeys(mus, 0)
    best = n = 0
    for key, (energy, converged, solver) in shipped.items():
        if solver != "ipopt" or not converged or energy < 1e-6 or not all(key in rows[m] for m in mus):
            continue
        n += 1
        cells, any_met = [], False
        for m in mus:
            r = rows[m][key]
            rel = r["energy_j"] / energy - 1.0
            ok = bool(r["converged"]) and rel <= TOLERANCE
            met[m] += ok
            any_met |= ok
            cells.append(f"{rel:+.1e}" + (" (met)" if ok else "") + ("" if r["converged"] else " not converged"))
        best += any_met
        print(f"| {key[:8]} | {energy:.5g} | " + " | ".join(cells) + " |")
    print(f"\nwithin {TOLERANCE:g} or lower, converged, of {n}: " + ", ".join(f"mu {m} {met[m]}" for m in mus)
          + f"; the best of all {best}")


if __name__ == "__main__":
    main()
