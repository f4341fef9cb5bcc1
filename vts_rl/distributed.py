"""Ray as the engine past one machine (optional extra: `pip install -e .[distributed]`).

`ray_map(fn, argument_tuples, address=None)` runs `fn(*args)` for every tuple as a Ray task and
returns the results in order. Without an address it starts a local Ray in this process with the
machine's cores (one CPU per task); with `--address` it joins a running cluster
(`ray start --head` on one machine, `ray start --address HEAD:6379` on the others). Every task
runs with one numba and one torch thread, so tasks do not fight over a machine's cores.
Tasks return their results to the caller (the driver), which writes them: nothing needs a shared
filesystem except inputs named by path (configs, agents, suites), which must exist at the same
path on every machine (a checkout of the project in the same place).
"""

from __future__ import annotations

import os
from typing import Any, Callable, Iterable

from .errors import UserError

THREAD_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def require_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise UserError("--backend ray needs Ray: pip install -e .[distributed]") from None
    return ray


def _call(fn, args):
    import torch

    torch.set_num_threads(1)
    return fn(*args)


def ray_map(fn: Callable[..., Any], argument_tuples: Iterable[tuple], address: str | None = None,
            desc: str = "tasks", progress: bool = True) -> list[Any]:
    """[fn(*args) for args in argument_tuples], each call a Ray task; results in input order.

    :param fn: a module-level function (Ray pickles it by reference)
    :param argument_tuples: one tuple of positional arguments per task
    :param address: a running cluster's address; None starts a local Ray with this machine's cores
    :param desc: label of the progress bar
    :param progress: show a progress bar over finished tasks
    """
    from tqdm import tqdm

    ray = require_ray()
    started = not ray.is_initialized()
    if started:
        ray.init(address=address, num_cpus=None if address else os.cpu_count(), include_dashboard=False,
                 runtime_env={"env_vars": THREAD_ENV}, logging_level="ERROR", log_to_driver=True)
    try:
        task = ray.remote(num_cpus=1)(_call)
        refs = [task.remote(fn, tuple(args)) for args in argument_tuples]
        pending = list(refs)
        with tqdm(total=len(refs), desc=desc, disable=not progress) as bar:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                bar.update(len(done))
        return ray.get(refs)
    finally:
        if started:
            ray.shutdown()
