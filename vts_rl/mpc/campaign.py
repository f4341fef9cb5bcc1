"""A suite's MPC episodes computed ahead of the benchmark: `vts-rl mpc --suite S --out DIR [--jobs N]`.

The benchmark computes a missing MPC episode itself (one process, seconds each); this computes all of
a suite's at once, one episode per task in `jobs` worker processes (one thread each) or as Ray tasks,
each saved as it finishes, so an interrupted campaign resumes where it stopped. `--status` lists what
the caches hold.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterator, Sequence

from ..methods import is_mpc
from ..typing_aliases import PathLike
from . import episodes

if TYPE_CHECKING:
    from ..suite_spec import Suite

ENV_ID = "vts_rl/VTS-v0"


def suite_problems(suite: Suite) -> list[dict[str, Any]]:
    """Every MPC episode problem of a suite: its MPC baselines on each scenario, reference and seed, and
    on each ladder level (the episodes `benchmark.metrics.method_metrics` replays)."""
    from ..benchmark.ladders import level_kwargs

    names = [b for b in suite.baselines if is_mpc(b)]
    steps = suite.episode_steps
    out = [episodes.problem_of(name, ENV_ID, {"scenario": sc}, ref.as_dict(), seed, steps)
           for name in names for sc in suite.scenarios for ref in suite.references for seed in suite.seeds]
    if suite.ladders is not None:
        refs = [suite.references[j] for j in suite.ladders.references]
        out += [episodes.problem_of(name, ENV_ID, level_kwargs(p, level), ref.as_dict(), seed, steps)
                for name in names for p, levels in suite.ladders.levels for level in levels
                for ref in refs for seed in suite.seeds]
    return out


def missing_problems(problems: Sequence[dict[str, Any]], folder: PathLike) -> list[dict[str, Any]]:
    """The problems no cache holds, each episode once: level 0 of the friction, mismatch and noise ladders is
    the same episode (no perturbation drawn: `ladders.level_kwargs` gives {} for each), one key."""
    out: dict[str, dict[str, Any]] = {}
    for prob in problems:
        key = episodes.episode_key(prob)
        if key not in out and episodes.lookup(key, [folder]) is None:
            out[key] = prob
    return list(out.values())


def _label(problem: dict[str, Any]) -> str:
    ref = problem["reference"]
    kind = ref.get("kind", "?")
    freq = ref.get("frequency_hz", ref.get("frequencies_hz", ""))
    return f"{problem['method']:10} {str(problem['env_kwargs']):40.40} {kind} {freq} seed {problem['seed']}"


def status_lines(suite: Suite, folder: PathLike) -> list[str]:
    """One line per problem (cached: its solver summary; else missing), then the count."""
    lines, done = [], 0
    problems = suite_problems(suite)
    for prob in problems:
        ep = episodes.lookup(episodes.episode_key(prob), [folder])
        if ep is None:
            lines.append(f"missing  {_label(prob)}")
            continue
        done += 1
        s = ep.solver_summary()
        lines.append(f"cached   {_label(prob)}  median {s['solve_time_median_ms']:.1f} ms, p99 "
                     f"{s['solve_time_p99_ms']:.1f} ms, {s['solver_fallback_steps']} fallback steps")
    return lines + [f"{done} of {len(problems)} MPC episodes cached"]


def _compute_and_save(problem: dict[str, Any], folder: str) -> dict[str, Any]:
    key = episodes.episode_key(problem)
    episodes.save(folder, key, episodes.run_live([problem])[0])
    return problem


def _computed_locally(missing: Sequence[dict[str, Any]], folder: Path, jobs: int) -> Iterator[dict[str, Any]]:
    if jobs == 1:
        for prob in missing:
            yield _compute_and_save(prob, str(folder))
        return
    from ..interrupt import sigterm_as_interrupt
    from ..workers import one_thread_each, stop_workers

    with one_thread_each(), ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        try:
            with sigterm_as_interrupt():
                running = {pool.submit(_compute_and_save, prob, str(folder)) for prob in missing}
                while running:
                    done, running = wait(running, return_when=FIRST_COMPLETED)
                    for fut in done:
                        yield fut.result()
        except BaseException:
            stop_workers(pool)  # each finished episode is saved: the next run resumes there
            raise


def _computed_by_ray(missing: Sequence[dict[str, Any]], folder: Path, address: str | None
                     ) -> Iterator[dict[str, Any]]:
    from ..distributed import ray_as_completed

    for _, ep in ray_as_completed(_run_one, [(p,) for p in missing], address=address):
        episodes.save(folder, episodes.episode_key(ep.problem), ep)  # the driver saves: workers may be elsewhere
        yield ep.problem


def _run_one(problem: dict[str, Any]) -> episodes.MPCEpisode:
    return episodes.run_live([problem])[0]


def compute_all(suite: Suite, folder: PathLike, jobs: int | None = None, backend: str = "local",
                address: str | None = None, progress: bool = True) -> tuple[int, int]:
    """Compute the suite's missing MPC episodes into `folder`; (computed, already cached)."""
    from tqdm import tqdm

    folder = Path(folder)
    problems = suite_problems(suite)
    missing = missing_problems(problems, folder)
    if not missing:
        return 0, len(problems)
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(missing)))
    finished = (_computed_by_ray(missing, folder, address) if backend == "ray"
                else _computed_locally(missing, folder, jobs))
    with tqdm(total=len(missing), desc="MPC episodes", unit="episode", disable=not progress) as bar:
        for prob in finished:
            bar.update()
            if progress:
                bar.write(f"done     {_label(prob)}")
    return len(missing), len(problems) - len(missing)  # computed, and the rest (cached, or a repeat of one)
