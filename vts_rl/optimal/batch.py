"""The optimal-control problems of a benchmark suite, solved in parallel worker processes and cached.

For every (scenario, reference, seed) episode of the suite: the least energy from the episode's own
start with the episode's true plant, at the suite's tracking tolerance (default: RMS error no larger
than the antiresonance baseline's on that episode). For every reference, on the first scenario and
seed: the energy-versus-RMS-error front at the suite's `front_rms_deg` tolerances.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import TYPE_CHECKING, Any, Iterator, Sequence

from ..typing_aliases import PathLike
from . import cache, checkpoint
from .solver import solve

if TYPE_CHECKING:
    from ..references import Reference
    from .solver import OptimalSolution


DEFAULT_FRONT_RMS_DEG = (0.1, 0.2, 0.5, 1.0)
TOLERANCE_DIGITS = 6  # tolerances from measured errors are rounded up to 1e-6 deg (stable cache keys)
# Suite solves start from the two rollouts that carry information about the reference (the law and
# the best constant stiffness); the mid-range constant start of `solve` is left out for compute:
# a 10 s episode problem takes minutes per start here (docs/optimal.md).
SUITE_STARTS = ("oracle", "antiresonance")


def tolerance_deg(measured_rms_deg: float) -> float:
    """A measured RMS error rounded *up* to 1e-6 deg: never tighter than the baseline's own error."""
    scale = 10 ** TOLERANCE_DIGITS
    return math.ceil(measured_rms_deg * scale) / scale


def problem(reference: dict[str, Any] | Reference, scenario: str, seed: int, tracking: str | dict[str, float],
            episode_steps: int, control_hz: float = 100.0, initial_state: str = "episode") -> dict[str, Any]:
    """The keyword arguments of `solve` for one suite case (also the cache key's content; a suite's
    `name` for the reference is a label, not part of the problem)."""
    if isinstance(reference, dict):
        reference = {k: v for k, v in reference.items() if k != "name"}
    return {"reference": reference, "duration_s": episode_steps / control_hz, "control_hz": control_hz,
            "tracking": tracking, "initial_state": initial_state, "env_kwargs": {"scenario": scenario},
            "seed": seed, "params": None, "stiffness": "free", "starts": list(SUITE_STARTS)}


def suite_problems(suite: dict, tolerance_rms_deg: dict) -> list:
    """[(purpose, problem)]: the `optimal` method's episodes, then the fronts.

    tolerance_rms_deg: {(scenario, reference label, seed): RMS error [deg] of the tolerance baseline}.
    """
    from ..benchmark.suite import reference_label

    opt = suite["optimal"]
    steps = suite["episode_steps"]
    out = []
    for scenario in suite["scenarios"]:
        for ref in suite["references"]:
            for seed in suite["seeds"]:
                tol = tolerance_deg(tolerance_rms_deg[(scenario, reference_label(ref), seed)])
                out.append(("episode", problem(ref, scenario, seed, {"rms_deg": tol}, steps)))
    for ref in suite["references"]:
        for tol in opt["front_rms_deg"]:
            out.append(("front", problem(ref, suite["scenarios"][0], suite["seeds"][0], {"rms_deg": float(tol)},
                                         steps)))
    return out


def case_label(prob: dict[str, Any]) -> str:
    """A problem's case in one line: "scenario | reference | seed N | tracking bound"."""
    from ..benchmark.suite import reference_label

    ref = prob["reference"]
    label = reference_label(ref) if isinstance(ref, dict) else type(ref).__name__
    tracking = prob["tracking"]
    bound = f"RMS <= {tracking['rms_deg']:g} deg" if isinstance(tracking, dict) and "rms_deg" in tracking \
        else str(tracking)
    scenario = (prob.get("env_kwargs") or {}).get("scenario", "nominal")
    return f"{scenario} | {label} | seed {prob['seed']} | {bound}"


def finished_line(solution: OptimalSolution) -> str:
    """One line per finished solve for a long campaign's log: the case (the solution's problem), its
    energy [J] at its RMS error [deg], IPOPT's status and the wall time [s]."""
    line = (f"solved {case_label(solution.problem)}: "
            f"{solution.total_energy_j:.6g} J at {solution.rms_error_deg:.4g} deg, {solution.solver_status}, "
            f"{solution.solve_time_s:.0f} s")
    if len(solution.attempts) > 1:  # where the starts end apart, the problem has several local optima
        line += " (starts: " + ", ".join(
            f"{a['start']} {a['total_energy_j']:.4g} J" + ("" if a["converged"] else " not converged")
            for a in solution.attempts) + ")"
    return line


