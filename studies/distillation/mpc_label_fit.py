"""How well a network fits the MPC teacher's labels, per action dimension, in the full and residual tasks.

Collects the teacher's own rollouts (DAgger's round 0: the MPC acts at every step) on `broad_band` draws,
16 copies of 2.5 s episodes, splits them by copy (copies 0-11 train, 12-15 validate: other references),
fits MLPs (Adam 1e-3, batches of 1024) and prints per action dimension the label's variance, how much it
moves from one step to the next (RMS of the step-to-step change), and the training and validation mean
squared error [action units^2]. A training error near the variance says the network cannot represent the
label from the observation; a training error far below the validation error says it needs more data.

    cd studies/distillation && python mpc_label_fit.py --samples 16000 [--torque-rate 1e-4]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

WIDE = {"residual_stiffness_nm_per_rad": 300.0, "residual_torque_nm": 40.0}
TASKS = {"full": ("vts_rl/VTS-v0", {}), "residual-wide": ("vts_rl/VTSResidual-v0", WIDE)}


def fit_mlp(x, y, train, hidden, epochs):
    """Fit a tanh MLP with `hidden` widths to y on the rows `train` (Adam 1e-3, batches of 1024, seeded);
    returns the per-dimension mean squared error on the training and on the other rows."""
    import torch

    torch.manual_seed(0)
    layers, width = [], x.shape[1]
    for h in hidden:
        layers += [torch.nn.Linear(width, h), torch.nn.Tanh()]
        width = h
    net = torch.nn.Sequential(*layers, torch.nn.Linear(width, y.shape[1]))
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    tr, va = torch.as_tensor(train), torch.as_tensor(~train)
    xt, yt, rng = x[tr], y[tr], np.random.default_rng(0)
    for _ in range(epochs):
        order = rng.permutation(len(xt))
        for s in range(0, len(order), 1024):
            i = torch.as_tensor(order[s:s + 1024])
            loss = ((net(xt[i]) - yt[i]) ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    with torch.no_grad():
        return (((net(xt) - yt) ** 2).mean(0).numpy(), ((net(x[va]) - y[va]) ** 2).mean(0).numpy())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--teacher", default="mpc_h0.25_w1e4")
    ap.add_argument("--torque-rate", type=float, default=0.0,
                    help="the teacher's torque_rate_weight_j_per_nm2 (`mpc.MPCSettings`; default: the baseline's, off)")
    ap.add_argument("--samples", type=int, default=16000)
    ap.add_argument("--tasks", nargs="+", default=list(TASKS), choices=list(TASKS))
    ap.add_argument("--epochs", type=int, default=100)
    args = ap.parse_args(argv)

    import torch
    from evaluate import rate_overrides

    from vts_rl.distill.dagger import ObsNormalizer, collect
    from vts_rl.distill.teachers import mpc_teacher
    from vts_rl.envs.vector import make_sb3_vec_env

    torch.set_num_threads(1)
    n = 16
    overrides = rate_overrides(args.torque_rate)
    for task in args.tasks:
        env_id, extra = TASKS[task]
        env = make_sb3_vec_env(env_id, n, seed=123, scenario="broad_band", max_episode_steps=250, **extra)
        started = time.perf_counter()
        obs, labels, pairs, stats = collect(env, mpc_teacher(args.teacher, env, **overrides), None, None, 1.0,
                                            args.samples, np.random.default_rng(0))
        env.close()
        print(f"{task} ({env_id} {extra}): {len(obs)} samples, {int(stats['episodes_ended'])} episodes, "
              f"collected in {time.perf_counter() - started:.0f} s")
        train = (np.arange(len(obs)) % n) < 12
        x = torch.as_tensor(ObsNormalizer(obs[train])(obs).astype(np.float32))
        y = torch.as_tensor(labels.astype(np.float32))
        step = labels[pairs[:, 1]] - labels[pairs[:, 0]]
        at_bound = np.round((np.abs(labels) >= 1).mean(0), 3)
        print(f"  label variance {np.round(labels[train].var(0), 4)}, step-to-step change RMS "
              f"{np.round(np.sqrt((step ** 2).mean(0)), 4)}, share at the bound +-1 {at_bound}")
        for hidden in ([128, 128], [256, 256, 256]):
            mse_tr, mse_va = fit_mlp(x, y, train, hidden, args.epochs)
            print(f"  MLP {hidden}, {args.epochs} epochs: MSE training {np.round(mse_tr, 4)}, validation "
                  f"{np.round(mse_va, 4)}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
