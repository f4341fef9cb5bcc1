"""Time to target: wall time until an agent beats the antiresonance law on the quick suite.

Run: python benchmarks/bench_training.py [--config configs/ppo_stiffness.yaml] [--set KEY=VALUE ...]
         [--numba-threads N] [--budget-s 600] [--check-freq 100000] [--json PATH]

Trains the config from its seed (`--set` overrides keys as `vts-rl train` does) and checks the live
model every `--check-freq` timesteps on the quick suite (`vts_rl.training.quick_suite`: nominal,
seed 0, ten references, through the benchmark's own episode loop). Target: less mean energy than
feedback linearization + the antiresonance law at no worse mean RMS error. The reported time is
training wall time to the first check that meets it (the checks themselves left out, listed
separately), or "not reached" within --budget-s. The model at that check is saved and scored again
by `vts-rl benchmark`'s code from the saved files (the numbers must agree).

Beside it, in the same process: training steps/s of the same config on gymnasium's Pendulum-v1
(SB3's DummyVecEnv, same algorithm, model_kwargs and n_envs) as the reference for the ratio.
Figures go to a JSON file beside the printout (default benchmarks/results/bench_training_LABEL.json);
`--summary` prints the Markdown table of every such file; `--summary --readme docs/training.md` writes it
into the README between its training-table markers.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def pendulum_steps_per_s(config: dict, timesteps: int) -> float:
    """Training steps/s of the config's algorithm and model_kwargs on Pendulum-v1 (DummyVecEnv)."""
    from stable_baselines3.common.env_util import make_vec_env

    from vts_rl.training.config import algo_class, build_model_kwargs

    kwargs = build_model_kwargs(config)
    kwargs.pop("action_noise", None)  # sized for the VTS action; Pendulum-v1 runs without it
    kwargs.pop("temporal_smoothness", None)  # SmoothPPO's penalty: plain PPO on Pendulum-v1
    model = algo_class(config["algo"])(env=make_vec_env("Pendulum-v1", n_envs=config["n_envs"], seed=0), seed=0,
                                        device="cpu", verbose=0, **kwargs)
    return timed_learn(model, config, timesteps)


def vts_steps_per_s(config: dict, timesteps: int) -> float:
    """Training steps/s of the config on its own env (native VecEnv), after the warm-up."""
    from vts_rl.training.runner import make_envs, new_model

    env, _ = make_envs(config, config["seed"])
    return timed_learn(new_model(config, env), config, timesteps)


def timed_learn(model, config: dict, timesteps: int) -> float:
    """Steps/s of `model.learn(timesteps)` after a warm-up of one rollout (PPO) or the learning start
    (off-policy): compilation, allocation and the fast pre-training steps are left out."""
    warm = max(config["model_kwargs"].get("n_steps", 1) * config["n_envs"],
               config["model_kwargs"].get("learning_starts", 0) + config["n_envs"])
    model.learn(warm)
    t0 = time.perf_counter()
    model.learn(timesteps, reset_num_timesteps=False)
    return timesteps / (time.perf_counter() - t0)


def time_to_target(config: dict, budget_s: float, check_freq: int, save_dir: Path):
    """Train until the quick-suite target is met or the budget is spent; returns (checks, reached)."""
    from stable_baselines3.common.utils import set_random_seed

    from vts_rl.training.quick_suite import quick_suite_callback
    from vts_rl.training.runner import make_envs, new_model

    set_random_seed(config["seed"])
    env, _ = make_envs(config, config["seed"])
    model = new_model(config, env)
    reached = []

    def on_check(check):
        print(f"  {check.timesteps:>10,d} steps  {check.train_wall_s:7.1f} s  energy x{check.energy_ratio:.3f}  "
              f"RMS x{check.rms_ratio:.3f}  {'MET' if check.met else ''}", flush=True)
        if check.met and not reached:
            model.save(save_dir / "final_model.zip")
            if hasattr(env, "obs_rms"):
                env.save(str(save_dir / "vecnormalize.pkl"))
            reached.append(check)
        return check.train_wall_s < budget_s

    callback = quick_suite_callback(config["env_id"], check_freq, stop_on_target=True, on_check=on_check)
    model.learn(config["total_timesteps"], callback=callback)
    return callback.checks, (reached[0] if reached else None)


