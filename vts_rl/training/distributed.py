"""Training seeds as Ray tasks (`vts-rl train CFG --seeds 0-9 --backend ray [--address ADDR]`).

Each task trains one resolved config with `runner.train`, one numba and one torch thread. A task
on the driver's machine writes its run directory in place; a task on another machine trains in
a temporary folder and returns the run's files (checkpoints left out), which the driver writes
to the same place. Either way OUT/seed_N holds what `vts-rl train --seeds` writes locally.
"""

from __future__ import annotations

import socket
import tempfile
from pathlib import Path
from typing import Any, Sequence

from ..errors import UserError


def _train_task(config: dict, run_dir: str, command: list, driver_host: str):
    from .runner import train

    if socket.gethostname() == driver_host:
        train(config, Path(run_dir), command=command, progress_bar=False)
        return run_dir, None
    with tempfile.TemporaryDirectory() as tmp:
        local = Path(tmp) / "run"
        train(config, local, command=command, progress_bar=False)
        files = {str(p.relative_to(local)): p.read_bytes() for p in sorted(local.rglob("*"))
                 if p.is_file() and "checkpoints" not in p.relative_to(local).parts}
    return run_dir, files


def train_seeds_ray(configs: list[dict[str, Any]], base: Path, command: Sequence[str] | None = None,
                    address: str | None = None) -> list[Path]:
    """Train each config (one per seed) into base/seed_N as Ray tasks; returns the run directories."""
    from tqdm import tqdm

    from ..atomic import atomic_path
    from ..distributed import ray_as_completed

    base = Path(base).resolve()
    for config in configs:
        if (base / f"seed_{config['seed']}" / "checkpoints" / "latest.json").exists():
            raise UserError(f"{base / ('seed_' + str(config['seed']))} already holds a run")
    run_dirs = [base / f"seed_{config['seed']}" for config in configs]
    args = [(config, str(run_dir), list(command or []), socket.gethostname())
            for config, run_dir in zip(configs, run_dirs)]
    # Each seed's files are written as its task finishes: an interrupted run keeps the finished seeds.
    with tqdm(total=len(args), desc="training seeds") as bar:
        for _, (run_dir, files) in ray_as_completed(_train_task, args, address=address):
            bar.update()
            for rel, data in (files or {}).items():
                path = Path(run_dir) / rel
                path.parent.mkdir(parents=True, exist_ok=True)
                with atomic_path(path) as tmp:
                    Path(tmp).write_bytes(data)
    return run_dirs
