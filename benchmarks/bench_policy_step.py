"""Compute time per control step of learned agents, against the MPC baseline's solve in the same run.

    python benchmarks/bench_policy_step.py              # agents/bc_vts, agents/ppo_stiffness; quiet, one busy core
    python benchmarks/bench_policy_step.py --agents agents/bc_vts --steps 300 --no-busy

The agents-with-preview issue asks for a learned agent "at < 1 ms per control step" beside the MPC. Per
agent: one live episode (bench_mpc.py's 2 Hz, 10 deg sine, nominal plant, seed 0, the first `--steps`
steps) in its own env id, one process with one thread each for numba, BLAS and torch; the wall time of
each `predict` on one observation (what a controller on the hardware calls once per period: observation
normalization and the actor). The reference in the same run: `bench_mpc.measure` of `--mpc` (its solve per
step, and the feedback-linearization law's whole step); the printout gives the ratio of medians to the MPC
beside the absolute numbers. Writes the rows to benchmarks/results/bench_policy_step.json (or --json PATH).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

for _key in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_key, "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_mpc import REFERENCE, _TimedPolicy, measure, under_loads  # noqa: E402

from vts_rl.agents import load_agent  # noqa: E402
from vts_rl.evaluation import run_episode  # noqa: E402


def agent_step(path: str, steps: int) -> dict:
    """Median, 99th percentile and max wall time [ms] of one agent's predict per control step."""
    policy = load_agent(path)
    env = gym.make(policy.env_id, reference=REFERENCE)
    timed = _TimedPolicy(policy)
    run_episode(env, timed, seed=0, max_steps=steps)
    env.close()
    t = 1e3 * np.array(timed.times[1:])  # the first call builds lazily what later ones reuse
    return {"agent": path, "env_id": policy.env_id, "steps": len(t), "median_ms": float(np.median(t)),
            "p99_ms": float(np.percentile(t, 99)), "max_ms": float(t.max())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", default="agents/bc_vts,agents/ppo_stiffness")
    parser.add_argument("--mpc", default="mpc_h0.25", help="the MPC baseline timed in the same run")
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--no-busy", action="store_true", help="only the quiet measurement")
    parser.add_argument("--json", default="benchmarks/results/bench_policy_step.json")
    args = parser.parse_args()
    torch.set_num_threads(1)
    rows = []
    for load in under_loads(args.no_busy):
        mpc = measure(args.mpc, args.steps)
        for path in args.agents.split(","):
            row = {"load": load, **agent_step(path, args.steps), "mpc": args.mpc, "mpc_median_ms": mpc["median_ms"],
                   "law_step_median_ms": mpc["law_step_median_ms"]}
            row["ratio_to_mpc"] = row["median_ms"] / mpc["median_ms"]
            rows.append(row)
            print(f"{load:14} {path:24} median {row['median_ms']:.3f} ms  p99 {row['p99_ms']:.3f} ms  "
                  f"max {row['max_ms']:.3f} ms  ({args.mpc} {mpc['median_ms']:.2f} ms: {row['ratio_to_mpc']:.3f}x; "
                  f"law step {mpc['law_step_median_ms']:.3f} ms)", flush=True)
    with open(args.json, "w") as fh:
        json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
