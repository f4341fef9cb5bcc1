"""Several training seeds of one config at once (`vts-rl train --seeds`): local processes with one core's
worth of threads each, or Ray tasks; then one line per seed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Sequence

from ..errors import UserError
from ..interrupt import sigterm_as_interrupt
from .config import load_config


def train_seeds(config_path: Path, base: Path, overrides: Sequence[str], timesteps: int | None, seeds: Sequence[int],
                command: list[str], backend: str = "local", address: str | None = None) -> None:
    """Train `seeds` of the config at `config_path` into base/seed_N, then print the seeds' table.

    :param overrides: KEY=VALUE overrides of the config, as `vts-rl train` takes them
    :param timesteps: total_timesteps override (None: the config's)
    :param command: the command line recorded in each run
    :param backend: "local" (one process per seed) or "ray" (`distributed.train_seeds_ray`)
    :param address: with backend "ray": a running cluster (None: a local Ray)
    """
    extra = list(overrides) + ([f"total_timesteps={timesteps}"] if timesteps else [])
    configs = [load_config(config_path, extra + [f"seed={seed}"]) for seed in seeds]  # all checked first
    if backend == "ray":
        from .distributed import train_seeds_ray

        train_seeds_ray(configs, base, command=command, address=address)
        print(seeds_table(base, seeds))
        return
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    procs = []
    for seed in seeds:
        cmd = [sys.executable, "-m", "vts_rl.cli", "train", str(config_path), *overrides, "--seed", str(seed),
               "--out", str(base / f"seed_{seed}"), "--no-progress"]
        if timesteps is not None:
            cmd += ["--timesteps", str(timesteps)]
        # a process group of its own: Ctrl-C reaches this process only, which forwards one SIGTERM to each seed
        # (a second signal would make a seed abort without its checkpoint). Not a session of its own: Linux
        # schedules each session as one autogroup, between which `nice` does not act, so seeds started in
        # new sessions took the CPU from everything beside them however nice they were started
        procs.append((seed, subprocess.Popen(cmd, env=env, process_group=0)))
    try:
        with sigterm_as_interrupt():  # `kill PID` reaches the seeds (vts_rl.interrupt)
            failed = [seed for seed, p in procs if p.wait() != 0]
    except BaseException:  # interrupted: each seed checkpoints and stops (its own handler), then this ends
        for _, p in procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for _, p in procs:
            p.wait()
        raise
    print(seeds_table(base, seeds))
    if failed:
        raise UserError(f"seeds {failed} failed; see their output above")


def seeds_table(base: Path, seeds: Sequence[int]) -> str:
    """One line per seed: state and timesteps (status.json) and the run directory."""
    lines = [f"{'seed':>5} {'state':12} {'timesteps':>11}  run"]
    for seed in seeds:
        run = base / f"seed_{seed}"
        status = json.loads((run / "status.json").read_text()) if (run / "status.json").is_file() else {}
        lines.append(f"{seed:>5} {status.get('state', 'missing'):12} {status.get('timesteps', 0):>11,d}  {run}")
    return "\n".join(lines)
