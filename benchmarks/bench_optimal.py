"""Solve time of the optimal-control oracle per case, against a baseline episode in the same run.

    python benchmarks/bench_optimal.py                 # 2 s horizons (about a minute)
    python benchmarks/bench_optimal.py --horizon 10    # the benchmark's 10 s episodes (many minutes)
    python benchmarks/bench_optimal.py --compare-compiled   # each case interpreted and compiled to C
    python benchmarks/bench_optimal.py --horizon 10 --only 0,1,2,5,3,6   # docs/optimal.md's free-start table

For each case: the optimizer's energy, the replayed energy and its relative difference, the solve
time (all starts) and that time as a multiple of simulating the same episode once with the
feedback-linearization baseline (the reference measured in the same run). Writes the figures to
bench_optimal.json beside the printout (or --json PATH).

With --compare-compiled each case is solved twice in the same run, with CasADi's interpreter and with
the period map compiled to C (`vts_rl.optimal.compiled`), and the IPOPT time (the starts' solves,
not building the problem) is reported as a ratio, with the two energies.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import gymnasium as gym

import vts_rl  # noqa: F401
from vts_rl import optimal
from vts_rl.baselines import FeedbackLinearizationPolicy
from vts_rl.evaluation import run_episode
from vts_rl.optimal import compiled

CASES = [
    ("sine 2 Hz, exact, free start", {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0},
     {"tracking": "exact", "initial_state": "free"}),
    ("sine 2 Hz, exact, free start, constant stiffness", {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0},
     {"tracking": "exact", "initial_state": "free", "stiffness": "constant"}),
    ("multi-sine, exact, free start", {"kind": "multisine", "amplitudes_deg": [7.0, 3.0], "frequencies_hz": [1.5, 2.7],
                                       "phases_rad": [0.0, 0.0]}, {"tracking": "exact", "initial_state": "free"}),
    ("chirp, exact, free start", {"kind": "chirp", "f_start_hz": 0.5, "f_end_hz": 3.5, "duration_s": 10.0,
                                  "amplitude_deg": 10.0}, {"tracking": "exact", "initial_state": "free"}),
    ("sine 2 Hz, RMS <= 0.3 deg, episode start seed 0", {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0},
     {"tracking": {"rms_deg": 0.3}, "initial_state": "episode", "seed": 0}),
    ("multi-sine, exact, free start, constant stiffness", {"kind": "multisine", "amplitudes_deg": [7.0, 3.0],
     "frequencies_hz": [1.5, 2.7], "phases_rad": [0.0, 0.0]},
     {"tracking": "exact", "initial_state": "free", "stiffness": "constant"}),
    ("chirp, exact, free start, constant stiffness", {"kind": "chirp", "f_start_hz": 0.5, "f_end_hz": 3.5,
     "duration_s": 10.0, "amplitude_deg": 10.0},
     {"tracking": "exact", "initial_state": "free", "stiffness": "constant"}),
]


def baseline_episode_s(reference, horizon_s) -> float:
    env = gym.make("vts_rl/VTS-v0", reference=reference, max_episode_steps=int(round(100 * horizon_s)))
    policy = FeedbackLinearizationPolicy(env, stiffness="antiresonance")
    run_episode(env, policy, seed=0)  # compile and warm up
    t0 = time.perf_counter()
    run_episode(env, policy, seed=0)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--horizon", type=float, default=2.0, help="episode length [s]")
    parser.add_argument("--only", default=None, help="comma-separated case numbers (0-based)")
    parser.add_argument("--json", default=str(Path(__file__).with_name("bench_optimal.json")))
    parser.add_argument("--compare-compiled", action="store_true",
                        help="solve each case interpreted and compiled to C; report the time ratio")
    args = parser.parse_args()
    if args.compare_compiled:
        compare_compiled(args, [CASES[i] for i in picks_of(args)])
        return
    out = []
    for i in picks_of(args):
        name, ref, kwargs = CASES[i]
        ref_s = baseline_episode_s(ref, args.horizon)
        t0 = time.perf_counter()
        sol = optimal.solve(ref, duration_s=args.horizon, **kwargs)
        solve_s = time.perf_counter() - t0
        _, metrics = optimal.replay(sol)
        rel = metrics["total_energy_j"] / sol.total_energy_j - 1.0
        row = {"case": name, "horizon_s": args.horizon, "solver_status": sol.solver_status,
               "optimizer_energy_j": sol.total_energy_j, "replay_energy_j": metrics["total_energy_j"],
               "replay_relative_difference": rel, "rms_error_deg": metrics["rms_error_deg"],
               "stiffness_min_nm_per_rad": float(sol.stiffness_nm_per_rad.min()),
               "stiffness_max_nm_per_rad": float(sol.stiffness_nm_per_rad.max()),
               "solve_time_s": solve_s, "baseline_episode_s": ref_s, "solve_x_baseline_episode": solve_s / ref_s,
               "attempts": sol.attempts}
        out.append(row)
        print(f"{name:52s} {sol.solver_status:18s} E {sol.total_energy_j:10.5f} J  replay {rel:+.1e}  "
              f"k {row['stiffness_min_nm_per_rad']:.2f}-{row['stiffness_max_nm_per_rad']:.2f}  "
              f"solve {solve_s:7.1f} s = {solve_s / ref_s:8.0f} x one baseline episode", flush=True)
    Path(args.json).write_text(json.dumps(out, indent=1) + "\n")
    print(args.json)


def picks_of(args: argparse.Namespace) -> list[int]:
    return [int(i) for i in args.only.split(",")] if args.only else list(range(len(CASES)))


def ipopt_seconds(sol: optimal.OptimalSolution) -> float:
    """Time in IPOPT over the solution's starts (rollouts and building the problem excluded)."""
    return float(sum(a["solve_time_s"] for a in sol.attempts))


def compare_compiled(args: argparse.Namespace, cases: list) -> None:
    if not compiled.available():
        raise SystemExit("--compare-compiled: no gcc on the PATH")
    out = []
    for name, ref, kwargs in cases:
        row: dict = {"case": name, "horizon_s": args.horizon}
        for label, flag in (("interpreted", False), ("compiled", True)):
            os.environ[compiled.COMPILE_ENV] = "1" if flag else "0"  # read when the problem is built
            sol = optimal.solve(ref, duration_s=args.horizon, **kwargs)
            row[label] = {"solver_status": sol.solver_status, "total_energy_j": sol.total_energy_j,
                          "ipopt_s": ipopt_seconds(sol), "iterations": sum(a["iterations"] for a in sol.attempts)}
        row["interpreted_over_compiled"] = row["interpreted"]["ipopt_s"] / row["compiled"]["ipopt_s"]
        row["energy_relative_difference"] = row["compiled"]["total_energy_j"] / row["interpreted"]["total_energy_j"] - 1
        out.append(row)
        slow, fast = row["interpreted"], row["compiled"]
        print(f"{name:52s} IPOPT {slow['ipopt_s']:7.1f} s interpreted, {fast['ipopt_s']:7.1f} s "
              f"compiled: {row['interpreted_over_compiled']:.2f}x  (iterations {slow['iterations']} / "
              f"{fast['iterations']}; energy {row['energy_relative_difference']:+.1e})", flush=True)
    path = Path(args.json).with_name(Path(args.json).stem + "_compiled.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(path)


if __name__ == "__main__":
    main()
