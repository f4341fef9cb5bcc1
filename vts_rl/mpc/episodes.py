"""MPC episodes on disk: the actions an MPC baseline sent, keyed by everything they depend on, and their replay.

An MPC episode is deterministic (same settings, plant, reference and seed give the same actions on
a machine), but it costs 3-20 s where a law's takes milliseconds. The benchmark therefore computes
each episode once, stores the float32 actions it sent beside the solver's per-step records (wall
time in whole microseconds, iterations, outcome, in the narrowest integer types that hold them: the
shipped episodes are most of the wheel), and replays the actions in the batched env loop every other method runs
in. The env is deterministic given its seed and actions, so the replayed episode is the live one to
the bit (tests/test_mpc.py checks it); the solve times are those measured when it was computed.

Key: SHA-256 of the canonical JSON of (method name and its `MPCSettings`, env id, env arguments with
the scenario, reference spec, seed, episode steps, package version, FORMULATION). Lookup: the folders
given, the user cache ($VTS_RL_MPC_CACHE, else ~/.cache/vts_rl/mpc), then the shipped vts_rl/data/mpc.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from ..atomic import atomic_path
from ..content_key import content_key, jsonable, npz_path
from ..methods import MPC_METHODS
from ..typing_aliases import PathLike
from .ocp import MPCSettings

FORMULATION = 1  # bump when the controller's problem or the stored fields change: cached episodes are then stale
SHIPPED = Path(__file__).resolve().parent.parent / "data" / "mpc"
USER_CACHE_ENV = "VTS_RL_MPC_CACHE"
US_PER_S = 1e6  # solve times are kept in whole microseconds (`MPCEpisode`), on disk as uint32 `solve_time_us`
# the per-episode solver summary an MPC row carries (`MPCEpisode.solver_summary`)
SOLVER_KEYS = ("solve_time_median_ms", "solve_time_p99_ms", "solve_time_max_ms", "solver_iterations_median",
               "solver_not_converged_steps", "solver_fallback_steps")


def default_cache_dir() -> Path:
    """Where computed episodes go: $VTS_RL_MPC_CACHE, else ~/.cache/vts_rl/mpc."""
    env = os.environ.get(USER_CACHE_ENV)
    return Path(env) if env else Path.home() / ".cache" / "vts_rl" / "mpc"


@dataclass(frozen=True)
class MPCEpisode:
    """One MPC episode's actions (steps, action dim) float32 and per-step solver records."""

    actions: np.ndarray
    solve_time_s: np.ndarray
    iterations: np.ndarray
    outcome: np.ndarray   # controller.CONVERGED, NOT_CONVERGED, FALLBACK
    problem: dict

    def __post_init__(self) -> None:
        # the stored precision, whether computed or loaded, so a live episode's summary is its replay's
        object.__setattr__(self, "solve_time_s", np.round(np.asarray(self.solve_time_s, float) * US_PER_S) / US_PER_S)
        object.__setattr__(self, "iterations", np.asarray(self.iterations, np.int64))
        object.__setattr__(self, "outcome", np.asarray(self.outcome, np.int64))

    def solver_summary(self) -> dict[str, Any]:
        """Median, 99th percentile and max solve time [ms], and the steps not converged / fallen back."""
        from .controller import FALLBACK, NOT_CONVERGED

        t = 1e3 * np.asarray(self.solve_time_s)
        values = (float(np.median(t)), float(np.percentile(t, 99)), float(t.max()), float(np.median(self.iterations)),
                  int(np.sum(self.outcome == NOT_CONVERGED)), int(np.sum(self.outcome == FALLBACK)))
        return dict(zip(SOLVER_KEYS, values))


def settings_of(method_name: str) -> MPCSettings:
    """The `MPCSettings` of an MPC baseline's name (`methods.MPC_METHODS`)."""
    return MPCSettings(**MPC_METHODS[method_name])


def problem_of(method_name: str, env_id: str, env_kwargs: dict[str, Any], reference: dict[str, Any], seed: int,
               steps: int) -> dict[str, Any]:
    """What one MPC episode depends on (its cache key's content)."""
    return {"method": method_name, "settings": settings_of(method_name).as_dict(), "env_id": env_id,
            "env_kwargs": env_kwargs, "reference": reference, "seed": int(seed), "steps": int(steps)}


def episode_key(problem: dict[str, Any]) -> str:
    return content_key(problem, FORMULATION)


