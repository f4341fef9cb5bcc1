"""Behaviour cloning and DAgger from a model-based teacher into an SB3 PPO policy.

Round 0 runs the teacher in the student's env and records (observation, teacher action) pairs; the
student's Gaussian mean is fitted to them by least squares (behaviour cloning). Every later round r
runs the env with, at each step and copy, the teacher's action with probability beta[r] and the
student's otherwise, labels every visited state with the teacher's action (the teacher reads the env's
state through `controller_inputs()`, as it does when it controls), aggregates the data and refits
(DAgger, Ross et al. 2011). The result is an ordinary agent directory (final_model.zip,
vecnormalize.pkl, config.yaml = the student's training config) that `agents.load_agent` evaluates
like any trained agent and `vts-rl train` can fine-tune with RL (`init_from`).

Why not the `imitation` library: its last release (1.0.1) pins gymnasium ~= 0.29 and
stable-baselines3 ~= 2.2.1, older than the versions this package runs on (gymnasium 1.x, SB3 2.9),
and its DAgger imports Hugging Face `datasets`. The loop here is the same algorithm (per-step beta
mixing as imitation's `InteractiveTrajectoryCollector`), with the teacher labelling from the env's own
state instead of from observations.

The observation normalization is fixed after round 0 (the statistics of the teacher's rollouts): a
student refitted each round on inputs that moved would chase its own scale.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import yaml

from ..atomic import write_text
from ..errors import UserError
from ..typing_aliases import PathLike
from .config import SCALAR_ENTRIES, public_record

ROUND_SEED_STRIDE = 100_003  # env seed of round r: seed + r * stride (copies get seed + i): rounds never share a draw


@dataclass
class Dataset:
    """Aggregated (raw observation, teacher action) pairs, float32, and the index pairs (i, j) of samples
    that are consecutive steps of one episode (for the temporal smoothness term)."""

    observations: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)
    consecutive: list[np.ndarray] = field(default_factory=list)

    def add(self, obs: np.ndarray, actions: np.ndarray, consecutive: np.ndarray) -> None:
        offset = len(self)
        self.observations.append(np.asarray(obs, dtype=np.float32).copy())
        self.actions.append(np.asarray(actions, dtype=np.float32).copy())
        self.consecutive.append(np.asarray(consecutive, dtype=np.int64) + offset)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return np.concatenate(self.observations), np.concatenate(self.actions), np.concatenate(self.consecutive)

    def __len__(self) -> int:
        return int(sum(len(o) for o in self.observations))


class ObsNormalizer:
    """Fixed observation statistics of a dataset, applied as VecNormalize applies them
    (`agents.normalize_observation`)."""

    def __init__(self, observations: np.ndarray, clip_obs: float = 10.0, epsilon: float = 1e-8) -> None:
        from stable_baselines3.common.running_mean_std import RunningMeanStd

        self.rms = RunningMeanStd(shape=observations.shape[1:])
        self.rms.update(np.asarray(observations, dtype=np.float64))
        self.clip_obs, self.epsilon = float(clip_obs), float(epsilon)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        from ..agents import normalize_observation

        return normalize_observation(obs, self.rms, self.clip_obs, self.epsilon)


def student_actions(policy: Any, normalized_obs: np.ndarray) -> np.ndarray:
    """The student's deterministic actions (its Gaussian mean), clipped to the action box as the env clips."""
    import torch

    with torch.no_grad():
        mean = policy.get_distribution(torch.as_tensor(normalized_obs)).mode()
    return np.clip(mean.numpy(), -1.0, 1.0).astype(np.float32)


