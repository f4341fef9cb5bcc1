"""Solve problems that start from each other's solutions ("solution:KEY" starts: the fronts' chains) in
worker processes, each submitted once every solution it starts from is known.

Shared by the suite campaign (`batch.solve_all`) and by `retry`: a problem's start solutions are looked
up when it is submitted, never before, so a chained problem starts from what its neighbour's solve left
in this run (collecting them up front had the retried sine 3 Hz front points start from their
neighbour's replaced solution).
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import TYPE_CHECKING, Any, Callable, Iterator

from ..interrupt import sigterm_as_interrupt
from ..workers import one_thread_each, stop_workers
from . import cache
from .solver import solve
from .starts import start_solution_keys

if TYPE_CHECKING:
    from ..typing_aliases import PathLike
    from .solver import OptimalSolution

# worker(problem, folder, start solutions) -> (key, solution); module-level (the pool pickles it)
Worker = Callable[[dict, str, dict], "tuple[str, OptimalSolution]"]


def solve_problem(prob: dict[str, Any], start_solutions: dict[str, OptimalSolution]
                  ) -> tuple[str, OptimalSolution]:
    """(key, solution) of one problem, solved from the given start solutions; nothing read or saved."""
    return cache.problem_key(prob), solve(**prob, start_solutions=start_solutions)


def ready(pending: dict[str, dict[str, Any]], found: dict[str, OptimalSolution]
          ) -> list[tuple[dict[str, Any], dict[str, OptimalSolution]]]:
    """Remove and return the pending problems whose start solutions are all found, each with them."""
    out = []
    for key in list(pending):
        needs = start_solution_keys(pending[key].get("starts", ()))
        if all(k in found for k in needs):
            out.append((pending.pop(key), {k: found[k] for k in needs}))
    return out


def solve_in_waves(pending: dict[str, dict[str, Any]], found: dict[str, OptimalSolution], worker: Worker,
                   folder: PathLike, jobs: int | None = None,
                   record: Callable[[str, OptimalSolution], OptimalSolution] | None = None
                   ) -> Iterator[tuple[str, OptimalSolution]]:
    """(key, solution) as each solve finishes in `jobs` worker processes (default: the machine's cores).

    pending: {key: problem}, emptied as problems are submitted; found: {key: solution} of the problems
    that others may start from, to which `record(key, solution)` (default: the solution itself) is
    added as each finishes, before anything waiting for it is submitted. A pending problem whose start
    is neither found nor pending is never submitted: the caller checks that first."""
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(pending)))

    def finished(key: str, sol: OptimalSolution) -> tuple[str, OptimalSolution]:
        found[key] = sol if record is None else record(key, sol)
        return key, sol

    if jobs == 1:
        while True:
            wave = ready(pending, found)
            if not wave:
                return
            for prob, starts in wave:
                yield finished(*worker(prob, str(folder), starts))
    # One thread per worker: the workers share the cores (numba, BLAS).
    with one_thread_each(), ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        def submit_ready() -> set:
            return {pool.submit(worker, prob, str(folder), starts) for prob, starts in ready(pending, found)}

        try:
            with sigterm_as_interrupt():  # `kill PID` stops the workers too (vts_rl.interrupt)
                running = submit_ready()
                while running:
                    done, running = wait(running, return_when=FIRST_COMPLETED)
                    for fut in done:
                        yield finished(*fut.result())
                    running |= submit_ready()
        except BaseException:
            stop_workers(pool)  # else leaving the pool would wait for every queued solve
            raise
