"""PPO training speed on VTS-v0 against the same PPO config on gymnasium's Pendulum-v1.

Run: python benchmarks/bench_training.py [--timesteps N]
Both use configs/ppo_vts.yaml's model_kwargs, n_envs and one torch thread,
in the same process: VTS-v0 through the native SB3 VecEnv, Pendulum-v1
through SB3's DummyVecEnv. Goal: VTS within 10 % of Pendulum, i.e. the
environment is not what training waits for.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

from vts_rl.envs.vector import make_sb3_vec_env
from vts_rl.training import load_config
from vts_rl.training.config import build_model_kwargs

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "ppo_vts.yaml"


def steps_per_s(env, config, timesteps):
    model = PPO(env=env, seed=0, device="cpu", verbose=0, **build_model_kwargs(config))
    model.learn(config["model_kwargs"]["n_steps"] * config["n_envs"])  # warm-up (compilation, allocation)
    t0 = time.perf_counter()
    model.learn(timesteps, reset_num_timesteps=False)
    return timesteps / (time.perf_counter() - t0)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--timesteps", type=int, default=65536)
    args = parser.parse_args()
    torch.set_num_threads(1)
    config = load_config(CONFIG)
    n = config["n_envs"]
    pendulum = steps_per_s(make_vec_env("Pendulum-v1", n_envs=n, seed=0), config, args.timesteps)
    vts = steps_per_s(make_sb3_vec_env(config["env_id"], n, seed=0, **config["env_kwargs"]), config, args.timesteps)
    print(f"PPO ({CONFIG.name}, {n} envs, {args.timesteps} steps)")
    print(f"  Pendulum-v1 (DummyVecEnv): {pendulum:8,.0f} steps/s")
    print(f"  VTS-v0 (native VecEnv):    {vts:8,.0f} steps/s   ratio {vts / pendulum:.2f}")


if __name__ == "__main__":
    main()
