"""rliable's interval estimates as arrays: the same numbers, bit for bit, in milliseconds.

rliable's IQM interval and probability of improvement loop in Python over the bootstrap resamples (1.2 s
per 5 x 44 interval, 32 s per probability of improvement here); these draw the resamples in rliable's own
order from the generator rliable seeds and reduce them as arrays (tests/test_verdicts.py compares them with
rliable's results).
"""

from __future__ import annotations

import contextlib
import warnings
from typing import Callable, Iterator

import numpy as np
from rliable import metrics
from scipy import stats

from ..typing_aliases import ArrayLike

BOOTSTRAP_REPS = 2000


@contextlib.contextmanager
def rliable_random(seed: int) -> Iterator[np.random.RandomState]:
    """rliable's stratified bootstrap draws its indices from numpy's *global* generator
    (`StratifiedBootstrap.update_indices` calls np.random.choice; the random_state it takes is not used
    there), so the same intervals on every run need that generator seeded: it is, and restored after.
    arch's warning that RandomState is deprecated is silenced here only."""
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            yield np.random.RandomState(seed)
    finally:
        np.random.set_state(state)


def iqm_interval(scores: np.ndarray, seed: int = 0) -> tuple[float, float, float]:
    """rliable: IQM of a (runs x tasks) matrix and its stratified-bootstrap 95 % interval.

    The numbers of `rliable.library.get_interval_estimates` (stratified bootstrap, percentile method,
    BOOTSTRAP_REPS, indices drawn from numpy's generator seeded with `seed`, as `rliable_random` seeds
    it), bit for bit (tests/test_verdicts.py), with the resamples drawn and reduced as arrays: rliable
    loops in Python over them (1.2 s per interval of 5 x 44 here, 27 ms this way)."""
    x = np.asarray(scores, dtype=float)
    results = stratified_resamples(x, seed, lambda boot: stats.trim_mean(boot.reshape(len(boot), -1), 0.25, axis=1))
    return (float(metrics.aggregate_iqm(x)), *percentile_interval(results))


def stratified_resamples(x: np.ndarray, seed: int, statistic: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """`statistic` of each of BOOTSTRAP_REPS stratified resamples of x (runs x tasks): runs drawn with
    replacement within each task, in the order rliable's `StratifiedBootstrap.update_indices` draws them
    (one np.random.choice of shape (runs, tasks) per resample, consecutively from the seeded generator)."""
    runs, tasks = x.shape
    idx = np.random.RandomState(seed).choice(runs, (BOOTSTRAP_REPS, runs, tasks), replace=True)
    return statistic(x[idx, np.arange(tasks)])


def percentile_interval(results: np.ndarray, size: float = 0.95) -> tuple[float, float]:
    """arch's percentile interval of bootstrap results (its alpha arithmetic, so the same bits)."""
    alpha = (1.0 - size) / 2.0
    lo, hi = np.percentile(results, [100 * alpha, 100 * (1.0 - alpha)])
    return float(lo), float(hi)


def probability_of_improvement(scores_x: ArrayLike, scores_y: ArrayLike) -> float:
    """rliable's `metrics.probability_of_improvement` (higher is better; the Mann-Whitney U statistic per
    task over n x m, averaged over tasks), vectorized: rliable's loops scipy over the tasks, 32 s per
    bootstrap of 2000 here, this is the same number (tested) in milliseconds."""
    x = np.asarray(scores_x, dtype=float)[:, None, :]
    y = np.asarray(scores_y, dtype=float)[None, :, :]
    return float(np.mean((x > y) + 0.5 * (x == y)))


def improvement_probability(lower_x: np.ndarray, lower_y: np.ndarray, seed: int = 0) -> tuple[float, float, float]:
    """rliable: P(X better than Y) for scores where lower is better, with its 95 % interval.

    Against a single run Y (a baseline: one "seed") rliable's `StratifiedIndependentBootstrap` draws
    nothing for Y, so its resamples are X's stratified ones: computed as arrays, the same bits
    (tests/test_verdicts.py); otherwise rliable's own loop."""
    x, y = -np.asarray(lower_x, dtype=float), -np.asarray(lower_y, dtype=float)
    point = probability_of_improvement(x, y)
    if y.shape[0] == 1:
        results = stratified_resamples(x, seed, lambda boot: np.mean(
            (boot[:, :, None, :] > y[None, None]) + 0.5 * (boot[:, :, None, :] == y[None, None]), axis=(1, 2, 3)))
        return (point, *percentile_interval(results))
    from rliable import library as rly

    with rliable_random(seed) as rs:
        _, ci = rly.get_interval_estimates({"xy": (x, y)}, probability_of_improvement, reps=BOOTSTRAP_REPS,
                                           random_state=rs)
    lo, hi = np.ravel(ci["xy"])
    return point, float(lo), float(hi)
