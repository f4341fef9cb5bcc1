"""Numba's on-disk cache in a folder named after the package's compiled sources.

Numba keys a cached function by its own file's modification time and size. Compiled code inlines and
calls compiled functions of other files and freezes the module constants it reads (kernel.py's reset
draws references through reference_packing, reads layout's indices), so a change to one of those files
alone would leave a stale, wrong cache behind. `use_keyed_numba_cache` therefore points numba at
`$NUMBA_CACHE_DIR/vts_rl-<digest>` (default base: ~/.cache/vts_rl/numba), the digest taken over every
module of the package that compiled code can reach: all of them but the report, training and
command-line layers (`NOT_COMPILED`; tests/test_numba_cache.py checks that none of those compiles
anything and that no compiled module imports one). Any edit to a reachable file starts a fresh cache.

It must run before the first module with `@njit(cache=True)` is imported (vts_rl/__init__.py calls
it first), and it does not import numba: numba re-reads NUMBA_CACHE_DIR from the environment when
it compiles. Worker processes inherit the variable; a base already keyed is kept as it is.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

from .source_files import PACKAGE, package_sources, update_digest

ENV = "NUMBA_CACHE_DIR"
PREFIX = "vts_rl-"
# package paths (relative, "/" ends a folder) whose code compiled functions never reach
NOT_COMPILED = ("benchmark/", "training/", "distill/", "mpc/", "cli.py", "figures.py", "plotting.py")


def reachable_sources(root: Path = PACKAGE) -> list[Path]:
    """The package's .py files that compiled code can reach (all but `NOT_COMPILED`), sorted."""
    return package_sources(NOT_COMPILED, root)


def sources_digest(root: Path = PACKAGE) -> str:
    """SHA-256 (16 hex digits) of the reachable sources' paths and contents."""
    h = hashlib.sha256()
    update_digest(h, reachable_sources(root), root)
    return h.hexdigest()[:16]


def keyed_cache_dir(base: str | None, digest: str) -> Path:
    """`base`/vts_rl-<digest>; a `base` that is itself a keyed folder is replaced by its parent's."""
    if base:
        folder = Path(base)
        if folder.name.startswith(PREFIX):
            folder = folder.parent
    else:
        folder = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "vts_rl" / "numba"
    return folder / f"{PREFIX}{digest}"


def use_keyed_numba_cache() -> Path:
    """Point numba's cache at the keyed folder (environment, and numba's config if numba is loaded)."""
    target = keyed_cache_dir(os.environ.get(ENV), sources_digest())
    os.environ[ENV] = str(target)
    config = sys.modules.get("numba.core.config")
    if config is not None:  # imported before vts_rl: its next compile re-reads the environment anyway
        config.CACHE_DIR = str(target)  # type: ignore[attr-defined]
    return target
