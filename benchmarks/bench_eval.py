"""Evaluation speed: reports, one agent's row, and batched agent throughput against SB3's predict.

Run: python benchmarks/bench_eval.py [--quick] [--busy] [--json benchmarks/results/bench_eval.json]

Measured in one run, on this machine (the printout and the JSON say its cores):
- wall time of the v2 report (`vts-rl benchmark --suite configs/benchmark_v2.yaml`), of the v1 report
  (`--suite configs/benchmark_suite.yaml`) and of one agent's v2 row (`vts-rl evaluate agents/ppo_stiffness`),
  each a fresh process as a user runs it (imports, compilation from numba's cache, report writing);
- agent env-steps/s of batched evaluation (`evaluation_batch.run_batch`, the compiled actor) at N = 8 x the v2
  suite's references copies (304 under protocol v3: 38 references x 8 seeds, 1000 steps) for an MLP of
  64x64 (an untrained SB3 PPO: the cost does not depend on the weights) and of 128x128 (the shipped
  ppo_stiffness), against the same agent through SB3's `predict` at batch size 1 in a single env
  (`evaluation.run_episode`, the path the benchmark took before);
  the ratio is taken within the run.
With --busy every figure is taken twice: on the quiet machine and beside one CPU-bound process (a niced
busy loop this script starts), as users run it beside training, IPOPT or Ray.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REPORTS = {
    "v2_report": ["benchmark", "--suite", "configs/benchmark_v2.yaml", "--quiet"],
    "v1_report": ["benchmark", "--suite", "configs/benchmark_suite.yaml", "--quiet"],
    "one_agent_v2_row": ["evaluate", "agents/ppo_stiffness", "--suite", "configs/benchmark_v2.yaml"],
}


@contextmanager
def competitor(on: bool):
    """One CPU-bound process (nice 10) for the duration, or nothing."""
    if not on:
        yield
        return
    proc = subprocess.Popen(["nice", "-n", "10", sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.5)
        yield
    finally:
        proc.kill()
        proc.wait()


def command_wall_s(name: str, argv: list[str]) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        out = ["--out", str(Path(tmp) / "report")] if argv[0] == "benchmark" else []
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "vts_rl.cli", *argv, *out], cwd=ROOT, check=True,
                       stdout=subprocess.DEVNULL)
        return time.perf_counter() - t0


def throughput(quick: bool) -> dict:
    """Agent env-steps/s: batched (compiled actor) at N = 8 x the v2 references and SB3 predict at batch size 1."""
    import gymnasium as gym
    import torch

    import vts_rl  # noqa: F401  (registers the ids)
    from vts_rl.agents import AgentPolicy, load_agent
    from vts_rl.benchmark.suite import load_suite
    from vts_rl.evaluation import run_episode
    from vts_rl.evaluation_batch import run_batch

    torch.set_num_threads(1)
    from stable_baselines3 import PPO

    env_id = "vts_rl/VTSStiffness-v0"
    shipped = load_agent(ROOT / "agents" / "ppo_stiffness")  # first: it pins MKL before torch computes
    small = AgentPolicy("mlp64", PPO("MlpPolicy", gym.make(env_id), policy_kwargs={"net_arch": [64, 64]}, seed=0,
                                     device="cpu"), env_id=env_id, algo="ppo")
    agents = {"mlp_64x64": small, "mlp_128x128 (ppo_stiffness)": shipped}
    refs = load_suite(ROOT / "configs" / "benchmark_v2.yaml").reference_specs()
    seeds = 8
    pairs = [(r, s) for r in refs for s in range(seeds)]
    steps = 200 if quick else 1000
    out = {}
    for name, agent in agents.items():
        policy = agent.batch_policy()
        run_batch(env_id, [r for r, _ in pairs[:2]], [0, 1], lambda env: policy, 5)  # compile
        t0 = time.perf_counter()
        run_batch(env_id, [r for r, _ in pairs], [s for _, s in pairs], lambda env: policy, steps)
        batched = len(pairs) * steps / (time.perf_counter() - t0)
        single_steps = 0
        t0 = time.perf_counter()
        for ref, seed in pairs[: (1 if quick else 3)]:
            env = gym.make(env_id, reference=ref, max_episode_steps=steps)
            single_steps += run_episode(env, agent, seed=seed).steps
            env.close()
        single = single_steps / (time.perf_counter() - t0)
        out[name] = {"copies": len(pairs), "steps": steps, "batched_steps_per_s": batched,
                     "predict_batch1_steps_per_s": single, "ratio": batched / single}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="throughput only, on 200-step episodes (a smoke run)")
    parser.add_argument("--busy", action="store_true", help="also measure beside one CPU-bound process")
    parser.add_argument("--json", type=Path, default=ROOT / "benchmarks" / "results" / "bench_eval.json")
    args = parser.parse_args()
    results: dict = {}
    for load in (["quiet", "busy"] if args.busy else ["quiet"]):
        with competitor(load == "busy"):
            part: dict = {"throughput": throughput(args.quick)}
            for name, t in part["throughput"].items():
                print(f"[{load}] {name}: batched N={t['copies']} {t['batched_steps_per_s']:,.0f} agent env-steps/s, "
                      f"SB3 predict batch 1 {t['predict_batch1_steps_per_s']:,.0f}: {t['ratio']:.1f}x")
            if not args.quick:
                for name, argv in REPORTS.items():
                    part[name + "_wall_s"] = command_wall_s(name, argv)
                    print(f"[{load}] {name}: {part[name + '_wall_s']:.1f} s  (vts-rl {' '.join(argv)})")
        results[load] = part
    meta = {"cpu_count": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform(),
            "command": "python benchmarks/bench_eval.py" + (" --quick" if args.quick else "")
            + (" --busy" if args.busy else "")}
    args.json.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.json.with_suffix(".json.tmp")
    tmp.write_text(json.dumps({"meta": meta, **results}, indent=1) + "\n")
    tmp.replace(args.json)
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
