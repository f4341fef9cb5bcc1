"""Each finished start of a solve on disk, so that an interrupted solve resumes at its next start.

A suite's episode problems take minutes to hours, each from two starts (`batch.SUITE_STARTS`); a
session that ends mid-solve lost all of it, and a problem longer than a session never finished.
`solve(..., checkpoint_dir=D)` writes D/START.npz when a start's IPOPT solve is done (its decision
vector, its bearing pattern and its attempt record) and, run again with the same D, takes that
start from the file instead of solving it again: the solution is the same to the byte, only
`solve_time_s` is the sum of the pieces. `batch` keeps D per problem key beside the solution
folder (`partial_dir`) and removes it once the solution is saved.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..atomic import atomic_path
from ..typing_aliases import PathLike


def partial_dir(folder: PathLike, key: str) -> Path:
    """Checkpoints of problem `key` solved into `folder`: FOLDER.partial/KEY (beside the folder, so a
    solution folder holds solutions only)."""
    folder = Path(folder)
    return folder.with_name(folder.name + ".partial") / key


def _path(directory: PathLike, start: str) -> Path:
    return Path(directory) / f"{start.replace(':', '_')}.npz"  # "solution:KEY" starts: no colon in a file name


def save_start(directory: PathLike, start: str, w: np.ndarray, pattern: np.ndarray, attempt: dict[str, Any]) -> None:
    """Write one finished start atomically: decision vector `w`, bearing `pattern`, `attempt` record."""
    with atomic_path(_path(directory, start)) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, w=np.asarray(w, dtype=np.float64), pattern=np.asarray(pattern),
                                attempt=np.array(json.dumps(attempt)))


def load_start(directory: PathLike, start: str) -> tuple[np.ndarray, np.ndarray, dict[str, Any]] | None:
    """(w, pattern, attempt) of a finished start, or None if it has no checkpoint."""
    path = _path(directory, start)
    if not path.is_file():
        return None
    with np.load(path, allow_pickle=False) as data:
        return data["w"], data["pattern"], json.loads(str(data["attempt"]))


def finished_attempts(directory: PathLike, starts: Sequence[str]) -> dict[str, dict[str, Any]]:
    """{start: its attempt record} of the `starts` checkpointed in `directory` (the arrays unread)."""
    out = {}
    for start in starts:
        path = _path(directory, start)
        if path.is_file():
            with np.load(path, allow_pickle=False) as data:
                out[start] = json.loads(str(data["attempt"]))
    return out


def remove(directory: PathLike) -> None:
    """Drop a problem's checkpoints (its solution is saved)."""
    shutil.rmtree(directory, ignore_errors=True)
    parent = Path(directory).parent
    if parent.is_dir() and not any(parent.iterdir()):
        parent.rmdir()
