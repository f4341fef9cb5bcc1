"""Where a suite's optimal-control campaign stands: which problems the caches hold, which are
missing (with the starts an interrupted solve has checkpointed), the solve times, and how often the
starts of a solve end at different local optima (`vts-rl optimal --status`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..typing_aliases import PathLike
from . import cache, checkpoint
from .batch import case_label, finished_line, start_label, starts_spread
from .starts import start_solution_keys

if TYPE_CHECKING:
    from ..suite_spec import Suite
    from .solver import OptimalSolution

NEGLIGIBLE_J = 1e-6  # energies below this are "~0 J" (a free resonance), not divided by


def status_lines(suite: Suite, folder: PathLike) -> list[str]:
    """One line per problem of the suite's optimal method (solved: its log line; else missing), then
    the count, the solve times and the starts' spread. The caches are `folder`, then the shipped
    ones; solves nothing, writes nothing. The tolerances need the tolerance baseline's episodes,
    which are run (seconds)."""
    from ..benchmark.run import optimal_problems

    found = [(purpose, prob, cache.lookup(cache.problem_key(prob), [folder]))
             for purpose, prob in optimal_problems(suite)]
    by_key = {cache.problem_key(prob): (prob, sol) for _, prob, sol in found}
    lines = []
    for purpose, prob, sol in found:
        line = status_line(purpose, prob, sol, folder)
        if sol is None:  # a front point waits for the solve it starts from
            for key in start_solution_keys(prob.get("starts", ())):
                if key in by_key and by_key[key][1] is None:
                    line += f" (waits for the {by_key[key][0]['tracking']['rms_deg']:g} deg solve it starts from)"
        lines.append(line)
    solved = [sol for _, _, sol in found if sol is not None]
    return lines + summary_lines(solved, len(found))


def summary_lines(solved: list[OptimalSolution], n_problems: int) -> list[str]:
    """The count and solve times of the solved problems, and where their starts ended apart."""
    times = np.array([sol.solve_time_s for sol in solved])
    line = f"{len(times)} of {n_problems} solved"
    if len(times):
        line += (f"; solve time min {times.min():.0f} s, median {np.median(times):.0f} s, "
                 f"max {times.max():.0f} s, total {times.sum() / 3600:.1f} h")
    lines = [line]
    by_solver: dict[str, list] = {}
    for sol in solved:  # a problem's solver: its attempts' (IPOPT for the older shipped ones)
        by_solver.setdefault("/".join(sorted({a.get("solver", "ipopt") for a in sol.attempts})), []).append(sol)
    for solver, sols in sorted(by_solver.items()):
        t = np.array([sol.solve_time_s for sol in sols])
        lines.append(f"{solver}: {len(sols)} problems, solve time median {np.median(t):.1f} s, 99th percentile "
                     f"{np.percentile(t, 99):.1f} s, max {t.max():.1f} s; converged {sum(s.converged for s in sols)}"
                     f" of {len(sols)}")
    spreads = [x for x in (starts_spread(sol) for sol in solved) if x is not None]
    if spreads:
        apart = [(low, high) for low, high in spreads if high > 1.01 * low + NEGLIGIBLE_J]
        ratios = [high / low for low, high in apart if low > NEGLIGIBLE_J]
        line = f"{len(spreads)} solved from two converged starts; they end more than 1 % apart on {len(apart)}"
        if ratios:
            line += f" (largest over least energy: median {np.median(ratios):.3g}x, max {max(ratios):.3g}x"
            line += f"; {len(apart) - len(ratios)} with one start at ~0 J)" if len(ratios) < len(apart) else ")"
        lines.append(line + (": local optima, each solution the best found" if apart else ""))
    return lines


def status_line(purpose: str, prob: dict[str, Any], solution: OptimalSolution | None,
                folder: PathLike | None = None) -> str:
    """One line per problem of a campaign: its case and, if a cache holds it, what `finished_line`
    says; else "missing", with the starts already checkpointed in `folder`'s partial folder."""
    if solution is not None:
        return f"{purpose:7} {finished_line(solution)}"
    line = f"{purpose:7} missing {case_label(prob)}"
    if folder is not None:
        partial = checkpoint.partial_dir(folder, cache.problem_key(prob))
        done = checkpoint.finished_attempts(partial, prob.get("starts", ()))
        if done:
            line += " (started; checkpointed: " + ", ".join(
                f"{start_label(name)} {a['total_energy_j']:.4g} J, {a['solve_time_s']:.0f} s"
                for name, a in done.items()) + ")"
    return line
