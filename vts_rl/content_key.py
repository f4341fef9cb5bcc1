"""Results on disk keyed by what they depend on: the SHA-256 of a canonical JSON, and the file it names.

One place for the key both caches use (`optimal.cache` for solutions, `mpc.episodes` for MPC episodes):
the problem, the package version and the cache's FORMULATION number, dumped with sorted keys and no
spaces, numpy scalars as Python numbers and tuples as lists.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__


def jsonable(value: Any) -> Any:
    """`json.dumps`'s default: numpy scalars as numbers, tuples as lists."""
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, tuple):
        return list(value)
    raise TypeError(f"not JSON serializable: {value!r}")


def content_key(problem: dict, formulation: int) -> str:
    """Hex SHA-256 of the problem with the package version and `formulation` (bumped when what is stored
    changes meaning)."""
    blob = json.dumps({"problem": problem, "version": __version__, "formulation": formulation},
                      sort_keys=True, separators=(",", ":"), default=jsonable)
    return hashlib.sha256(blob.encode()).hexdigest()


def npz_path(folder: Path, key: str) -> Path:
    """Where `key` lives in `folder`: a subfolder per first two hex digits."""
    return Path(folder) / key[:2] / f"{key}.npz"