def confirm(save_dir: Path, config: dict) -> dict:
    """The saved model scored by the benchmark's code (run_suite on the quick suite)."""
    import yaml

    from vts_rl.benchmark.run import run_suite
    from vts_rl.training.quick_suite import load_quick_suite

    (save_dir / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    suite = {**load_quick_suite(), "baselines": ["antiresonance"]}
    rows = run_suite(suite, extra_agents=[str(save_dir)]).rows
    agent = [r for r in rows if r["kind"] == "agent"]
    law = [r for r in rows if r["method"] == "antiresonance"]
    return {"energy_j": float(np.mean([r["total_energy_j"] for r in agent])),
            "rms_deg": float(np.mean([r["rms_error_deg"] for r in agent])),
            "law_energy_j": float(np.mean([r["total_energy_j"] for r in law])),
            "law_rms_deg": float(np.mean([r["rms_error_deg"] for r in law]))}


def summary(folder: Path) -> str:
    """Markdown table of the bench_training_*.json files in folder, fastest first."""
    rows = [json.loads(p.read_text()) for p in sorted(folder.glob("bench_training_*.json"))
            if p.name != "bench_training_speed.json"]
    rows.sort(key=lambda r: (not r["reached"], r["time_to_target_s"] or float("inf")))
    lines = ["| configuration | overrides | torch / numba threads | check every | time to target | steps to target "
             "| train steps/s | Pendulum-v1 steps/s (same config) | ratio |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        checks = r["checks"]
        every = checks[0]["timesteps"] if checks else 0
        reached = f"{r['time_to_target_s']:.1f} s" if r["reached"] else f"not in {checks[-1]['train_wall_s']:.0f} s"
        steps = f"{r['steps_to_target']:,d}" if r["reached"] else f"({checks[-1]['timesteps']:,d} trained)"
        lines.append(f"| {r['config']} | {' '.join(r['overrides']) or '-'} | {r['meta']['torch_threads']} / "
                     f"{r['meta']['numba_threads']} | {every:,d} | {reached} | {steps} | "
                     f"{r['vts_train_steps_per_s']:,.0f} | {r['pendulum_train_steps_per_s']:,.0f} | "
                     f"{r['ratio_to_pendulum']:.2f} |")
    speed_file = folder / "bench_training_speed.json"
    if speed_file.exists():
        lines += ["", "Training speed alone (`--speed-only`, same process, same config on both envs):", "",
                  "| configuration | overrides | torch / numba threads | train steps/s | Pendulum-v1 steps/s | ratio |",
                  "|---|---|---|---|---|---|"]
        for r in sorted(json.loads(speed_file.read_text()), key=lambda r: -r["vts_train_steps_per_s"]):
            lines.append(f"| {r['config']} | {' '.join(r['overrides']) or '-'} | {r['torch_threads']} / "
                         f"{r['numba_threads']} | {r['vts_train_steps_per_s']:,.0f} | "
                         f"{r['pendulum_train_steps_per_s']:,.0f} | {r['ratio_to_pendulum']:.2f} |")
    return "\n".join(lines)


README_START = ("<!-- training table: generated by `python benchmarks/bench_training.py --summary --readme README.md`"
                " -->")
README_END = "<!-- end of training table -->"


def write_readme_table(readme: Path, table: str) -> None:
    """Replace the block between the README's training-table markers with `table`."""
    text = readme.read_text()
    if README_START not in text or README_END not in text:
        raise SystemExit(f"{readme}: no training-table markers")
    head, rest = text.split(README_START, 1)
    _, tail = rest.split(README_END, 1)
    tmp = readme.with_suffix(".md.tmp")
    tmp.write_text(head + README_START + "\n" + table + "\n" + README_END + tail)
    tmp.replace(readme)


def main():
    import sys

    if "--summary" in sys.argv:
        table = summary(ROOT / "benchmarks" / "results")
        print(table)
        if "--readme" in sys.argv:
            write_readme_table(Path(sys.argv[sys.argv.index("--readme") + 1]), table)
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", type=Path, default=ROOT / "configs" / "ppo_stiffness.yaml")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--numba-threads", type=int, default=None, help="default: numba's (the core count)")
    parser.add_argument("--budget-s", type=float, default=600.0, help="training wall time before giving up")
    parser.add_argument("--check-freq", type=int, default=100_000, help="timesteps between quick-suite checks")
    parser.add_argument("--speed-steps", type=int, default=32_768, help="timed steps on Pendulum-v1")
    parser.add_argument("--label", default=None, help="name of this configuration in the JSON file")
    parser.add_argument("--speed-only", action="store_true",
                        help="no time to target: training steps/s on the VTS env and on Pendulum-v1 only "
                             "(--speed-steps each), printed and appended to "
                             "benchmarks/results/bench_training_speed.json")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()

    import numba
    import torch

    from vts_rl.training import load_config

    if args.numba_threads:
        numba.set_num_threads(args.numba_threads)
    config = load_config(args.config, args.overrides)
    # as recorded in the JSON files: relative to the project, so the command reruns on any checkout
    result_config = str(args.config.relative_to(ROOT) if args.config.is_relative_to(ROOT) else args.config)
    torch.set_num_threads(config["torch_threads"])
    label = args.label or (args.config.stem + ("_" + "_".join(o.replace("=", "-") for o in args.overrides)
                                               if args.overrides else ""))
    out = args.json or ROOT / "benchmarks" / "results" / f"bench_training_{label}.json"
    print(f"{label}: {config['algo']} on {config['env_id']}, {config['n_envs']} envs, torch threads "
          f"{torch.get_num_threads()}, numba threads {numba.get_num_threads()}", flush=True)
    if args.speed_only:
        vts, pendulum = vts_steps_per_s(config, args.speed_steps), pendulum_steps_per_s(config, args.speed_steps)
        print(f"  {vts:,.0f} steps/s on {config['env_id']}, {pendulum:,.0f} on Pendulum-v1 "
              f"(ratio {vts / pendulum:.2f})")
        speed_file = args.json or ROOT / "benchmarks" / "results" / "bench_training_speed.json"
        rows = json.loads(speed_file.read_text()) if speed_file.exists() else []
        rows = [r for r in rows if r["label"] != label] + [{
            "label": label, "config": result_config, "overrides": args.overrides, "steps": args.speed_steps,
            "torch_threads": torch.get_num_threads(), "numba_threads": numba.get_num_threads(),
            "vts_train_steps_per_s": vts, "pendulum_train_steps_per_s": pendulum, "ratio_to_pendulum": vts / pendulum}]
        speed_file.parent.mkdir(parents=True, exist_ok=True)
        tmp_out = speed_file.with_suffix(".json.tmp")
        tmp_out.write_text(json.dumps(rows, indent=1) + "\n")
        tmp_out.replace(speed_file)
        return
    with tempfile.TemporaryDirectory() as tmp:
        checks, reached = time_to_target(config, args.budget_s, args.check_freq, Path(tmp))
        confirmed = confirm(Path(tmp), config) if reached else None
    last = checks[-1] if checks else None
    vts_rate = last.timesteps / last.train_wall_s if last else float("nan")
    pendulum = pendulum_steps_per_s(config, args.speed_steps)
    result = {
        "label": label,
        "config": result_config,
        "overrides": args.overrides, "target": "quick suite: mean energy < antiresonance law's at mean RMS <= law's",
        "reached": reached is not None,
        "time_to_target_s": reached.train_wall_s if reached else None,
        "steps_to_target": reached.timesteps if reached else None,
        "check_time_s": float(sum(c.check_s for c in checks)),
        "confirmed_by_benchmark": confirmed,
        "vts_train_steps_per_s": vts_rate, "pendulum_train_steps_per_s": pendulum,
        "ratio_to_pendulum": vts_rate / pendulum,
        "checks": [c.as_dict() for c in checks],
        "meta": {"torch_threads": torch.get_num_threads(), "numba_threads": numba.get_num_threads(),
                 "cpu_count": os.cpu_count(), "python": platform.python_version(), "torch": torch.__version__,
                 "command": "python benchmarks/bench_training.py " + " ".join(
                     [f"--config {result_config}"] + [f"--set {o}" for o in args.overrides]
                     + ([f"--numba-threads {args.numba_threads}"] if args.numba_threads else []))},
    }
    if reached:
        print(f"target met after {reached.train_wall_s:.1f} s of training ({reached.timesteps:,d} steps); "
              f"checks took {result['check_time_s']:.1f} s")
        print(f"  benchmark re-score of the saved model: energy {confirmed['energy_j']:.2f} J vs law "
              f"{confirmed['law_energy_j']:.2f} J, RMS {confirmed['rms_deg']:.3f} vs "
              f"{confirmed['law_rms_deg']:.3f} deg")
    else:
        print(f"target not reached within {args.budget_s:.0f} s ({last.timesteps if last else 0:,d} steps)")
    print(f"training steps/s: {vts_rate:,.0f} on {config['env_id']}, {pendulum:,.0f} on Pendulum-v1 "
          f"(ratio {vts_rate / pendulum:.2f})")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp_out = out.with_suffix(".json.tmp")
    tmp_out.write_text(json.dumps(result, indent=1) + "\n")
    tmp_out.replace(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
