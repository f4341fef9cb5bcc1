"""Worker processes that share the machine's cores: one thread each, and stopped for real on an interrupt.

Used by the long campaigns (`optimal.batch.solve_all`, `mpc.campaign.compute_all`) that run one task per
spawned process.
"""

from __future__ import annotations

import contextlib
import os
from concurrent.futures import ProcessPoolExecutor
from typing import Iterator

THREAD_KEYS = ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")


@contextlib.contextmanager
def one_thread_each() -> Iterator[None]:
    """Processes spawned inside inherit one thread for numba, OpenMP and BLAS (they share the cores);
    this process's environment is restored after."""
    saved = {k: os.environ.get(k) for k in THREAD_KEYS}
    os.environ.update({k: "1" for k in THREAD_KEYS})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def stop_workers(pool: ProcessPoolExecutor) -> None:
    """Kill the pool's workers: on an interrupt the pool's own exit would wait for their tasks (hours for
    a solve), and a killed parent would leave them running. Python 3.14 has `terminate_workers`; 3.11
    has only the private process table."""
    terminate = getattr(pool, "terminate_workers", None)
    if terminate is not None:
        terminate()
        return
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        proc.terminate()
    pool.shutdown(wait=True, cancel_futures=True)
