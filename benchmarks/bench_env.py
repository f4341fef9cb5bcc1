"""Environment speed: single env against gymnasium's Pendulum-v1, and the native vector env.

Run: python benchmarks/bench_env.py [--steps N]
Both single envs are made with gym.make (same wrappers: time limit, order
enforcing, passive checker) and stepped with a fixed in-range action, in the
same process, after a warm-up that triggers compilation.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import vts_rl  # noqa: F401  (registers the ids)


REPEATS = 5  # best of: the 2-core machine's second core is shared and its speed varies


def single_steps_per_s(env_id: str, steps: int) -> float:
    env = gym.make(env_id)
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    for _ in range(200):
        env.step(action)
    best = 0.0
    for _ in range(REPEATS):
        env.reset(seed=0)
        t0 = time.perf_counter()
        for _ in range(steps // REPEATS):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        best = max(best, (steps // REPEATS) / (time.perf_counter() - t0))
    return best


def vector_steps_per_s(env_id: str, num_envs: int, batches: int) -> float:
    env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    action = np.zeros((num_envs,) + env.single_action_space.shape, dtype=np.float32)
    for _ in range(20):
        env.step(action)
    best = 0.0
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for _ in range(batches // REPEATS):
            env.step(action)
        best = max(best, num_envs * (batches // REPEATS) / (time.perf_counter() - t0))
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=50_000)
    parser.add_argument("--num-envs", type=int, default=1024)
    args = parser.parse_args()
    pendulum = single_steps_per_s("Pendulum-v1", args.steps)
    print(f"Pendulum-v1 (reference)      {pendulum:12,.0f} steps/s")
    for env_id in ("vts_rl/VTS-v0", "vts_rl/VTSStiffness-v0", "vts_rl/VTSResidual-v0"):
        vts = single_steps_per_s(env_id, args.steps)
        print(f"{env_id:28s} {vts:12,.0f} steps/s  ({vts / pendulum:.2f} x Pendulum-v1, 10 RK4 substeps each)")
    for env_id in ("vts_rl/VTS-v0", "vts_rl/VTSStiffness-v0"):
        vec = vector_steps_per_s(env_id, args.num_envs, max(20, 2_000_000 // args.num_envs))
        print(f"{env_id} vector, N = {args.num_envs}: {vec:12,.0f} env-steps/s")
    import numba

    print(f"numba threads: {numba.get_num_threads()}, threading layer: {numba.threading_layer()}")


if __name__ == "__main__":
    main()
