"""Training runs: build envs and model from a resolved config, checkpoint, interrupt, resume.

A run directory holds:

    config.yaml        resolved config        command.txt   the command line
    meta.json          package version, git commit, seed, start time
    status.json        running | interrupted | done, with the timestep count
    tb/                TensorBoard (SB3 scalars and vts/* episode metrics)
    checkpoints/       step_N/ full training state; latest.json points at the newest
    best_model.zip     best by evaluation      final_model.zip, vecnormalize.pkl

Checkpoints are taken at rollout boundaries (before any env step of the next
rollout) with everything that decides the future: model and optimizer,
replay buffer, VecNormalize statistics, the environment batch with its
per-copy generators, and the global, torch and action-space random states.
A run resumed from one continues exactly as the uninterrupted run would.
Every file is written to a temporary name and renamed into place.
"""

from __future__ import annotations

import json
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Sequence

import yaml

from ..atomic import atomic_path, write_text
from ..errors import UserError
from ..typing_aliases import PathLike
from .checkpoints import base_env, is_normalized, monitor_layer, save_checkpoint, set_rng_state, write_json
from .config import algo_class, build_model_kwargs
from .metrics import EpisodeMetricsCallback


class Interrupted(Exception):
    """Raised at a rollout boundary after SIGINT/SIGTERM."""


def _git_commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5,
                             cwd=Path(__file__).resolve().parent)
        return out.stdout.strip() if out.returncode == 0 else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def make_envs(config: dict[str, Any], seed: int) -> tuple[Any, Any]:
    """Training VecEnv (native batch, optionally VecNormalize) and the evaluation VecEnv."""
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from ..envs.vector import make_sb3_vec_env

    env: Any = VecMonitor(make_sb3_vec_env(config["env_id"], config["n_envs"], seed=seed, **config["env_kwargs"]))
    eval_kwargs = {**config["env_kwargs"], **config["eval"]["env_kwargs"]}
    eval_env: Any = VecMonitor(make_sb3_vec_env(config["env_id"], 1, seed=seed + 10_000, **eval_kwargs))
    norm = config["normalize"]
    if norm is not False:
        kwargs = dict(norm)
        env = VecNormalize(env, **kwargs)
        eval_env = VecNormalize(eval_env, training=False, norm_obs=kwargs.get("norm_obs", True), norm_reward=False,
                                clip_obs=kwargs.get("clip_obs", 10.0))
    return env, eval_env


class _RunState:
    """Signal flag and the checkpoint schedule of one run."""

    def __init__(self, run_dir: Path, checkpoint_freq: int):
        self.run_dir = run_dir
        self.checkpoint_freq = checkpoint_freq
        self.interrupt = False
        self.next_checkpoint = checkpoint_freq

    def install_signals(self):
        def handler(signum, frame):
            if self.interrupt:  # a second signal: stop at once
                raise KeyboardInterrupt
            self.interrupt = True
            print(f"\nvts-rl train: {signal.Signals(signum).name} received; checkpointing at the next "
                  "rollout boundary (send again to abort)", file=sys.stderr, flush=True)

        previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
        return previous


def _boundary_callback(state: _RunState, save_fn):
    from stable_baselines3.common.callbacks import BaseCallback

    class BoundaryCallback(BaseCallback):
        """Checkpoints and interrupts happen here, before the rollout's first env step."""

        def _on_rollout_start(self) -> None:
            if state.interrupt:
                raise Interrupted
            if self.num_timesteps >= state.next_checkpoint:
                save_fn()
                while state.next_checkpoint <= self.num_timesteps:
                    state.next_checkpoint += state.checkpoint_freq

        def _on_step(self) -> bool:
            return True

    return BoundaryCallback()


