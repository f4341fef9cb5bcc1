"""Environment speed: single env and native vector env against gymnasium's Pendulum-v1, by action kind.

Run: python benchmarks/bench_env.py [--quick] [--json benchmarks/results/bench_env.json]

Measured in one process, each figure the best of REPEATS timed blocks after a warm-up that
triggers compilation:
- Pendulum-v1 (gym.make, single env): the reference every ratio is taken against.
- VTS-v0 and VTSStiffness-v0 as a single env (gym.make, same wrappers as Pendulum-v1) and as
  the native vector env (`gym.make_vec(..., vectorization_mode="vector_entry_point")`) at
  N = 1, 64 and 1024, with same-step autoreset.
- Three kinds of action: zero; random (uniform in the action space, a new draw every step, what
  early training sends: episodes end often and resets matter); policy-like (a smooth random walk,
  Ornstein-Uhlenbeck with sigma 0.1 around 0: actions vary every step, episodes mostly survive).
  Actions are drawn before the timed block, so the figures are the env's cost alone.
Each row reports env-steps/s, its ratio to Pendulum-v1 and the episodes that ended per 1000
env-steps (the reset load). The figures go to a JSON file beside the printout.

Threading (its "threading" rows): VTS-v0 at N = 1024 with random actions, with numba's threads and with
one thread, on the quiet machine and beside one CPU-bound process that this script starts (a busy
loop at the same priority), as users run training beside IPOPT, Ray or a second seed. The batch
picks its step by measurement (vts_rl/envs/step_choice.py), so with the other process running the
2-thread figure should be at least the 1-thread one.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import vts_rl  # noqa: F401  (registers the ids)

REPEATS = 5  # best of: the 2-core machine's second core is shared and its speed varies
ACTION_BANK = 64  # distinct action batches cycled through in a timed block
ACTION_KINDS = ("zero", "random", "policy_like")
VTS_IDS = ("vts_rl/VTS-v0", "vts_rl/VTSStiffness-v0")
SIZES = (1, 64, 1024)


def action_bank(kind: str, shape: tuple, seed: int = 0) -> np.ndarray:
    """(ACTION_BANK, *shape) float32 actions in [-1, 1] of the given kind."""
    rng = np.random.default_rng(seed)
    if kind == "zero":
        return np.zeros((ACTION_BANK,) + shape, dtype=np.float32)
    if kind == "random":
        return rng.uniform(-1.0, 1.0, (ACTION_BANK,) + shape).astype(np.float32)
    walk = np.zeros((ACTION_BANK,) + shape)
    for k in range(1, ACTION_BANK):  # Ornstein-Uhlenbeck, theta 0.15, sigma 0.1 per step
        walk[k] = walk[k - 1] - 0.15 * walk[k - 1] + 0.1 * rng.standard_normal(shape)
    return np.clip(walk, -1.0, 1.0).astype(np.float32)


def single_env(env_id: str, kind: str, steps: int) -> dict:
    env = gym.make(env_id)
    low, high = env.action_space.low, env.action_space.high
    bank = action_bank(kind, env.action_space.shape) * (high - low) / 2 + (high + low) / 2
    bank = bank.astype(np.float32)
    env.reset(seed=0)
    for k in range(200):
        _, _, terminated, truncated, _ = env.step(bank[k % ACTION_BANK])
        if terminated or truncated:
            env.reset()
    best, ends, block = 0.0, 0, steps // REPEATS
    for _ in range(REPEATS):
        env.reset(seed=0)
        ended = 0
        t0 = time.perf_counter()
        for k in range(block):
            _, _, terminated, truncated, _ = env.step(bank[k % ACTION_BANK])
            if terminated or truncated:
                env.reset()
                ended += 1
        best = max(best, block / (time.perf_counter() - t0))
        ends = ended
    env.close()
    return {"steps_per_s": best, "ends_per_1000_steps": 1000.0 * ends / block}


def vector_env(env_id: str, kind: str, num_envs: int, env_steps: int) -> dict:
    env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
    bank = action_bank(kind, (num_envs,) + env.single_action_space.shape)
    env.reset(seed=0)
    for k in range(20):
        env.step(bank[k % ACTION_BANK])
    batches = max(20, env_steps // num_envs // REPEATS)
    best, ends = 0.0, 0
    for _ in range(REPEATS):
        ended = 0
        t0 = time.perf_counter()
        for k in range(batches):
            _, _, terminated, truncated, _ = env.step(bank[k % ACTION_BANK])
            ended += int(np.count_nonzero(terminated | truncated))
        best = max(best, num_envs * batches / (time.perf_counter() - t0))
        ends = ended
    env.close()
    return {"steps_per_s": best, "ends_per_1000_steps": 1000.0 * ends / (num_envs * batches)}


def threading_rows(env_steps: int) -> list[dict]:
    """N = 1024 VTS-v0 (random actions) with numba's threads and with one, quiet and beside a busy loop."""
    import subprocess
    import sys

    import numba

    threads = numba.get_num_threads()
    rows = []
    for load in ("quiet", "busy"):
        other = (subprocess.Popen([sys.executable, "-c", "while True: pass"]) if load == "busy" else None)
        try:
            if other is not None:
                time.sleep(1.0)
            for k in (threads, 1):
                numba.set_num_threads(k)  # read when the env's batch binds its step
                result = vector_env("vts_rl/VTS-v0", "random", 1024, env_steps)
                rows.append({"load": load, "numba_threads": k, **result})
        finally:
            numba.set_num_threads(threads)
            if other is not None:
                other.kill()
                other.wait()
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=50_000, help="single-env steps per case")
    parser.add_argument("--env-steps", type=int, default=2_000_000, help="vector env-steps per case")
    parser.add_argument("--quick", action="store_true", help="a tenth of the steps (a smoke run)")
    parser.add_argument("--json", type=Path, default=Path(__file__).parent / "results" / "bench_env.json")
    args = parser.parse_args()
    steps, env_steps = (args.steps // 10, args.env_steps // 10) if args.quick else (args.steps, args.env_steps)
    import numba

    rows = []
    pendulum = {kind: single_env("Pendulum-v1", kind, steps) for kind in ACTION_KINDS}
    reference = pendulum["zero"]["steps_per_s"]
    print(f"{'env':28s} {'mode':14s} {'actions':12s} {'env-steps/s':>13s} {'x Pendulum':>10s} {'ends/1000':>9s}")

    def report(env_id, mode, kind, result):
        ratio = result["steps_per_s"] / reference
        rows.append({"env_id": env_id, "mode": mode, "actions": kind, **result, "x_pendulum": ratio})
        print(f"{env_id:28s} {mode:14s} {kind:12s} {result['steps_per_s']:13,.0f} {ratio:10.2f} "
              f"{result['ends_per_1000_steps']:9.1f}")

    for kind in ACTION_KINDS:
        report("Pendulum-v1", "single", kind, pendulum[kind])
    for env_id in VTS_IDS:
        for kind in ACTION_KINDS:
            report(env_id, "single", kind, single_env(env_id, kind, steps))
        for n in SIZES:
            for kind in ACTION_KINDS:
                report(env_id, f"vector N={n}", kind, vector_env(env_id, kind, n, env_steps if n > 1 else steps))
    threading = threading_rows(env_steps)
    for row in threading:
        print(f"threading: VTS-v0 vector N=1024 random, {row['load']:5s} machine, {row['numba_threads']} thread(s): "
              f"{row['steps_per_s']:13,.0f} env-steps/s ({row['steps_per_s'] / reference:.2f}x Pendulum-v1)")
    meta = {"numba_threads": numba.get_num_threads(), "threading_layer": numba.threading_layer(),
            "cpu_count": os.cpu_count(), "python": platform.python_version(), "numpy": np.__version__,
            "gymnasium": gym.__version__, "reference": "Pendulum-v1 single env, zero actions",
            "command": "python benchmarks/bench_env.py" + (" --quick" if args.quick else "")}
    print(f"numba threads: {meta['numba_threads']}, threading layer: {meta['threading_layer']}, "
          f"cpus: {meta['cpu_count']}")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.json.with_suffix(".json.tmp")
    tmp.write_text(json.dumps({"meta": meta, "rows": rows, "threading": threading}, indent=1) + "\n")
    tmp.replace(args.json)
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