class Schedule:
    """The teacher running the collection's episodes alone, in lockstep: its stiffness command at each step
    is the stiffness label there (`stiffness_label: schedule`).

    The shadow env has the collection env's seed, so each copy draws the same references and starts as
    long as both copies' episodes end on the same steps (every 10 s truncation). A copy whose episode ends
    on one side only (a termination) is out of step from then on, and its labels stay the teacher's advice
    from the visited state.

    :param env: an SB3 VecEnv equal to the collection env (same id, arguments, copies and seed), reset
    :param teacher: a teacher acting on `env` (its own instance: an MPC keeps per-copy warm starts)
    """

    def __init__(self, env: Any, teacher: Any) -> None:
        self.env, self.teacher = env, teacher
        self.obs = env.reset()
        self.in_step = np.ones(env.num_envs, dtype=bool)
        self.dones = np.zeros(env.num_envs, dtype=bool)  # the shadow's episode ends of its last step
        self.stiffness_index = env.action_space.shape[0] - 1  # full task: (torque, stiffness); stiffness task: (k,)

    def relabel(self, label: np.ndarray) -> np.ndarray:
        """`label` (n, action_dim) with its stiffness column replaced by the teacher's own this step, in-step
        copies only; advances the shadow env one step."""
        own, _ = self.teacher.predict(self.obs, deterministic=True)
        own = np.clip(np.asarray(own, dtype=np.float32).reshape(label.shape), -1.0, 1.0)
        out = label.copy()
        j = self.stiffness_index
        out[:, j] = np.where(self.in_step, own[:, j], label[:, j])
        self.obs, _, self.dones, _ = self.env.step(own)
        return out

    def follow(self, dones: np.ndarray) -> None:
        """After the collection env's step: a copy whose episode ended on one side only leaves the lockstep."""
        self.in_step &= np.asarray(dones, dtype=bool) == np.asarray(self.dones, dtype=bool)


