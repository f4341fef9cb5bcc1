"""Solve again the problems of a suite whose cached solution did not converge (`vts-rl optimal
--retry-unconverged`).

Why: a solution is cached under its problem's key, so a better solver never revisits a problem that an
older one left at its iteration limit. This re-solves each such problem as it is (same starts, same
key) and keeps the new solution only where it converged; the old one stays otherwise (an unconverged
iterate is not comparable by energy: it need not meet its bound). The kept solutions are saved into
the given folder, which the lookup reads before the shipped ones.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from typing import TYPE_CHECKING, Any, Iterator, Sequence

from ..interrupt import sigterm_as_interrupt
from ..typing_aliases import PathLike
from ..workers import one_thread_each, stop_workers
from . import cache
from .batch import case_label
from .solver import solve
from .starts import start_solution_keys

if TYPE_CHECKING:
    from .solver import OptimalSolution


def _solve(prob: dict[str, Any], needs: dict[str, OptimalSolution]) -> tuple[str, OptimalSolution]:
    return cache.problem_key(prob), solve(**prob, start_solutions=needs)


def unconverged(problems: Sequence[dict[str, Any]], folder: PathLike
                ) -> list[tuple[dict[str, Any], OptimalSolution, dict[str, OptimalSolution]]]:
    """(problem, its cached unconverged solution, the solutions its starts need) for each such problem."""
    out = []
    seen: set[str] = set()
    for prob in problems:
        key = cache.problem_key(prob)
        old = cache.lookup(key, [folder])
        if key in seen or old is None or old.converged:
            continue
        seen.add(key)
        needs = {k: cache.lookup(k, [folder]) for k in start_solution_keys(prob.get("starts", ()))}
        found = {k: sol for k, sol in needs.items() if sol is not None}
        if len(found) == len(needs):  # a start's solution missing: the campaign itself solves it first
            out.append((prob, old, found))
    return out


def retry(problems: Sequence[dict[str, Any]], folder: PathLike, jobs: int = 1
          ) -> Iterator[tuple[dict[str, Any], OptimalSolution, OptimalSolution, bool]]:
    """(problem, old solution, new solution, kept) for each unconverged problem as its solve finishes;
    a kept (converged) solution is saved into `folder` before it is yielded."""
    todo = unconverged(problems, folder)
    if not todo:
        return
    if jobs <= 1:
        results: Iterator = ((prob, old, _solve(prob, needs)) for prob, old, needs in todo)
        yield from _kept(results, folder)
        return
    with one_thread_each(), ProcessPoolExecutor(min(jobs, len(todo)),
                                                mp_context=multiprocessing.get_context("spawn")) as pool:
        try:
            with sigterm_as_interrupt():  # `kill PID` stops the workers too, as a campaign's do
                futures = [(prob, old, pool.submit(_solve, prob, needs)) for prob, old, needs in todo]
                yield from _kept(((prob, old, fut.result()) for prob, old, fut in futures), folder)
        except BaseException:
            stop_workers(pool)  # else leaving the pool would wait for every queued solve
            raise


def _kept(results: Iterator, folder: PathLike) -> Iterator[tuple[dict[str, Any], OptimalSolution,
                                                                  OptimalSolution, bool]]:
    for prob, old, (key, new) in results:
        kept = bool(new.converged)
        if kept:
            cache.save(folder, key, new)
        yield prob, old, new, kept


def retry_line(prob: dict[str, Any], old: OptimalSolution, new: OptimalSolution, kept: bool) -> str:
    return (f"{case_label(prob)}: was {old.total_energy_j:.6g} J ({old.solver_status}), now "
            f"{new.total_energy_j:.6g} J ({new.solver_status}, {new.solve_time_s:.0f} s): "
            + ("kept" if kept else "not converged, the old one stays"))
