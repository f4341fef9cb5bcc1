"""Solutions on disk, keyed by everything they depend on.

The key is the SHA-256 of the canonical JSON of the problem (reference, duration, control rate,
tracking and its tolerance, start, env arguments with the scenario, seed, params, stiffness mode,
starts), the package version and FORMULATION (bumped whenever the transcription changes). A
solution is one `.npz` of what determines it, float64 so that a replay reproduces it to rounding: the
commanded torques and bearing targets and the start (state and bearing position), plus its scalars and
problem as JSON, written atomically. The trajectory (states, bearing positions, stiffness, reference) is
the env's under those controls and is restored on loading (`replay.env_trajectory`): storing it took
three quarters of each file (about 55 kB against 13 kB) for numbers the controls fix.

Lookup order: the folders given, then the solutions shipped with the package
(`vts_rl/data/optimal`, those of configs/benchmark_suite.yaml).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from ..atomic import atomic_path
from ..content_key import content_key, jsonable, npz_path
from ..typing_aliases import PathLike
from .replay import env_trajectory
from .solver import OptimalSolution

FORMULATION = 2  # 2: the objective scaled for IPOPT (transcription.IPOPT_OPTIONS); solutions change
SHIPPED = Path(__file__).resolve().parent.parent / "data" / "optimal"
USER_CACHE_ENV = "VTS_RL_OPTIMAL_CACHE"
STORED = ("input_torque_nm", "bearing_target_m")  # with the start, what fixes the rest of a solution


def default_cache_dir() -> Path:
    """Where computed solutions go: $VTS_RL_OPTIMAL_CACHE, else ~/.cache/vts_rl/optimal."""
    env = os.environ.get(USER_CACHE_ENV)
    return Path(env) if env else Path.home() / ".cache" / "vts_rl" / "optimal"


def problem_key(problem: dict) -> str:
    """Hex key of a problem dict (the keyword arguments of `solve`)."""
    return content_key(problem, FORMULATION)


def save(folder: PathLike, key: str, solution: OptimalSolution) -> Path:
    path = npz_path(Path(folder), key)
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {"scalars": solution.scalars(), "attempts": solution.attempts, "problem": solution.problem}
    arrays: dict[str, Any] = {name: np.asarray(getattr(solution, name), dtype=np.float64) for name in STORED}
    arrays["start_state"] = np.asarray(solution.state[0], dtype=np.float64)
    arrays["start_bearing_position_m"] = np.float64(solution.bearing_position_m[0])
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, meta=np.array(json.dumps(meta, default=jsonable)), **arrays)
    return path


def load(path: PathLike) -> OptimalSolution:
    with np.load(path, allow_pickle=False) as data:
        meta = json.loads(str(data["meta"]))
        arrays = {name: data[name] for name in data.files if name != "meta"}
    if "state" not in arrays:  # the controls and start only: the trajectory is the env's under them
        arrays.update(env_trajectory(meta["problem"], arrays.pop("start_state"),
                                     float(arrays.pop("start_bearing_position_m")), arrays["input_torque_nm"],
                                     arrays["bearing_target_m"]))
    steps = len(arrays["input_torque_nm"])
    period = 1.0 / meta["problem"]["control_hz"]
    return OptimalSolution(time_s=np.arange(steps) * period, link_angle_rad=arrays["state"][:, 0], **arrays,
                           **meta["scalars"], attempts=meta["attempts"], problem=meta["problem"])


def lookup(key: str, folders: Iterable[PathLike] = ()) -> OptimalSolution | None:
    """The cached solution of `key` in `folders` or the shipped ones, else None."""
    for folder in [*folders, SHIPPED]:
        path = npz_path(Path(folder), key)
        if path.is_file():
            return load(path)
    return None


def solve_arguments(solution: OptimalSolution) -> dict:
    """The keyword arguments of `solve` that solve a cached solution's problem again (its starts: the
    ones its attempts used, where the record predates starts in the problem)."""
    prob = dict(solution.problem)
    prob["starts"] = prob.get("starts") or [a["start"] for a in solution.attempts]
    return prob
