"""The optimum as a front (`vts_rl.optimal.front`): monotone by construction, log-log interpolation,
and no distance for a method that tracks better than the tightest bound."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vts_rl.optimal.front import INSIDE, LOOSER, TIGHTER, Front, distance


def _power_front(k: float = 1.5) -> Front:
    bounds = np.array([0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0])
    return Front.from_points(bounds, 2.0 * bounds ** -k, np.ones(7, bool), bounds)


def test_a_looser_point_never_shows_more_energy_than_a_tighter_one():
    # the solver found a worse local optimum at 1 deg than at 0.5 deg, and the points come unordered
    front = Front.from_points([1.0, 0.2, 0.5, 2.0], [0.9, 3.0, 0.7, 0.2], [False, True, True, True],
                              [0.99, 0.2, 0.5, 2.0])
    np.testing.assert_array_equal(front.bounds_deg, [0.2, 0.5, 1.0, 2.0])
    np.testing.assert_array_equal(front.energies_j, [3.0, 0.7, 0.7, 0.2])
    # the 1 deg point is the 0.5 deg solution, with its convergence and its error
    assert front.converged.tolist() == [True, True, True, True]
    assert front.rms_deg.tolist() == [0.2, 0.5, 0.5, 2.0]
    assert np.all(np.diff(front.energies_j) <= 0)


def test_interpolation_is_exact_at_the_points_and_log_log_between():
    front = _power_front()
    for b in front.bounds_deg:
        assert front.least_energy_at(b)[0] == pytest.approx(2.0 * b ** -1.5, rel=1e-12)
    # a power law is a straight line in log-log: reproduced between the points
    assert front.least_energy_at(0.3)[0] == pytest.approx(2.0 * 0.3 ** -1.5, rel=1e-12)
    dense = np.geomspace(0.05, 5.0, 400)
    values = [front.least_energy_at(r)[0] for r in dense]
    assert np.all(np.diff(values) <= 0)


def test_a_method_that_tracks_better_than_the_tightest_bound_is_not_compared():
    front = _power_front()
    energy, position = front.least_energy_at(0.04)
    assert math.isnan(energy) and position == TIGHTER
    d = distance(front, energy_j=1.0, rms_deg=0.04, stiff_energy_j=10.0)
    assert math.isnan(d["x_optimal"]) and math.isnan(d["score"]) and d["position"] == TIGHTER


def test_beyond_the_loosest_bound_the_loosest_energy_is_an_upper_bound():
    front = _power_front()
    energy, position = front.least_energy_at(8.0)
    assert energy == front.energies_j[-1] and position == LOOSER


def test_distance_is_one_on_the_front_and_zero_at_the_stiff_law():
    front = _power_front()
    optimum = front.least_energy_at(0.3)[0]
    on = distance(front, energy_j=optimum, rms_deg=0.3, stiff_energy_j=100.0)
    assert on["score"] == pytest.approx(1.0) and on["x_optimal"] == pytest.approx(1.0) and on["position"] == INSIDE
    assert distance(front, energy_j=100.0, rms_deg=0.3, stiff_energy_j=100.0)["score"] == pytest.approx(0.0)
    assert distance(front, energy_j=3 * optimum, rms_deg=0.3, stiff_energy_j=100.0)["x_optimal"] == pytest.approx(3.0)


def test_each_episode_row_is_placed_on_its_own_episodes_front():
    """episodes.csv's energy_x_optimal: E over E* at the row's own error on its episode's front (the optimum's
    solves), none where it tracks better than every solve or the episode has no optimum."""
    from vts_rl.benchmark.run import _add_energy_multiples

    def row(method, kind, rms, energy, seed=0):
        return {"method": method, "kind": kind, "scenario": "nominal", "reference": "sine 1 Hz", "seed": seed,
                "rms_error_deg": rms, "total_energy_j": energy, "terminated": False}

    rows = [row("optimal", "optimal", 0.2, 10.0), row("tight", "baseline", 0.1, 30.0),
            row("loose", "baseline", 0.8, 20.0), row("other seed", "baseline", 0.2, 20.0, seed=1)]
    front = [{"scenario": "nominal", "reference": "sine 1 Hz", "seed": 0, "tolerance_rms_deg": 0.5,
              "replay_energy_j": 5.0, "replay_rms_error_deg": 0.5, "converged": True, "replay_terminated": False}]
    _add_energy_multiples(rows, front)
    by = {r["method"]: r for r in rows}
    assert by["optimal"]["energy_x_optimal"] == pytest.approx(1.0, rel=1e-3)
    assert by["tight"]["energy_x_optimal"] is None and by["tight"]["optimum_position"] == TIGHTER
    assert by["loose"]["energy_x_optimal"] == pytest.approx(20.0 / 5.0) and by["loose"]["optimum_position"] == LOOSER
    assert by["other seed"]["energy_x_optimal"] is None and by["other seed"]["optimum_position"] is None
