"""Run a suite: every method x scenario x reference x seed through the one evaluation loop."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from ..evaluation import run_episode
from .metrics import episode_metrics
from .suite import methods_for, reference_label

TRACE_CASE = ("nominal", "sine 2 Hz", 0)  # the example time traces of the report


def run_suite(suite: dict, extra_agents=(), root=None, progress=None):
    """Returns (rows, traces, methods): one row per episode, example traces per method."""
    import torch

    # One torch thread: a 128x128 MLP predicts 40x faster on this 2-core machine than with two
    # threads that contend with anything else running (measured 0.18 s vs 8 s per episode).
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        return _run_suite(suite, extra_agents, root, progress)
    finally:
        torch.set_num_threads(threads)


def _run_suite(suite, extra_agents, root, progress):
    methods = methods_for(suite, extra_agents, root)
    rows, traces = [], {}
    cases = [(scenario, ref, seed) for scenario in suite["scenarios"] for ref in suite["references"]
             for seed in suite["seeds"]]
    total = len(cases) * len(methods)
    done = 0
    for method in methods:
        for scenario, ref, seed in cases:
            env = gym.make(method.env_id, scenario=scenario, reference=ref,
                           max_episode_steps=suite["episode_steps"])
            policy = method.policy(env)
            ep = run_episode(env, policy, seed=seed)
            label = reference_label(ref)
            row = {"method": method.name, "kind": method.kind, "env_id": method.env_id, "scenario": scenario,
                   "reference": label, "frequency_hz": float(ref["frequency_hz"]) if ref["kind"] == "sine" else None,
                   "seed": seed, "training_seed": method.training_seed, "steps": ep.steps}
            row.update(episode_metrics(ep, env.unwrapped.params.torque_limit_nm))
            rows.append(row)
            if (scenario, label, seed) == TRACE_CASE:
                traces[method.name] = {
                    "time_s": ep.time_s.tolist(), "reference_rad": ep.reference_rad.tolist(),
                    "link_angle_rad": ep.link_angle_rad.tolist(),
                    "stiffness_nm_per_rad": ep.info["stiffness_nm_per_rad"].tolist(),
                    "power_w": (ep.info["motion_energy_j"] / ep.period_s).tolist(),
                }
            env.close()
            done += 1
            if progress is not None:
                progress(done, total)
    return rows, traces, methods


def by(rows, **match):
    return [r for r in rows if all(r[k] == v for k, v in match.items())]


def column(rows, key):
    return np.array([r[key] for r in rows], dtype=float)
