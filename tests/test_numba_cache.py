"""Numba's cache folder is keyed by every source compiled code can reach (`vts_rl.numba_cache`)."""

import ast
import os
import re
from pathlib import Path

from vts_rl import numba_cache

COMPILES = re.compile(r"@(numba\.)?(njit|jit|vectorize|guvectorize|cfunc)\b|jitclass")


def _module_of(path: Path) -> str:
    rel = path.relative_to(numba_cache.PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """The vts_rl modules `path` imports anywhere in its text (module level or inside functions)."""
    package = _module_of(path) if path.name == "__init__.py" else _module_of(path).rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = package.split(".")[: len(package.split(".")) - node.level + 1] if node.level else []
            name = ".".join([*base, node.module] if node.module else base)
            out.add(name)
            out |= {f"{name}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
    return {n for n in out if n == "vts_rl" or n.startswith("vts_rl.")}


def test_no_excluded_module_compiles_and_compiled_code_reaches_none():
    files = sorted(numba_cache.PACKAGE.rglob("*.py"))
    reachable = set(numba_cache.reachable_sources())
    excluded = [f for f in files if f not in reachable]
    assert excluded and len(reachable) > 20
    assert not [f for f in excluded if COMPILES.search(f.read_text())]
    by_module = {_module_of(f): f for f in files}
    compiled = [f for f in reachable if COMPILES.search(f.read_text())]
    assert len(compiled) >= 8
    seen, todo = set(), [_module_of(f) for f in compiled]
    while todo:  # every module compiled code's modules import, transitively
        mod = todo.pop()
        if mod in seen or mod not in by_module:
            continue
        seen.add(mod)
        todo += sorted(_imports(by_module[mod]))
    assert not [m for m in seen if by_module[m] not in reachable]


def test_the_digest_follows_reachable_sources_only(tmp_path):
    (tmp_path / "kernel.py").write_text("X = 1\n")
    (tmp_path / "benchmark").mkdir()
    (tmp_path / "benchmark" / "report.py").write_text("Y = 1\n")
    first = numba_cache.sources_digest(tmp_path)
    (tmp_path / "benchmark" / "report.py").write_text("Y = 2\n")
    assert numba_cache.sources_digest(tmp_path) == first
    (tmp_path / "kernel.py").write_text("X = 2\n")
    assert numba_cache.sources_digest(tmp_path) != first


def test_the_package_points_numba_at_its_keyed_folder():
    digest = numba_cache.sources_digest()
    assert Path(os.environ[numba_cache.ENV]).name == f"vts_rl-{digest}"  # set when vts_rl was imported
    keyed = numba_cache.keyed_cache_dir("/tmp/base", digest)
    assert keyed == Path(f"/tmp/base/vts_rl-{digest}")
    assert numba_cache.keyed_cache_dir(str(keyed), digest) == keyed  # a worker inherits it unchanged
    assert numba_cache.keyed_cache_dir(str(keyed), "0" * 16) == Path("/tmp/base/vts_rl-" + "0" * 16)
