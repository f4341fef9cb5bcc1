"""How far ahead must a policy see? The preview default of the v1 env ids, chosen by measurement.

Two teachers. The oracle (feedback linearization + the best constant stiffness for the episode's whole
reference, by inverse dynamics) on the stiffness task: its stiffness depends on the whole reference, and
what a student can infer of it from one observation grows with what the observation shows ahead. An MPC
baseline (`--teacher mpc_h0.5`) on the full task: it plans torque and stiffness over its own horizon,
so a student that sees less cannot represent it. The teacher drives its task on the `broad_band`
training family; every step is recorded with an observation that
previews 200 angles, one per step (2 s). A student that previews P angles over H seconds reads the
columns of its own observation out of it (the trajectories do not depend on what is observed), so every
preview is fitted on the same states: a fresh network of the shipped stiffness agents' size
([128, 128], tanh) by least squares plus the temporal smoothness term (`vts_rl.distill.dagger.fit`).
Each is scored by its RMS action error against the teacher on validation episodes: fresh family draws
(a seed no training config or suite uses; never a benchmark test reference), the teacher driving.

Rule, fixed before this measurement ran: per teacher, the shortest preview whose validation error
(mean over fit seeds) is within 5 % of the best preview's; v1's default is the longest of the teachers'
choices (a default that limits no learner of the strongest teacher measured). (A first attempt ranked closed-loop DAgger
students by energy; it could not tell 0.1 s from 0.25 s, because the students did not converge: see
README.md.)

    python studies/preview_horizon/run.py [--steps 240000] [--out studies/preview_horizon/results.json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
VALIDATION_SEED = 20261221  # env seed of the validation episodes (no training config or suite uses it)
TRAINING_SEED = 0
PREVIEWS = [(0.1, 5), (0.25, 5), (0.5, 10), (1.0, 10), (2.0, 20)]  # (horizon [s], angles); (0.1, 5) is v0's
RECORDED_ANGLES = 200  # one per 10 ms step: 2 s
FAMILY_SCENARIO = "broad_band"
FIT_SEEDS = (0, 1)
STATE_COLUMNS = 11  # observation rows before the preview (vts_rl.envs.observation.O_PREVIEW)


TEACHER_ENV = {"oracle": "vts_rl/VTSStiffness-v0", "mpc_h0.25": "vts_rl/VTS-v0", "mpc_h0.5": "vts_rl/VTS-v0",
               "mpc_h1": "vts_rl/VTS-v0"}


def student_config(horizon_s: float, samples: int, env_id: str = "vts_rl/VTSStiffness-v0") -> dict:
    """The student's training config (the shipped stiffness agents' network and normalization)."""
    return {"env_id": env_id,
            "env_kwargs": {"scenario": FAMILY_SCENARIO, "reward_shape": "log", "preview_steps": samples,
                           "preview_horizon_s": horizon_s},
            "algo": "ppo", "n_envs": 16, "total_timesteps": 1_000_000, "seed": 0,
            "normalize": {"norm_obs": True, "norm_reward": True}, "torch_threads": 1,
            "model_kwargs": {"policy": "MlpPolicy", "learning_rate": 0.0003, "n_steps": 256, "batch_size": 512,
                             "policy_kwargs": {"net_arch": [128, 128], "activation_fn": "tanh",
                                               "log_std_init": -2.0},
                             "temporal_smoothness": 1.0}}


def record(teacher: str, seed: int, steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The teacher's rollouts: observations with RECORDED_ANGLES angles, its actions, consecutive pairs."""
    from vts_rl.distill.dagger import collect, teacher_policy
    from vts_rl.envs.vector import make_sb3_vec_env

    env_id = TEACHER_ENV[teacher]
    env = make_sb3_vec_env(env_id, 16, seed=seed, scenario=FAMILY_SCENARIO, preview_steps=RECORDED_ANGLES,
                           preview_stride=1)
    obs, actions, pairs, _ = collect(env, teacher_policy(teacher, env, env_id), None, None, 1.0, steps,
                                     np.random.default_rng(0))
    return obs, actions, pairs


