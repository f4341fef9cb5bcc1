"""The crossed bootstrap of protocol v3's verdicts (`verdicts.py` says why it is crossed): the draws of
evaluation seeds (jointly for every method, so comparisons stay paired) and of training seeds within
each case, and the IQM and percentile interval over the resamples."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import stats

from .rliable_stats import BOOTSTRAP_REPS, percentile_interval


def iqm_resamples(values: np.ndarray) -> np.ndarray:
    """IQM of each resample's finite values: values (R, ...) -> (R,) (NaN where none is finite).

    The resamples with the same number of finite values go to scipy's trim_mean as the rows of one
    matrix (a Python call per resample cost most of a report's verdicts); each row's result is the one
    trim_mean gives on that row alone, bit for bit (tests/test_bootstrap.py)."""
    flat = values.reshape(len(values), -1)
    out = np.full(len(flat), np.nan)
    finite = np.isfinite(flat)
    n_finite = finite.sum(axis=1)
    for n in np.unique(n_finite[n_finite > 0]):
        rows = np.flatnonzero(n_finite == n)
        # a boolean mask reads row by row, in each row's order: the finite values as the loop saw them
        out[rows] = stats.trim_mean(flat[rows][finite[rows]].reshape(len(rows), n), 0.25, axis=1)
    return out


def interval(point: float, resamples: np.ndarray) -> list:
    finite = resamples[np.isfinite(resamples)]
    lo, hi = percentile_interval(finite) if len(finite) else (float("nan"), float("nan"))
    return [float(point), lo, hi]


class Bootstrap:
    """The crossed bootstrap's draws, shared by every method of a run (so comparisons stay paired)."""

    def __init__(self, ep: Any, seed: int = 0, reps: int = BOOTSTRAP_REPS) -> None:
        rng = np.random.default_rng(seed)
        n_e = len(ep.seeds)
        self.reps = reps
        self.point = np.ones((1, n_e))
        self.weights = counts(rng.integers(0, n_e, (reps, n_e)), n_e)
        covered = np.flatnonzero(ep.covered.any(axis=0))
        self.point_cov = np.zeros((1, n_e))
        self.point_cov[0, covered] = 1.0
        self.weights_cov = np.zeros((reps, n_e))
        if len(covered):
            draws = covered[rng.integers(0, len(covered), (reps, len(covered)))]
            self.weights_cov = counts(draws, n_e)
        self.rng = rng

    def members(self, n_members: int, n_cases: int) -> np.ndarray:
        """(R, members, cases) training-seed draws, within each case (stratified)."""
        return self.rng.integers(0, n_members, (self.reps, n_members, n_cases))


def counts(draws: np.ndarray, n: int) -> np.ndarray:
    out = np.zeros((len(draws), n))
    for j in range(n):
        out[:, j] = (draws == j).sum(axis=1)
    return out


def select(x: np.ndarray, idx: np.ndarray, cases: np.ndarray) -> np.ndarray:
    """x (members, C, R) at the stratified draws idx (R, members, C') of the cases `cases` -> (R, members, C')."""
    r = np.arange(idx.shape[0])[:, None, None]
    return x[idx, cases[None, None, :], r]