def _eval_callback(eval_env, config, run_dir: Path):
    from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

    class SaveBest(BaseCallback):
        """The best model with the normalization statistics it was evaluated with (stats first: a
        best_model.zip is never newer than its best_vecnormalize.pkl)."""

        def _on_step(self) -> bool:
            stats = self.model.get_vec_normalize_env()
            if stats is not None:
                with atomic_path(run_dir / "best_vecnormalize.pkl") as tmp:
                    stats.save(str(tmp))
            with atomic_path(run_dir / "best_model.zip") as tmp:
                self.model.save(tmp)
            return True

    freq = max(config["eval"]["freq"] // config["n_envs"], 1)
    return EvalCallback(eval_env, n_eval_episodes=config["eval"]["episodes"], eval_freq=freq,
                        deterministic=True, callback_on_new_best=SaveBest(), verbose=0)


def _load_checkpoint(run_dir: Path, config: dict):
    from stable_baselines3.common.vec_env import VecNormalize

    latest = run_dir / "checkpoints" / "latest.json"
    if not latest.exists():
        raise UserError(f"{run_dir}: no checkpoint to resume from (checkpoints/latest.json missing)")
    ckpt = run_dir / "checkpoints" / json.loads(latest.read_text())["checkpoint"]
    with open(ckpt / "state.pkl", "rb") as fh:
        state = pickle.load(fh)
    env, eval_env = make_envs(config, config["seed"])
    base = base_env(env)
    base.batch = state["env_batch"]
    base._has_reset = state["env_has_reset"]
    monitor = monitor_layer(env)
    monitor.episode_returns = state["monitor"]["returns"]
    monitor.episode_lengths = state["monitor"]["lengths"]
    monitor.episode_count = state["monitor"]["count"]
    if (ckpt / "vecnormalize.pkl").exists():
        env = VecNormalize.load(str(ckpt / "vecnormalize.pkl"), monitor)
        env.returns = state["vecnormalize_returns"].copy()
    # force_reset=False keeps the saved last observation: the env continues where it stopped
    model = algo_class(config["algo"]).load(ckpt / "model.zip", env=env, device="cpu", force_reset=False)
    if (ckpt / "replay_buffer.pkl").exists():
        model.load_replay_buffer(ckpt / "replay_buffer.pkl")
    set_rng_state(model, state["rng"])
    return model, env, eval_env, state


def train(config: dict[str, Any], run_dir: PathLike, command: Sequence[str] | None = None, resume: bool = False,
          progress_bar: bool = True) -> Path:
    """Train (or resume) one run; everything is built before the run directory is created.

    :param config: a resolved config (`load_config`)
    :param run_dir: the run directory
    :param command: the command line recorded in command.txt (paths made project-relative)
    :param resume: continue from the run directory's latest checkpoint
    :param progress_bar: show SB3's progress bar
    :returns: the run directory
    :raises Interrupted: after SIGINT/SIGTERM, with a checkpoint written
    """
    import torch
    from stable_baselines3.common.callbacks import CallbackList

    run_dir = Path(run_dir)
    torch.set_num_threads(config["torch_threads"])
    state = _RunState(run_dir, config["checkpoint_freq"])
    if resume:
        model, env, eval_env, saved = _load_checkpoint(run_dir, config)
        model.set_logger(_logger(run_dir))
    else:
        if (run_dir / "checkpoints" / "latest.json").exists():
            raise UserError(f"{run_dir} already holds a run; use --resume {run_dir} or another --out")
        from stable_baselines3.common.utils import set_random_seed

        # everything is built before the run directory exists: a failure leaves nothing behind
        set_random_seed(config["seed"])
        env, eval_env = make_envs(config, config["seed"])
        model = new_model(config, env)
        if config.get("init_from"):
            start_from(model, env, config["init_from"])
        run_dir.mkdir(parents=True, exist_ok=True)
        write_text(run_dir / "config.yaml", yaml.safe_dump(config, sort_keys=False))
        write_text(run_dir / "command.txt", portable_command(command or ["vts-rl", *sys.argv[1:]]) + "\n")
        write_json(run_dir / "meta.json", run_meta(config["seed"]))
        model.set_logger(_logger(run_dir))
        saved = None
    metrics = EpisodeMetricsCallback(config["n_envs"])
    evaluation = _eval_callback(eval_env, config, run_dir)
    if saved is not None:
        metrics.set_state(saved["metrics"])
        evaluation.n_calls = saved["eval"]["n_calls"]
        evaluation.best_mean_reward = saved["eval"]["best_mean_reward"]
        evaluation.last_mean_reward = saved["eval"]["last_mean_reward"]
        state.next_checkpoint = (model.num_timesteps // state.checkpoint_freq + 1) * state.checkpoint_freq

    def save():
        save_checkpoint(run_dir, model, env, (metrics, evaluation))

    boundary = _boundary_callback(state, save)
    previous = state.install_signals()
    write_json(run_dir / "status.json", {"state": "running", "timesteps": int(model.num_timesteps)})
    remaining = config["total_timesteps"] - int(model.num_timesteps)
    try:
        if remaining > 0:
            # log every PPO iteration / every finished episode of SAC and TD3
            model.learn(remaining, callback=CallbackList([boundary, metrics, evaluation]), log_interval=1,
                        reset_num_timesteps=not resume, progress_bar=progress_bar)
    except Interrupted:
        save()
        write_json(run_dir / "status.json", {"state": "interrupted", "timesteps": int(model.num_timesteps)})
        raise
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    with atomic_path(run_dir / "final_model.zip") as tmp:
        model.save(tmp)
    if is_normalized(env):
        with atomic_path(run_dir / "vecnormalize.pkl") as tmp:
            env.save(str(tmp))
    save()
    write_json(run_dir / "status.json", {"state": "done", "timesteps": int(model.num_timesteps)})
    return run_dir


def run_meta(seed: int, **extra: Any) -> dict[str, Any]:
    """meta.json of a run or agent directory: package, version, git commit, seed, start time (and `extra`)."""
    import vts_rl

    return {"package": "vts-rl", "version": vts_rl.__version__, "git_commit": _git_commit(), "seed": seed,
            "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"), **extra}


def portable_command(argv: Sequence[str]) -> str:
    """The command line with paths inside the project written relative to the project root (and the
    program as `vts-rl`), so that it reruns from a checkout on any machine."""
    import shlex

    from ..shipped import shipped_root

    root = shipped_root().resolve()

    def portable(arg: str) -> str:
        key, sep, value = arg.partition("=") if arg.startswith("--") and "=" in arg else ("", "", arg)
        path = Path(value).expanduser()
        looks_like_path = path.is_absolute() or path.exists() or ("/" in value and path.parent.exists())
        if value and looks_like_path:
            resolved = path.resolve()
            if resolved.is_relative_to(root):
                value = resolved.relative_to(root).as_posix() or "."
        return key + sep + value

    argv = list(argv)
    program = "vts-rl" if argv and Path(argv[0]).name in ("vts-rl", "cli.py") else argv[0] if argv else "vts-rl"
    return " ".join(shlex.quote(a) for a in [program, *(portable(a) for a in argv[1:])])


def new_model(config: dict[str, Any], env: Any) -> Any:
    """A fresh model of the config's algorithm on `env` (CPU, the config's seed and model_kwargs)."""
    return algo_class(config["algo"])(env=env, seed=config["seed"], device="cpu", verbose=0,
                                      **build_model_kwargs(config))


# count given to a cloned policy's observation statistics when RL fine-tunes it: VecNormalize updates them at
# every training step, and each update then moves them by less than 1e-8 of themselves
HELD_COUNT = 1e12


def held_statistics(obs_rms: Any) -> Any:
    """A copy of observation statistics that VecNormalize's running updates leave (to 1e-8) as they are.

    The policy was fitted on observations normalized by these statistics (the DAgger fit holds them
    after round 0); updated by fine-tuning's own rollouts they change the function it computes. Measured
    on the full task: with the actor frozen, the statistics of a velocity entry moved 1.8 standard
    deviations (its spread 17x) within 550,000 steps and the clone's rollouts went from 1.1 to 4 deg RMS.
    """
    import copy

    held = copy.deepcopy(obs_rms)
    held.count = HELD_COUNT
    return held


def start_from(model: Any, env: Any, agent: PathLike) -> None:
    """Load an agent's policy weights and observation statistics into a fresh `model` on `env` (RL
    fine-tuning of a distilled agent). The networks must have the same shapes; the observation statistics
    are held (`held_statistics`). The action noise stays
    this config's (`log_std_init`): distillation fits the Gaussian's mean only, so the agent's log_std is
    the value its student config started with, and a noise that the cloned policy's tracking does not
    survive (std 0.135 of the action range terminated the full task's episodes within 0.5 s) turns PPO's
    first rollouts into crashes.

    :raises UserError: one line naming the agent and what differs
    """
    from ..agents import load_agent

    source = load_agent(agent)
    theirs, ours = source.model.policy.state_dict(), model.policy.state_dict()
    for name, value in ours.items():
        if name not in theirs or tuple(theirs[name].shape) != tuple(value.shape):
            shape = tuple(theirs[name].shape) if name in theirs else "missing"
            raise UserError(f"init_from {agent}: its policy's {name} is {shape}, this config's is "
                            f"{tuple(value.shape)}; use the same network and env")
    if "log_std" in ours:  # the fine-tune's own action noise (log_std_init), not the clone's unfitted one
        theirs = {**theirs, "log_std": ours["log_std"]}
    model.policy.load_state_dict(theirs)
    if source.obs_rms is not None:
        if not is_normalized(env):
            raise UserError(f"init_from {agent}: it normalizes observations; this config has normalize: false")
        env.obs_rms = held_statistics(source.obs_rms)


def _logger(run_dir: Path):
    from stable_baselines3.common.logger import configure

    # TensorBoard only: it appends new event files on resume, where a CSV would be truncated.
    return configure(str(run_dir / "tb"), ["tensorboard"])
