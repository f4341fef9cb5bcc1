"""The package's own source files, listed and hashed: one walk for the two digests built from them.

`numba_cache` keys numba's cache by the sources compiled code can reach; `benchmark.provenance` keys a
report's model-based episodes by the sources that decide them. Both hash each file's package-relative
path and bytes; they differ only in what they leave out. Standard library only: `numba_cache` runs
before the package's other modules load.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Iterable, Sequence

PACKAGE = Path(__file__).resolve().parent
SKIPPED_FOLDERS = {"__pycache__", "data"}  # byte code, numba's old caches, shipped solutions and episodes


def package_sources(excluded: Sequence[str], root: Path = PACKAGE) -> list[Path]:
    """The .py files below `root`, sorted, but `excluded` (paths relative to root; one ending in "/" is a
    folder)."""
    out = []
    for folder, subfolders, files in os.walk(root):
        subfolders[:] = [d for d in subfolders if d not in SKIPPED_FOLDERS]  # not rglob: it walks every cache file
        for name in files:
            path = Path(folder) / name
            rel = path.relative_to(root).as_posix()
            if name.endswith(".py") and not any(rel == ex or (ex.endswith("/") and rel.startswith(ex))
                                                for ex in excluded):
                out.append(path)
    return sorted(out)


def update_digest(digest: Any, paths: Iterable[Path], root: Path = PACKAGE) -> None:
    """Feed each file's root-relative path and bytes into a hashlib object, in the order given."""
    for path in paths:
        digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