def columns(horizon_s: float, samples: int) -> np.ndarray:
    """Which recorded columns a (horizon, angles) preview observes: the state rows, its angles, the frequency."""
    stride = int(round(horizon_s * 100 / samples))
    angles = [STATE_COLUMNS + j * stride - 1 for j in range(1, samples + 1)]
    return np.array([*range(STATE_COLUMNS), *angles, STATE_COLUMNS + RECORDED_ANGLES])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=240_000, help="training steps recorded (all copies)")
    ap.add_argument("--validation-steps", type=int, default=48_000)
    ap.add_argument("--epochs", type=int, default=10)
    ap.add_argument("--teacher", default="oracle", choices=sorted(TEACHER_ENV),
                    help="oracle (stiffness task) or an MPC baseline (full task)")
    ap.add_argument("--out", default=None, help="results JSON (default studies/preview_horizon/results_TEACHER.json)")
    args = ap.parse_args(argv)
    args.out = args.out or str(HERE / f"results_{args.teacher}.json")

    import torch

    import vts_rl  # noqa: F401
    from vts_rl.distill.dagger import ObsNormalizer, fit, student_actions
    from vts_rl.envs.vector import make_sb3_vec_env
    from vts_rl.training.config import validate_config
    from vts_rl.training.runner import new_model

    torch.set_num_threads(1)
    started = time.perf_counter()
    x_train, y_train, pairs = record(args.teacher, TRAINING_SEED, args.steps)
    x_val, y_val, _ = record(args.teacher, VALIDATION_SEED, args.validation_steps)
    print(f"recorded {len(x_train)} training and {len(x_val)} validation steps, {time.perf_counter() - started:.0f} s",
          file=sys.stderr, flush=True)
    after_2s = np.arange(len(x_val)) // 16 % 1000 >= 200  # steps after the start transient (16 copies, 1000 steps)
    out = {"teacher": args.teacher, "env_id": TEACHER_ENV[args.teacher], "family": FAMILY_SCENARIO,
           "training_seed": TRAINING_SEED, "validation_seed": VALIDATION_SEED, "training_steps": len(x_train),
           "validation_steps": len(x_val),
           "epochs": args.epochs, "fit_seeds": list(FIT_SEEDS),
           "rule": "shortest preview whose validation RMS action error (mean over fit seeds) is within 5 % of the best",
           "previews": []}
    for horizon, samples in PREVIEWS:
        cols = columns(horizon, samples)
        config = validate_config(student_config(horizon, samples, TEACHER_ENV[args.teacher]))
        errors, errors_late = [], []
        for fit_seed in FIT_SEEDS:
            torch.manual_seed(fit_seed)
            env = make_sb3_vec_env(config["env_id"], 1, seed=0, **config["env_kwargs"])
            model = new_model({**config, "seed": fit_seed}, env)
            norm = ObsNormalizer(x_train[:, cols])
            fit(model.policy, norm(x_train[:, cols]), y_train, args.epochs, 1024, 1e-3,
                np.random.default_rng(fit_seed), pairs, 1.0)
            pred = student_actions(model.policy, norm(x_val[:, cols]))
            errors.append(float(np.sqrt(np.mean((pred - y_val) ** 2))))
            errors_late.append(float(np.sqrt(np.mean((pred[after_2s] - y_val[after_2s]) ** 2))))
        entry = {"horizon_s": horizon, "samples": samples, "validation_rms_action_error": errors,
                 "validation_rms_action_error_after_2s": errors_late, "mean": float(np.mean(errors)),
                 # per action dimension (torque: +-120 Nm over [-1, 1]; stiffness: 50-350 Nm/rad)
                 "per_action": [float(v) for v in np.sqrt(np.mean((pred - y_val) ** 2, axis=0))]}
        out["previews"].append(entry)
        print(f"{horizon:g} s, {samples} angles: validation RMS action error {entry['mean']:.4f} "
              f"(per action {', '.join(f'{v:.4f}' for v in entry['per_action'])}; seeds "
              f"{', '.join(f'{e:.4f}' for e in errors)}), after 2 s "
              f"{np.mean(errors_late):.4f}, {time.perf_counter() - started:.0f} s", file=sys.stderr, flush=True)
    best = min(p["mean"] for p in out["previews"])
    chosen = next(p for p in out["previews"] if p["mean"] <= 1.05 * best)
    out["chosen"] = {"horizon_s": chosen["horizon_s"], "samples": chosen["samples"]}
    tmp = Path(args.out).with_suffix(".json.tmp")
    tmp.write_text(json.dumps(out, indent=1) + "\n")
    tmp.replace(args.out)
    print(f"chosen: {chosen['horizon_s']} s, {chosen['samples']} angles")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
