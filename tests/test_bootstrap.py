"""The bootstrap's IQM over many resamples at once is scipy's trim_mean on each resample alone."""

import numpy as np
import pytest
from scipy import stats

from vts_rl.benchmark.bootstrap import iqm_resamples


def _one_at_a_time(values):
    flat = values.reshape(len(values), -1)
    out = np.full(len(flat), np.nan)
    for r, v in enumerate(flat):
        v = v[np.isfinite(v)]
        if len(v):
            out[r] = stats.trim_mean(v, 0.25)
    return out


@pytest.mark.parametrize("seed", range(2))
def test_iqm_of_resamples_is_trim_mean_of_each_resample_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    for trial in range(60):
        shape = (int(rng.integers(1, 120)), *rng.integers(1, 12, int(rng.integers(1, 3))))
        x = rng.normal(size=shape) * 10 ** rng.uniform(-3, 3)
        if trial % 3 == 0:
            x = np.round(x, 1)  # ties, which the partition has to order as it does row by row
        if trial % 2 == 0:
            x[rng.random(shape) < 0.3] = np.nan  # resamples with different numbers of finite values
        if trial % 5 == 0:
            x[rng.random(shape) < 0.05] = np.inf
        assert np.array_equal(iqm_resamples(x), _one_at_a_time(x), equal_nan=True), (seed, trial)


def test_a_resample_without_a_finite_value_is_nan():
    x = np.array([[np.nan, np.inf], [1.0, 3.0]])
    out = iqm_resamples(x)
    assert np.isnan(out[0]) and out[1] == 2.0
