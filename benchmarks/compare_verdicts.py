"""Two reports' distances to the optimum side by side, as a markdown table (per method group, all cases).

    python benchmarks/compare_verdicts.py OLD/results.json NEW/results.json

e.g. docs/optimal.md's table: the docs/benchmark_optimal/results.json of commit f140f34 (the optimum at the
antiresonance law's error only) against the one with fronts on every episode.
"""

from __future__ import annotations

import json
import sys


def _cell(value) -> str:
    return "-" if value is None or value[0] is None else f"{value[0]:.3g} [{value[1]:.3g}, {value[2]:.3g}]"


def main(old_path: str, new_path: str) -> None:
    old, new = (json.load(open(p)) for p in (old_path, new_path))
    groups = {v["group"]: v["all"] for v in old["verdicts"]}
    after = {v["group"]: v["all"] for v in new["verdicts"]}
    print("| method | x optimal, old (IQM [95 % CI], cases) | x optimal, fronts | score, old | score, fronts "
          "| tracks better than the optimum, old / fronts |")
    print("| --- | --- | --- | --- | --- | --- |")
    for group, a in groups.items():
        b = after.get(group, {})
        better = [len(x.get("tracks_better_than_optimum") or []) for x in (a, b)]
        print(f"| {group} | {_cell(a.get('iqm_x_optimal'))} ({a.get('x_optimal_cases')}) "
              f"| {_cell(b.get('iqm_x_optimal'))} ({b.get('x_optimal_cases')}) "
              f"| {_cell(a.get('iqm_normalized_score'))} ({a.get('score_cases')}) "
              f"| {_cell(b.get('iqm_normalized_score'))} ({b.get('score_cases')}) "
              f"| {better[0]} / {better[1]} |")


if __name__ == "__main__":
    main(*sys.argv[1:3])
