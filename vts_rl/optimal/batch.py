"""The optimal-control problems of a benchmark suite, solved in parallel worker processes and cached.

For every (scenario, reference, seed) episode of the suite (or of the scenarios and seeds its
`optimal` section names): the least energy from the episode's own
start with the episode's true plant, at the suite's tracking tolerance (default: RMS error no larger
than the antiresonance baseline's on that episode). For every reference, on the first of those scenarios
and seeds (or on every one of those episodes, `front_episodes: all`): the energy-versus-RMS-error front at
the suite's `front_rms_deg` tolerances, chained from the episode's own problem: each looser bound started
from the solution of its tighter neighbour (feasible for it), each tighter bound from its looser one (and
from the rollouts where that does not converge).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Iterator, Sequence

from ..errors import UserError
from ..suite_spec import FRONT_CHAIN_TIGHTEST_FIRST, Suite, reference_label
from ..typing_aliases import PathLike
from . import cache, checkpoint, waves
from .front import RMS_MATCH_REL
from .solver import solve
from .starts import (
    BARRIER_SUFFIX,
    IF_NOT_CONVERGED,
    solution_key,
    solution_start,
    split_barrier,
    start_solution_keys,
    with_barriers,
)

if TYPE_CHECKING:
    from ..references import Reference
    from .solver import OptimalSolution


TOLERANCE_DIGITS = 6  # tolerances from measured errors are rounded up to 1e-6 deg (stable cache keys)
# Suite solves start from the two rollouts that carry information about the reference (the law and
# the best constant stiffness); the mid-range constant start of `solve` is left out for compute:
# a 10 s episode problem takes minutes per start here (docs/optimal.md).
SUITE_STARTS = ("oracle", "antiresonance")


def tolerance_deg(measured_rms_deg: float) -> float:
    """A measured RMS error rounded *up* to 1e-6 deg: never tighter than the baseline's own error."""
    scale = 10 ** TOLERANCE_DIGITS
    return math.ceil(measured_rms_deg * scale) / scale


def problem_reference(reference: dict[str, Any]) -> dict[str, Any]:
    """A suite's reference as a problem holds it: without its `name` (a label, no part of the problem)."""
    return {k: v for k, v in reference.items() if k != "name"}


def problem(reference: dict[str, Any] | Reference, scenario: str, seed: int, tracking: str | dict[str, float],
            episode_steps: int, control_hz: float = 100.0, initial_state: str = "episode",
            starts: Sequence[str] = SUITE_STARTS, barrier_mu: Sequence[float] = ()) -> dict[str, Any]:
    """The keyword arguments of `solve` for one suite case (also the cache key's content; a suite's
    `name` for the reference is a label, not part of the problem); each start again at each barrier of
    `barrier_mu` (`with_barriers`)."""
    if isinstance(reference, dict):
        reference = problem_reference(reference)
    return {"reference": reference, "duration_s": episode_steps / control_hz, "control_hz": control_hz,
            "tracking": tracking, "initial_state": initial_state, "env_kwargs": {"scenario": scenario},
            "seed": seed, "params": None, "stiffness": "free", "starts": with_barriers(starts, barrier_mu)}


def suite_problems(suite: Suite, tolerance_rms_deg: dict) -> list:
    """[(purpose, problem)]: the `optimal` method's episodes, then the fronts.

    tolerance_rms_deg: {(scenario, reference label, seed): RMS error [deg] of the tolerance baseline}.
    """
    opt = suite.optimal
    assert opt is not None, "suite_problems: the suite names no optimal method"
    steps = suite.episode_steps
    scenarios, seeds = suite.optimal_cases()
    out = []
    refs = suite.optimal_references()
    for scenario in scenarios:
        for spec in refs:
            for seed in seeds:
                tol = tolerance_deg(tolerance_rms_deg[(scenario, spec.label, seed)])
                out.append(("episode", problem(spec.as_dict(), scenario, seed, {"rms_deg": tol}, steps,
                                               barrier_mu=opt.barrier_mu)))
    chain = _front_problems_tightest_first if opt.front_chain == FRONT_CHAIN_TIGHTEST_FIRST else _front_problems
    fronts = [(scenarios[0], seeds[0])] if opt.front_episodes == "first" else [(sc, sd) for sc in scenarios
                                                                                for sd in seeds]
    for front_scenario, front_seed in fronts:
        for spec in refs:
            out += chain(spec.as_dict(), front_scenario, front_seed, opt.front_rms_deg, steps,
                         tolerance_deg(tolerance_rms_deg[(front_scenario, spec.label, front_seed)]), opt.barrier_mu)
    return out


