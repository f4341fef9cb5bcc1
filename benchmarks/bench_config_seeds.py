"""Quick-suite score of configs over training seeds: a tuning study's winner against its base config.

    python benchmarks/bench_config_seeds.py configs/sac_stiffness.yaml runs/tune_sac_stiffness/best_config.yaml \
        --seeds 1,2 --timesteps 300000 --check-freq 100000 --json benchmarks/results/sac_stiffness_seeds.json

A study picks its best trial on one training seed; this trains each config with other seeds under the
same budget and checks as the study (`tune.run_trial`, the quick suite by default) and reports every
check's score (energy ratio to the law, times the squared RMS ratio where tracking is worse), the
energy and RMS ratios and the training wall time, so a choice is kept only if it holds on seeds it was
not chosen on. Wall times are for comparison within one run (same machine, same load).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from vts_rl.training import load_config
from vts_rl.training.quick_suite import load_quick_suite
from vts_rl.training.tune import run_trial


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("configs", nargs="+", help="training configs (YAML)")
    parser.add_argument("--seeds", default="1,2", help="comma-separated training seeds")
    parser.add_argument("--timesteps", type=int, required=True, help="training budget per run")
    parser.add_argument("--check-freq", type=int, default=100_000, help="timesteps between quick-suite checks")
    parser.add_argument("--suite", default=None, help="suite of the checks (default: the quick suite)")
    parser.add_argument("--json", required=True, help="where the figures go")
    args = parser.parse_args()
    suite = load_quick_suite(args.suite) if args.suite else None
    rows = []
    for path in args.configs:
        for seed in (int(s) for s in args.seeds.split(",")):
            config = load_config(path, [f"total_timesteps={args.timesteps}", f"seed={seed}"])
            with tempfile.TemporaryDirectory() as tmp:
                checks = run_trial(config, Path(tmp), args.check_freq, suite, lambda check: True)
            last = checks[-1]
            rows.append({"config": path, "seed": seed, "checks": [c.as_dict() for c in checks]})
            print(f"{path:50s} seed {seed}: score {last.score:9.4f}  energy x {last.energy_ratio:6.3f}  "
                  f"RMS x {last.rms_ratio:6.3f}  train {last.train_wall_s:7.1f} s", flush=True)
    Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")
    print(args.json)


if __name__ == "__main__":
    main()
