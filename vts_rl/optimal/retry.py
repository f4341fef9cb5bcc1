"""Solve again the problems of a suite whose cached solution did not converge (`vts-rl optimal
--retry-unconverged`).

Why: a solution is cached under its problem's key, so a better solver never revisits a problem that an
older one left at its iteration limit. This re-solves each such problem as it is (same starts, same
key) and keeps the new solution only where it converged; the old one stays otherwise (an unconverged
iterate is not comparable by energy: it need not meet its bound). The kept solutions are saved into
the given folder, which the lookup reads before the shipped ones.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Iterator, Sequence

from ..typing_aliases import PathLike
from . import cache, waves
from .batch import case_label
from .starts import start_solution_keys

if TYPE_CHECKING:
    from ..suite_spec import Suite
    from .solver import OptimalSolution


def unconverged(problems: Sequence[dict[str, Any]], folder: PathLike
                ) -> dict[str, tuple[dict[str, Any], OptimalSolution]]:
    """{key: (problem, its cached solution)} of the problems whose cached solution did not converge,
    once per key."""
    out: dict[str, tuple[dict[str, Any], OptimalSolution]] = {}
    for prob in problems:
        key = cache.problem_key(prob)
        if key not in out:
            old = cache.lookup(key, [folder])
            if old is not None and not old.converged:
                out[key] = (prob, old)
    return out


def _solve_and_keep(prob: dict[str, Any], folder: str, start_solutions: dict[str, OptimalSolution]
                    ) -> tuple[str, OptimalSolution]:
    """A worker of `waves.solve_in_waves`: solve, and save the solution only where it converged."""
    key, new = waves.solve_problem(prob, start_solutions)
    if new.converged:
        cache.save(folder, key, new)
    return key, new


def retry(problems: Sequence[dict[str, Any]], folder: PathLike, jobs: int = 1
          ) -> Iterator[tuple[dict[str, Any], OptimalSolution, OptimalSolution, bool]]:
    """(problem, old solution, new solution, kept) for each unconverged problem as its solve finishes;
    a kept (converged) solution is saved into `folder` before it is yielded.

    In chain order: a problem that starts from another retried one ("solution:KEY", a front's chain)
    is solved after it, from the solution that stays for it (the new one where kept, else the old), as
    a fresh solve of the chain would start. A problem with a start solution that is not cached at all
    is left out: the campaign itself solves it first."""
    found_old = unconverged(problems, folder)
    pending = {key: prob for key, (prob, _) in found_old.items()}
    old = {key: sol for key, (_, sol) in found_old.items()}
    found: dict[str, OptimalSolution] = {}
    for key, prob in list(pending.items()):
        for need in start_solution_keys(prob.get("starts", ())):
            if need not in old:
                sol = cache.lookup(need, [folder])
                if sol is None:
                    del pending[key]
                    found[key] = old[key]  # its dependents start from its old solution
                    break
                found[need] = sol
    problem_of = dict(pending)

    def stays(key: str, new: OptimalSolution) -> OptimalSolution:
        return new if new.converged else old[key]

    for key, new in waves.solve_in_waves(pending, found, _solve_and_keep, folder, jobs=jobs, record=stays):
        yield problem_of[key], old[key], new, bool(new.converged)


def retry_suite(suite: Suite, folder: PathLike, jobs: int) -> Iterator[str]:
    """`vts-rl optimal --retry-unconverged`: a line per retried problem, then the count."""
    from ..benchmark.run import optimal_problems

    tried = kept = 0
    for prob, was, new, ok in retry([prob for _, prob in optimal_problems(suite)], folder, jobs=jobs):
        yield retry_line(prob, was, new, ok)
        tried, kept = tried + 1, kept + ok
    yield f"{tried} unconverged problems solved again, {kept} now converged (saved in {folder})"


def retry_line(prob: dict[str, Any], old: OptimalSolution, new: OptimalSolution, kept: bool) -> str:
    return (f"{case_label(prob)}: was {old.total_energy_j:.6g} J ({old.solver_status}), now "
            f"{new.total_energy_j:.6g} J ({new.solver_status}, {new.solve_time_s:.0f} s): "
            + ("kept" if kept else "not converged, the old one stays"))
