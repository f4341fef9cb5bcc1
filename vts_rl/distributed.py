"""Ray as the engine past one machine (optional extra: `pip install -e .[distributed]`).

`ray_map(fn, argument_tuples, address=None)` runs `fn(*args)` for every tuple as a Ray task and
returns the results in order; `ray_as_completed` yields them as tasks finish, for callers that save
each result on arrival (an interrupted run then keeps every task that finished). Without an
address it starts a local Ray in this process with the machine's cores (one CPU per task); with
`--address` it joins a running cluster (`ray start --head` on one machine,
`ray start --address HEAD:6379` on the others). Every task runs with one numba and one torch
thread, so tasks do not fight over a machine's cores.
Tasks return their results to the caller (the driver), which writes them: nothing needs a shared
filesystem except inputs named by path (configs, agents, suites), which must exist at the same
path on every machine (a checkout of the project in the same place).
"""

from __future__ import annotations

import os
from typing import Any, Callable, Iterable, Iterator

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


def ray_as_completed(fn: Callable[..., Any], argument_tuples: Iterable[tuple],
                     address: str | None = None) -> Iterator[tuple[int, Any]]:
    """(index, fn(*args)) for every tuple, each call a Ray task, in the order the tasks finish.

    :param fn: a module-level function (Ray pickles it by reference)
    :param argument_tuples: one tuple of positional arguments per task; index counts them from 0
    :param address: a running cluster's address; None starts a local Ray with this machine's cores
    """
    ray = require_ray()
    started = not ray.is_initialized()
    if started:
        ray.init(address=address, num_cpus=None if address else os.cpu_count(), include_dashboard=False,
                 runtime_env={"env_vars": THREAD_ENV}, logging_level="ERROR", log_to_driver=True)
    try:
        task = ray.remote(num_cpus=1)(_call)
        refs = [task.remote(fn, tuple(args)) for args in argument_tuples]
        index = {ref: i for i, ref in enumerate(refs)}
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                yield index[ref], ray.get(ref)
    finally:
        if started:
            ray.shutdown()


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

    tasks = list(argument_tuples)
    results: list[Any] = [None] * len(tasks)
    with tqdm(total=len(tasks), desc=desc, disable=not progress) as bar:
        for i, result in ray_as_completed(fn, tasks, address):
            results[i] = result
            bar.update()
    return results