def starts_spread(solution: OptimalSolution) -> tuple[float, float] | None:
    """(least, largest) energy [J] of the converged starts of a solve; None with fewer than two.
    Far apart: IPOPT found different local optima, and the solution is the best found, an upper
    bound on the least energy rather than a certified minimum."""
    energies = [max(a["total_energy_j"], 0.0) for a in solution.attempts if a["converged"]]
    return (min(energies), max(energies)) if len(energies) >= 2 else None


def _rms_bound_deg(prob: dict[str, Any]) -> float | None:
    tracking = prob["tracking"]
    return float(tracking["rms_deg"]) if isinstance(tracking, dict) and "rms_deg" in tracking else None


def least_energy_found(problems: Sequence[dict[str, Any]], solutions: dict[str, OptimalSolution]) -> dict[str, str]:
    """{problem key: key of the solution to report for it}: the best of the solutions of the same
    episode (every argument equal but the RMS bound) whose bound is no looser than its own.

    Why: a trajectory that meets RMS <= b' meets every looser bound b >= b', so the least energy
    found at b is the least over all of them. The solver finds local optima; without this a front
    point at 1 deg could show more energy than the episode's own solution at 0.2 deg, a front that
    rises as the bound loosens. "Best" is the solver's own rule: converged before not, then the
    least energy. A problem without an RMS bound keeps its own solution."""
    def case(prob):
        return cache.problem_key({**prob, "tracking": None})

    by_case: dict[str, list[tuple[float, str]]] = {}
    for prob in problems:
        bound = _rms_bound_deg(prob)
        if bound is not None:
            by_case.setdefault(case(prob), []).append((bound, cache.problem_key(prob)))
    chosen = {}
    for prob in problems:
        key, bound = cache.problem_key(prob), _rms_bound_deg(prob)
        if bound is None:
            chosen[key] = key
            continue
        feasible = [k for b, k in by_case[case(prob)] if b <= bound]
        # max over (converged, -energy); the own key first, so that a tie keeps it
        chosen[key] = max([key] + [k for k in feasible if k != key],
                          key=lambda k: (solutions[k].converged, -solutions[k].total_energy_j))
    return chosen


def _solve_and_save(prob: dict, folder: str):
    key = cache.problem_key(prob)
    found = cache.lookup(key, [folder])
    if found is not None:  # solved meanwhile by another run sharing the folder
        return key, found
    partial = checkpoint.partial_dir(folder, key)  # an interrupted solve resumes at its next start
    solution = solve(**prob, checkpoint_dir=partial)
    cache.save(folder, key, solution)
    checkpoint.remove(partial)
    return key, solution


def _solve(prob: dict):
    return cache.problem_key(prob), solve(**prob)


def solve_all(problems: Sequence[dict[str, Any]], folder: PathLike, jobs: int | None = None, progress: bool = True,
              backend: str = "local", address: str | None = None) -> dict[str, OptimalSolution]:
    """{key: solution} for every problem: cached ones loaded, the rest solved in `jobs` worker
    processes (default: the machine's cores) and saved into `folder` as each finishes, so an
    interrupted run resumes where it stopped; a solve interrupted between its starts resumes at its
    next start (`checkpoint`, in FOLDER.partial). With backend "ray" the solves are Ray tasks
    (`address`: a running cluster, default a local Ray) and the driver saves their solutions (no
    start checkpoints: a task may run on another machine)."""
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
    if not missing:
        return found
    if backend == "ray":
        solved = _solved_by_ray(list(missing.values()), folder, address)
    else:
        solved = _solved_locally(list(missing.values()), folder, jobs)
    with tqdm(total=len(missing), desc="optimal-control solves", unit="solve", disable=not progress) as bar:
        for key, sol in solved:
            found[key] = sol
            bar.update()
            if progress:
                bar.write(finished_line(sol))
    return found


def _solved_by_ray(problems: list[dict[str, Any]], folder: PathLike, address: str | None
                   ) -> Iterator[tuple[str, OptimalSolution]]:
    """(key, solution) as each Ray task finishes; the driver saves it (workers may be elsewhere)."""
    from ..distributed import ray_as_completed

    for _, (key, sol) in ray_as_completed(_solve, [(p,) for p in problems], address=address):
        cache.save(folder, key, sol)
        yield key, sol


def _solved_locally(problems: list[dict[str, Any]], folder: PathLike, jobs: int | None
                    ) -> Iterator[tuple[str, OptimalSolution]]:
    """(key, solution) as each solve finishes in `jobs` worker processes, each saved by its worker."""
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(problems)))
    if jobs == 1:
        for prob in problems:
            yield _solve_and_save(prob, str(folder))
        return
    # One thread per worker: the workers share the cores (numba, BLAS).
    saved = {k: os.environ.get(k) for k in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")}
    os.environ.update({k: "1" for k in saved})
    try:
        import multiprocessing

        with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = [pool.submit(_solve_and_save, prob, str(folder)) for prob in problems]
            for fut in as_completed(futures):
                yield fut.result()
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