def _front_problems(ref: dict, scenario: str, seed: int, bounds_deg: Sequence[float], steps: int,
                    episode_tol: float, barrier_mu: Sequence[float] = ()) -> list:
    """One episode's front, chained from the episode's own problem at `episode_tol` (solved from the
    baseline rollouts): each looser bound starts from the solution of the next tighter one (feasible for
    it); each tighter bound from that of the next looser one (a nearby trajectory) and, where that does
    not converge, from the rollouts too (`starts.IF_NOT_CONVERGED`).

    Why the tighter bounds go down from the episode's bound: started from the rollouts (0.1-0.4 deg off at
    the tightest bounds) or from a tighter bound's stopped iterate, 15 of benchmark v2's 48 solves at
    0.02 deg stopped, some at 0.3-0.9 deg; from the 0.05 deg solution the two tried (0.3 Hz and 3.1 Hz
    sines, stopped at 0.80 and 0.28 deg) converged. Why the fallback: where the episode's bound is one
    the law does not track at (gait references, 2.9-23 deg), the first steps down stopped (gait hip
    1.2 Hz at 2 deg, gait knee 1 Hz at 1 deg) where the upward chain had converged. The least energy at a
    bound stays the least over it and every tighter bound (`least_energy_found`): the front is monotone."""
    own = problem(ref, scenario, seed, {"rms_deg": episode_tol}, steps, barrier_mu=barrier_mu)
    out = []
    for side, fallback in ((sorted(float(t) for t in bounds_deg if t >= episode_tol), ()),
                           (sorted((float(t) for t in bounds_deg if t < episode_tol), reverse=True),
                            (IF_NOT_CONVERGED, *SUITE_STARTS))):
        previous = own
        for tol in side:
            prob = problem(ref, scenario, seed, {"rms_deg": tol}, steps,
                           starts=[solution_start(cache.problem_key(previous)), *fallback], barrier_mu=barrier_mu)
            out.append(("front", prob))
            previous = prob
    return out


def _front_problems_tightest_first(ref: dict, scenario: str, seed: int, bounds_deg: Sequence[float], steps: int,
                                   episode_tol: float, barrier_mu: Sequence[float] = ()) -> list:
    """One episode's front as solved before 2026-12-24 (`front_chain: tightest_first`, kept so that the
    fronts shipped that way stay valid): each bound started from the solution of the next tighter one
    solved (the episode's own problem at `episode_tol` among them), the tightest from the rollouts."""
    out = []
    tighter = {episode_tol: problem(ref, scenario, seed, {"rms_deg": episode_tol}, steps, barrier_mu=barrier_mu)}
    for tol in sorted(float(t) for t in bounds_deg):
        below = [b for b in tighter if b < tol]
        starts = [solution_start(cache.problem_key(tighter[max(below)]))] if below else SUITE_STARTS
        prob = problem(ref, scenario, seed, {"rms_deg": tol}, steps, starts=starts, barrier_mu=barrier_mu)
        tighter[tol] = prob
        out.append(("front", prob))
    return out


def _rms_bound_deg(prob: dict[str, Any]) -> float | None:
    tracking = prob["tracking"]
    return float(tracking["rms_deg"]) if isinstance(tracking, dict) and "rms_deg" in tracking else None


def case_label(prob: dict[str, Any]) -> str:
    """A problem's case in one line: "scenario | reference | seed N | tracking bound"."""
    ref = prob["reference"]
    label = reference_label(ref) if isinstance(ref, dict) else type(ref).__name__
    rms_deg = _rms_bound_deg(prob)
    bound = f"RMS <= {rms_deg:g} deg" if rms_deg is not None else str(prob["tracking"])
    scenario = (prob.get("env_kwargs") or {}).get("scenario", "nominal")
    return f"{scenario} | {label} | seed {prob['seed']} | {bound}"


def finished_line(solution: OptimalSolution) -> str:
    """One line per finished solve for a long campaign's log: the case (the solution's problem), its
    energy [J] at its RMS error [deg], IPOPT's status and the wall time [s]."""
    line = (f"solved {case_label(solution.problem)}: "
            f"{solution.total_energy_j:.6g} J at {solution.rms_error_deg:.4g} deg, {solution.solver_status}, "
            f"{solution.solve_time_s:.0f} s")
    attempts = solution.attempts
    if len(attempts) > 1 or any(solution_key(a["start"]) is not None for a in attempts):
        # where the starts end apart, the problem has several local optima
        line += " (starts: " + ", ".join(
            f"{start_label(a['start'])} {a['total_energy_j']:.4g} J" + ("" if a["converged"] else " not converged")
            for a in attempts) + ")"
    return line


def start_label(start: str) -> str:
    """A start's name for a log line: a "solution:KEY" start by the key's first 10 digits (and its
    barrier suffix)."""
    base, mu = split_barrier(start)
    key = solution_key(base)
    if key is None:
        return start
    return f"solution {key[:10]}" + ("" if mu is None else f"{BARRIER_SUFFIX}{mu:g}")


def starts_spread(solution: OptimalSolution) -> tuple[float, float] | None:
    """(least, largest) energy [J] of the converged starts of a solve; None with fewer than two.
    Far apart: IPOPT found different local optima, and the solution is the best found, an upper
    bound on the least energy rather than a certified minimum."""
    energies = [max(a["total_energy_j"], 0.0) for a in solution.attempts if a["converged"]]
    return (min(energies), max(energies)) if len(energies) >= 2 else None