def collect(env: Any, teacher: Any, policy: Any | None, normalizer: ObsNormalizer | None, beta: float, steps: int,
            rng: np.random.Generator, random_hold: float = 0.0, schedule: Schedule | None = None
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, float]]:
    """Run `env` (an SB3 VecEnv of n copies) for steps // n steps; return the visited raw observations, the
    teacher's action at each (step-major: sample t * n + i is copy i at step t), the (K, 2) index pairs of
    consecutive steps of one episode, and what the round saw (teacher share, student-teacher action
    RMS [-], episodes ended).

    :param teacher: SB3-style predict reading the env's state (a `baselines.ControllerPolicy`)
    :param policy: the student's SB3 policy (None in round 0: beta must be 1)
    :param beta: probability that a step executes the teacher's action
    :param random_hold: share of episodes (drawn per copy at each episode start) that execute instead one
        uniformly random action held for the whole episode: states whose actuator state is not the
        teacher's, labelled by it (a teacher whose action does not depend on that state, such as the
        oracle's constant stiffness, otherwise teaches a student to copy its current stiffness)
    :param schedule: where given, each stiffness label is the teacher's own at that step (`Schedule`; the
        stats then report the share of copies still in step)
    """
    n = env.num_envs
    mixed = policy is not None and normalizer is not None and beta < 1.0  # else the teacher acts at every step
    obs = env.reset()
    observations, labels, executed_teacher, sq_err, ended = [], [], 0, 0.0, 0
    holding, held = np.zeros(n, dtype=bool), np.zeros((n, env.action_space.shape[0]), dtype=np.float32)

    def draw_holds(copies: np.ndarray) -> None:  # no draw at all without random_hold: the rng stream is unchanged
        if random_hold > 0 and len(copies):
            holding[copies] = rng.random(len(copies)) < random_hold
            held[copies] = rng.uniform(-1.0, 1.0, (len(copies), held.shape[1]))

    draw_holds(np.arange(n))
    continues = []  # per step: which copies' next sample is the same episode's next step
    for _ in range(max(1, steps // n)):
        label, _ = teacher.predict(obs, deterministic=True)
        label = np.clip(np.asarray(label, dtype=np.float32).reshape(n, -1), -1.0, 1.0)
        if schedule is not None:
            label = schedule.relabel(label)
        observations.append(np.asarray(obs, dtype=np.float32).copy())
        labels.append(label)
        if not mixed:
            action, use_teacher = label, np.ones(n, dtype=bool)
        else:
            assert policy is not None and normalizer is not None
            own = student_actions(policy, normalizer(obs))
            sq_err += float(np.sum((own - label) ** 2))
            use_teacher = rng.random(n) < beta
            action = np.where(use_teacher[:, None], label, own)
        if holding.any():
            action = np.where(holding[:, None], held, action)
        executed_teacher += int(np.sum(use_teacher & ~holding))
        obs, _, dones, _ = env.step(action)
        if schedule is not None:
            schedule.follow(dones)
        ended += int(np.sum(dones))
        draw_holds(np.flatnonzero(dones))
        continues.append(~np.asarray(dones, dtype=bool))
    o, a = np.concatenate(observations), np.concatenate(labels)
    cont = np.array(continues[:-1], dtype=bool).reshape(-1, n)  # the last step's successor was not recorded
    t, i = np.nonzero(cont)
    pairs = np.stack([t * n + i, (t + 1) * n + i], axis=1)
    stats = {"samples": float(len(o)), "teacher_share": executed_teacher / len(o),
             **({"schedule_in_step": float(np.mean(schedule.in_step))} if schedule is not None else {}),
             "student_action_rms": float(np.sqrt(sq_err / a.size)) if mixed else float("nan"),
             "episodes_ended": float(ended)}
    return o, a, pairs, stats


def fit(policy: Any, observations: np.ndarray, actions: np.ndarray, epochs: int, batch_size: int,
        learning_rate: float, rng: np.random.Generator, consecutive: np.ndarray | None = None,
        smoothness: Sequence[float] | float = 0.0) -> float:
    """Least-squares fit of the policy's action mean to `actions` on normalized `observations`, plus
    SmoothPPO's temporal term sum_d w_d mean |mu_d(s_{t+1}) - mu_d(s_t)| over a minibatch of the
    `consecutive` index pairs (weights `smoothness`, one per action dimension or one for all; the
    student's own `temporal_smoothness`: without it a cloned constant stiffness follows the motion's
    phase, and every bearing motion costs energy). Returns the last epoch's mean squared error [-]."""
    import torch

    from ..training.smooth_ppo import actor_parameters, temporal_penalty

    optimizer = torch.optim.Adam(actor_parameters(policy, with_log_std=False), lr=learning_rate)
    x_all, y_all = torch.as_tensor(observations), torch.as_tensor(actions)
    weights = torch.as_tensor(np.broadcast_to(np.asarray(smoothness, dtype=np.float32), (actions.shape[1],)).copy())
    smooth = consecutive is not None and len(consecutive) > 0 and bool((weights > 0).any())
    last = float("nan")
    for _ in range(epochs):
        order = rng.permutation(len(x_all))
        total, count = 0.0, 0
        for start in range(0, len(order), batch_size):
            idx = torch.as_tensor(order[start:start + batch_size])
            pred = policy.get_distribution(x_all[idx]).mode()
            mse = torch.mean((pred - y_all[idx]) ** 2)
            loss = mse
            if smooth:
                assert consecutive is not None
                pick = consecutive[rng.integers(len(consecutive), size=min(batch_size, len(consecutive)))]
                both = policy.get_distribution(x_all[torch.as_tensor(pick.reshape(-1))]).mode()
                both = both.reshape(len(pick), 2, -1)
                loss = loss + temporal_penalty(both[:, 0], both[:, 1], weights)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += mse.item() * len(idx)
            count += len(idx)
        last = total / count
    return last


def hide_inputs(policy: Any, indices: Sequence[int]) -> None:
    """Make the actor of a PPO policy blind to the observation entries `indices`: its first layer's weights on
    them are set to zero, and a gradient hook keeps them zero through every fit (Adam moves no weight whose
    gradient has always been zero). The saved model is an ordinary MlpPolicy whose action cannot depend on
    those entries; RL fine-tuning without the hook may make it read them again.

    Why (`hidden_inputs: [stiffness]`): an MPC teacher keeps whatever stiffness it finds, so its stiffness label
    at a visited state is close to the stiffness there, and a student that sees its stiffness learns to copy
    it; its small imitation errors then add up step after step (studies/distillation/README.md, "Where the
    energy goes"). A student that does not see it commands a stiffness that is a function of the motion and the
    reference only (measured there, "A student blind to its own stiffness": the drift ends, the energy gap to
    the teacher does not)."""
    import torch

    if not indices:
        return
    first = next(m for m in [*policy.mlp_extractor.policy_net, policy.action_net] if isinstance(m, torch.nn.Linear))
    mask = torch.ones_like(first.weight)
    mask[:, list(indices)] = 0.0
    with torch.no_grad():
        first.weight.mul_(mask)
    first.weight.register_hook(lambda grad: grad * mask)


def _student_env(student: dict[str, Any], seed: int) -> Any:
    from ..envs.vector import make_sb3_vec_env

    return make_sb3_vec_env(student["env_id"], student["n_envs"], seed=seed, **student["env_kwargs"])


def teacher_policy(name: str, env: Any, env_id: str, settings: dict[str, Any] | None = None) -> Any:
    """The baseline `name` acting on `env` (its copies' states), SB3-style: the teacher of a distillation
    (an MPC one advises in the student's task: `teachers.TaskTeacher`).

    :param settings: an MPC teacher's `MPCSettings` fields that differ from the baseline's
    """
    from ..methods import BASELINES, Method, is_mpc
    from .teachers import mpc_teacher

    if is_mpc(name):
        return mpc_teacher(name, env, **(settings or {}))
    return Method(name, "baseline", env_id, BASELINES[name][1]).policy(env)


def _round_teaching(config: dict[str, Any], r: int) -> tuple[Any, Any, Schedule | None]:
    """Round r's collection env and its teacher, and with `stiffness_label: schedule` (rounds after 0: round
    0's data are the teacher's own rollouts already) the `Schedule` on a lockstep copy of that env."""
    student = config["student_config"]
    seed = config["seed"] + (r + 1) * ROUND_SEED_STRIDE

    def taught() -> tuple[Any, Any]:
        env = _student_env(student, seed)
        return env, teacher_policy(config["teacher"], env, student["env_id"], config["teacher_settings"])

    env, teacher = taught()
    schedule = Schedule(*taught()) if config["stiffness_label"] == "schedule" and r > 0 else None
    return env, teacher, schedule


def distill(config: dict[str, Any], out: PathLike, command: Sequence[str] | None = None,
            progress: bool = True) -> Path:
    """Run behaviour cloning + DAgger as `config` says (`load_distill_config`) and write the agent to `out`.

    :param config: the resolved distillation config
    :param out: the agent directory to write (must not exist); written under a temporary name, then renamed
    :param command: the command line recorded in command.txt
    :returns: the agent directory
    """
    import torch
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from ..atomic import atomic_folder
    from ..training.runner import new_model, portable_command, run_meta

    out = Path(out)
    if out.exists():
        raise UserError(f"{out} already exists; choose another --out")
    student = config["student_config"]
    torch.set_num_threads(student["torch_threads"])
    set_random_seed(config["seed"])
    rng = np.random.default_rng(config["seed"])
    template = _student_env(student, config["seed"])
    norm = student["normalize"] if student["normalize"] is not False else {}
    vec: Any = VecNormalize(VecMonitor(template), **norm) if student["normalize"] is not False else template
    model = new_model({**student, "seed": config["seed"]}, vec)
    policy = model.policy
    hide_inputs(policy, [SCALAR_ENTRIES[name] for name in config["hidden_inputs"]])
    fit_cfg = config["fit"]
    data, normalizer, rounds = Dataset(), None, []
    started = time.perf_counter()
    for r, beta in enumerate(config["beta"]):
        env, teacher, schedule = _round_teaching(config, r)
        obs, labels, pairs, stats = collect(env, teacher, policy if r else None, normalizer, beta,
                                            config["steps_per_round"], rng, config["random_hold"][r], schedule)
        env.close()
        if schedule is not None:
            schedule.env.close()
        data.add(obs, labels, pairs)
        if normalizer is None:
            normalizer = ObsNormalizer(obs, norm.get("clip_obs", 10.0), norm.get("epsilon", 1e-8))
        x, y, consecutive = data.arrays()
        stats["fit_mse"] = fit(policy, normalizer(x), y, fit_cfg["epochs"], fit_cfg["batch_size"],
                               fit_cfg["learning_rate"], rng, consecutive, fit_cfg["temporal_smoothness"])
        stats.update(round=float(r), beta=float(beta), dataset=float(len(data)),
                     elapsed_s=time.perf_counter() - started)
        rounds.append(stats)
        if progress:
            print(f"round {r}: beta {beta:g}, {int(stats['samples'])} samples (dataset {len(data)}), student-teacher "
                  f"action RMS {stats['student_action_rms']:.4f}, fit MSE {stats['fit_mse']:.5f}, "
                  f"{stats['elapsed_s']:.0f} s", file=sys.stderr, flush=True)
    with atomic_folder(out) as tmp:
        model.save(tmp / "final_model.zip")
        if isinstance(vec, VecNormalize):
            assert normalizer is not None
            vec.obs_rms = normalizer.rms  # type: ignore[assignment]  # a Box observation: one RunningMeanStd
            vec.save(str(tmp / "vecnormalize.pkl"))
        write_text(tmp / "config.yaml", yaml.safe_dump(student, sort_keys=False))
        write_text(tmp / "distill.yaml", yaml.safe_dump(public_record(config), sort_keys=False))
        write_text(tmp / "distill.json", json.dumps({"rounds": rounds}, indent=2) + "\n")
        write_text(tmp / "command.txt", portable_command(command or ["vts-rl", *sys.argv[1:]]) + "\n")
        write_text(tmp / "meta.json", json.dumps(run_meta(config["seed"], teacher=config["teacher"]), indent=2,
                                                 sort_keys=True) + "\n")
    return out