def save(folder: PathLike, key: str, episode: MPCEpisode) -> Path:
    """Write one episode atomically (a reader never sees half a file)."""
    path = npz_path(Path(folder), key)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, problem=np.array(json.dumps(episode.problem, default=jsonable)),
                                actions=episode.actions.astype(np.float32),
                                solve_time_us=np.round(episode.solve_time_s * US_PER_S).astype(np.uint32),
                                iterations=episode.iterations.astype(np.int32), outcome=episode.outcome.astype(np.int8))
    return path


def load(path: PathLike) -> MPCEpisode:
    with np.load(path, allow_pickle=False) as data:
        # files written before the compact layout hold float64 seconds (user caches: still read)
        times = data["solve_time_us"] / US_PER_S if "solve_time_us" in data.files else data["solve_time_s"]
        return MPCEpisode(data["actions"], times, data["iterations"], data["outcome"],
                          problem=json.loads(str(data["problem"])))


def lookup(key: str, folders: Iterable[PathLike] = ()) -> MPCEpisode | None:
    """The cached episode of `key` in `folders`, then the shipped ones, else None."""
    for folder in [*folders, SHIPPED]:
        path = npz_path(Path(folder), key)
        if path.is_file():
            return load(path)
    return None


class _Recorder:
    """Wraps a policy and keeps every action it returns (the batch's (N, dim) rows, per step)."""

    def __init__(self, policy: Any) -> None:
        self.policy = policy
        self.actions: list[np.ndarray] = []

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action, state = self.policy.predict(observation, state, episode_start, deterministic)
        self.actions.append(np.array(action, dtype=np.float32, copy=True))
        return action, state


def run_live(problems: Sequence[dict[str, Any]]) -> list[MPCEpisode]:
    """Compute the episodes of `problems` (one method, env id, env arguments and length) as copies of one
    batch (`evaluation_batch.run_batch`), each copy solving its own horizon problem."""
    from ..evaluation_batch import run_batch
    from .controller import MPCPolicy

    first = problems[0]
    shared = ("method", "env_id", "env_kwargs", "steps")
    if any(any(p[k] != first[k] for k in shared) for p in problems):
        raise ValueError("run_live: one batch runs one method, env, scenario and length")
    recorders: list[_Recorder] = []

    def make_policy(env):
        recorder = _Recorder(MPCPolicy(env, settings_of(first["method"])))
        recorders.append(recorder)
        return recorder

    run_batch(first["env_id"], [p["reference"] for p in problems], [p["seed"] for p in problems], make_policy,
              first["steps"], first["env_kwargs"])
    recorder = recorders[0]
    actions = np.stack(recorder.actions, axis=1).reshape(len(problems), len(recorder.actions), -1)
    records = recorder.policy.mpc.records()
    return [MPCEpisode(actions[i], records[i]["solve_time_s"], records[i]["iterations"], records[i]["outcome"],
                       problem) for i, problem in enumerate(problems)]


def ensure(problems: Sequence[dict[str, Any]], folder: PathLike | None = None) -> list[MPCEpisode]:
    """The episode of every problem: from the caches, the missing ones computed (one batch) and saved
    in `folder` (default: the user cache)."""
    target = Path(folder) if folder is not None else default_cache_dir()
    keys = [episode_key(p) for p in problems]
    found = [lookup(k, [target]) for k in keys]
    missing = [i for i, ep in enumerate(found) if ep is None]
    if missing:
        for i, ep in zip(missing, run_live([problems[i] for i in missing])):
            save(target, keys[i], ep)
            found[i] = ep
    return [ep for ep in found if ep is not None]


class ReplayPolicy:
    """SB3's `predict` that returns the stored actions of each copy, step by step."""

    def __init__(self, episodes: Sequence[MPCEpisode]) -> None:
        steps = max(len(ep.actions) for ep in episodes)
        dim = episodes[0].actions.shape[1]
        self.actions = np.zeros((len(episodes), steps, dim), dtype=np.float32)
        for i, ep in enumerate(episodes):
            self.actions[i, :len(ep.actions)] = ep.actions
        self.t = 0

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """The stored actions of the next step, one row per copy (the observation fixes nothing)."""
        action = self.actions[:, min(self.t, self.actions.shape[1] - 1)]
        self.t += 1
        return action.copy(), state


def replay_factory(episodes: Sequence[MPCEpisode]) -> Callable[[Any], ReplayPolicy]:
    """A `run_batch` policy factory replaying `episodes` (in the batch's copy order)."""
    return lambda env: ReplayPolicy(episodes)