def least_energy_found(problems: Sequence[dict[str, Any]], solutions: dict[str, OptimalSolution]) -> dict[str, str]:
    """{problem key: key of the solution to report for it}: the best of the solutions of the same
    episode (every argument equal but the RMS bound) whose bound is no looser than its own.

    Why: a trajectory that meets RMS <= b' meets every looser bound b >= b', so the least energy
    found at b is the least over all of them. The solver finds local optima; without this a front
    point at 1 deg could show more energy than the episode's own solution at 0.2 deg, a front that
    rises as the bound loosens. "Best" is the solver's own rule: converged before not, then the
    least energy. A tighter solve counts only where its trajectory meets this bound (a stopped
    iterate may miss its own by far: a 0.01 deg solve that ended at 0.22 deg is no answer at 0.05 deg).
    A problem without an RMS bound keeps its own solution."""
    # (key, episode, bound): the episode is the problem but its bound and the solver's starts
    entries = [(cache.problem_key(prob), cache.problem_key({**prob, "tracking": None, "starts": None}),
                _rms_bound_deg(prob)) for prob in problems]
    by_case: dict[str, list[tuple[float, str]]] = {}
    for key, case, bound in entries:
        if bound is not None:
            by_case.setdefault(case, []).append((bound, key))
    chosen = {}
    for key, case, bound in entries:
        if bound is None:
            chosen[key] = key
            continue
        feasible = [k for b, k in by_case[case]
                    if b <= bound and solutions[k].rms_error_deg <= bound * (1.0 + RMS_MATCH_REL)]
        # max over (converged, -energy); the own key first, so that a tie keeps it
        chosen[key] = max([key] + [k for k in feasible if k != key],
                          key=lambda k: (solutions[k].converged, -solutions[k].total_energy_j))
    return chosen


def _solve_and_save(prob: dict, folder: str, start_solutions: dict[str, OptimalSolution]):
    key = cache.problem_key(prob)
    found = cache.lookup(key, [folder])
    if found is not None:  # solved meanwhile by another run sharing the folder
        return key, found
    partial = checkpoint.partial_dir(folder, key)  # an interrupted solve resumes at its next start
    solution = solve(**prob, checkpoint_dir=partial, start_solutions=start_solutions)
    cache.save(folder, key, solution)
    checkpoint.remove(partial)
    return key, solution


def solve_all(problems: Sequence[dict[str, Any]], folder: PathLike, jobs: int | None = None, progress: bool = True,
              backend: str = "local", address: str | None = None) -> dict[str, OptimalSolution]:
    """{key: solution} for every problem: cached ones loaded, the rest solved in `jobs` worker
    processes (default: the machine's cores) and saved into `folder` as each finishes, so an
    interrupted run resumes where it stopped; a solve interrupted between its starts resumes at its
    next start (`checkpoint`, in FOLDER.partial). A problem that starts from another's solution
    ("solution:KEY", the fronts) is solved once that one is. With backend "ray" the solves are Ray
    tasks (`address`: a running cluster, default a local Ray) and the driver saves their solutions
    (no start checkpoints: a task may run on another machine)."""
    from tqdm import tqdm

    found: dict[str, OptimalSolution] = {}
    missing: dict[str, dict[str, Any]] = {}
    for prob in problems:
        key = cache.problem_key(prob)
        sol = cache.lookup(key, [folder])
        if sol is not None:
            found[key] = sol
        else:
            missing.setdefault(key, prob)
    for key, prob in missing.items():
        absent = [k for k in start_solution_keys(prob.get("starts", ())) if k not in found and k not in missing]
        if absent:
            raise UserError(f"optimal: {case_label(prob)} starts from the solution of problem {absent[0]}, which is "
                            "neither solved nor among the problems")
    if not missing:
        return found
    solver = _solved_by_ray if backend == "ray" else _solved_locally
    with tqdm(total=len(missing), desc="optimal-control solves", unit="solve", disable=not progress) as bar:
        for _, sol in solver(missing, found, folder, jobs=jobs, address=address):  # each adds to `found`
            bar.update()
            if progress:
                bar.write(finished_line(sol))
    return found


def _solved_by_ray(missing: dict[str, dict[str, Any]], found: dict[str, OptimalSolution], folder: PathLike,
                   jobs: int | None, address: str | None) -> Iterator[tuple[str, OptimalSolution]]:
    """(key, solution) as each Ray task finishes; the driver saves it (workers may be elsewhere). In
    waves: the problems whose start solutions are known, then those that start from theirs."""
    from ..distributed import ray_as_completed

    while missing:
        wave = waves.ready(missing, found)
        for _, (key, sol) in ray_as_completed(waves.solve_problem, wave, address=address):
            cache.save(folder, key, sol)
            found[key] = sol
            yield key, sol


def _solved_locally(missing: dict[str, dict[str, Any]], found: dict[str, OptimalSolution], folder: PathLike,
                    jobs: int | None, address: str | None) -> Iterator[tuple[str, OptimalSolution]]:
    """(key, solution) as each solve finishes in `jobs` worker processes, each saved by its worker
    (`_solve_and_save`: an interrupted solve resumes at its next start)."""
    yield from waves.solve_in_waves(missing, found, _solve_and_save, folder, jobs=jobs)
