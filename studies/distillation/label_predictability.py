"""How much of a teacher's action the student's observation determines: a regression check before cloning.

Collects (observation, teacher action) pairs in the stiffness task on `broad_band` draws (the teacher acts
on part of the episodes, the rest are driven by a random stiffness held for the episode: `random_hold`, so
that the actuator's state says nothing about the label), splits them by env copy (copies 0-11 train, 12-15
validation: disjoint episodes, so disjoint references), fits an MLP of the shipped student's size
([128, 128] tanh, Adam 1e-3, batches of 1024) and prints the training and validation mean squared error
[action units^2] beside the label's variance, with and without the stiffness entry of the observation.

    python studies/distillation/label_predictability.py --episode-steps 100
    python studies/distillation/label_predictability.py --episode-steps 100 --preview-steps 20 --preview-horizon-s 2
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from mpc_label_fit import fit_mlp


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--teacher", default="oracle")
    ap.add_argument("--samples", type=int, default=96000)
    ap.add_argument("--random-hold", type=float, default=0.5)
    ap.add_argument("--episode-steps", type=int, default=None, help="max_episode_steps (default: the 1000-step limit)")
    ap.add_argument("--preview-steps", type=int, default=None)
    ap.add_argument("--preview-horizon-s", type=float, default=None)
    ap.add_argument("--epochs", type=int, nargs="+", default=[20, 100])
    args = ap.parse_args(argv)

    import torch

    from vts_rl.distill.dagger import ObsNormalizer, collect, teacher_policy
    from vts_rl.envs.observation import O_K
    from vts_rl.envs.vector import make_sb3_vec_env

    torch.set_num_threads(1)
    n, env_id = 16, "vts_rl/VTSStiffness-v0"
    kwargs: dict = {"scenario": "broad_band"}
    if args.episode_steps:
        kwargs["max_episode_steps"] = args.episode_steps
    if args.preview_steps:
        kwargs.update(preview_steps=args.preview_steps, preview_horizon_s=args.preview_horizon_s)
    env = make_sb3_vec_env(env_id, n, seed=123, **kwargs)
    started = time.perf_counter()
    obs, labels, _, stats = collect(env, teacher_policy(args.teacher, env, env_id), None, None, 1.0, args.samples,
                                    np.random.default_rng(0), args.random_hold)
    env.close()
    print(f"{env_id} {kwargs}: {len(obs)} samples, {int(stats['episodes_ended'])} episodes, teacher share "
          f"{stats['teacher_share']:.2f}, collected in {time.perf_counter() - started:.0f} s")
    train = (np.arange(len(obs)) % n) < 12
    x = torch.as_tensor(ObsNormalizer(obs[train])(obs).astype(np.float32))
    y = torch.as_tensor(labels[:, :1])
    tr, va = torch.as_tensor(train), torch.as_tensor(~train)
    print(f"label variance: training {y[tr].var().item():.4f}, validation {y[va].var().item():.4f}")
    for epochs in args.epochs:
        for drop_stiffness in (False, True):
            inputs = x.clone()
            if drop_stiffness:
                inputs[:, O_K] = 0.0
            mse_tr, mse_va = (float(m[0]) for m in fit_mlp(inputs, y, train, [128, 128], epochs))
            print(f"epochs {epochs:4d}, stiffness entry {'zeroed' if drop_stiffness else 'kept  '}: "
                  f"MSE training {mse_tr:.4f}, validation {mse_va:.4f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
