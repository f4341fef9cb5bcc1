"""Verdicts from per-case statistics: on synthetic rows with known answers, and the aggregates against
rliable on known inputs."""

import json

import numpy as np
import pytest
from rliable import library as rly
from rliable import metrics
from synthetic_runs import agent_seed_runs, row

from vts_rl.benchmark.metrics import iqm, iqm_stratified_ci
from vts_rl.benchmark.suite import Method
from vts_rl.benchmark.verdicts import (
    RESULTS_SCHEMA,
    group_verdict,
    leaderboard_md,
    opponents,
    probability_of_improvement,
    results_json,
    seed_groups,
    verdict_lines,
)
from vts_rl.suite_spec import Suite

CASES = [("nominal", "sine 1 Hz"), ("nominal", "sine 2 Hz"), ("friction", "sine 1 Hz"), ("friction", "sine 2 Hz")]


def _row(method, case, energy, rms, terminated=0, seed=0):
    return row(method, case[0], case[1], energy, rms, terminated, seed)


def _synthetic(tmp_path):
    """b1 terminates in case 2, so b2 is the opponent there; elsewhere b1 has the least energy."""
    base = [Method("b1", "baseline", "vts_rl/VTS-v0", "law"), Method("b2", "baseline", "vts_rl/VTS-v0", "stiff")]
    rows = []
    for j, case in enumerate(CASES):
        for seed in (0, 1):  # two evaluation seeds, averaged per case
            rows.append(_row("b1", case, 10.0 + seed, 1.0, terminated=int(j == 2)))
            rows.append(_row("b2", case, 20.0 + seed, 0.5))
    agents = agent_seed_runs(tmp_path, "runs", (0, 1, 2))
    # seed 0 wins cases 0 and 2; seed 1 wins case 0 only; seed 2 wins case 0 and 2; case 1: energy lower but
    # tracking worse (a loss); case 3 lost on energy
    plan = {0: [(5, 0.9), (5, 2.0), (15, 0.4), (30, 0.1)], 1: [(5, 0.9), (5, 2.0), (25, 0.4), (30, 0.1)],
            2: [(5, 0.9), (5, 2.0), (15, 0.4), (30, 0.1)]}
    for m in agents:
        for case, (e, rms) in zip(CASES, plan[m.training_seed]):
            for seed in (0, 1):
                rows.append(_row(m.name, case, e, rms, seed=seed))
    return rows, base + agents


def test_opponent_is_the_least_energy_baseline_that_did_not_terminate(tmp_path):
    rows, methods = _synthetic(tmp_path)
    opp = opponents(rows, methods)
    assert [opp[c][0] for c in CASES] == ["b1", "b1", "b2", "b1"]
    assert opp[CASES[0]][1:] == (10.5, 1.0)  # means over the two evaluation seeds


def test_verdict_counts_cases_per_seed_and_names_the_lost_ones(tmp_path):
    rows, methods = _synthetic(tmp_path)
    groups = seed_groups(methods)
    assert groups == {"runs": ["runs/seed_0", "runs/seed_1", "runs/seed_2"]}  # configs equal but for the seed
    v = group_verdict(rows, methods, "runs", groups["runs"])
    assert v["won_per_seed"] == [2, 1, 2] and v["won_mean"] == pytest.approx(5 / 3) and v["cases"] == 4
    assert 1.0 <= v["won_ci95"][0] <= v["won_mean"] <= v["won_ci95"][1] <= 2.0
    assert [(c["scenario"], c["reference"]) for c in v["won_cases"]] == [CASES[0], CASES[2]]  # 2 of 3 seeds
    assert [(c["scenario"], c["reference"], c["opponent"]) for c in v["lost_cases"]] == [
        ("nominal", "sine 2 Hz", "b1"), ("friction", "sine 2 Hz", "b1")]
    line = verdict_lines([v])[0]
    assert "1.7 of 4 cases" in line and "sine 2 Hz [nominal, friction]" in line
    # energy over the opponent's, per seed and case: IQM of the known matrix
    energy = np.array([[5 / 10.5, 5 / 10.5, 15 / 20.5, 30 / 10.5], [5 / 10.5, 5 / 10.5, 25 / 20.5, 30 / 10.5],
                       [5 / 10.5, 5 / 10.5, 15 / 20.5, 30 / 10.5]])
    assert v["iqm_energy_x_opponent"][0] == pytest.approx(metrics.aggregate_iqm(energy))
    # the agent spends less than b2 (20 J) in every case but the last: P(lower energy than b2) from rliable
    p = v["probability_of_lower_energy"]["b2"][0]
    b2 = np.array([[20.5 / 10.5, 20.5 / 10.5, 20.5 / 20.5, 20.5 / 10.5]])
    assert p == pytest.approx(metrics.probability_of_improvement(-energy, -b2))


def test_results_file_has_the_fixed_schema_and_the_leaderboard_comes_from_it(tmp_path):
    rows, methods = _synthetic(tmp_path)
    suite = Suite(version=1, seeds=(0, 1), episode_steps=10, scenarios=("nominal", "friction"), references=(),
                  baselines=("b",))
    groups = seed_groups(methods)
    data = results_json(suite, rows, methods, [group_verdict(rows, methods, n, g) for n, g in groups.items()])
    data = json.loads(json.dumps(data))  # what is written is JSON
    assert data["schema"] == RESULTS_SCHEMA
    assert set(data) == {"schema", "episodes_key", "suite", "methods", "cases", "verdicts"}
    assert len(data["cases"]) == len(methods) * len(CASES)
    board = leaderboard_md(data)
    assert "| runs | 3 | 1.7 / 4" in board


def test_aggregates_are_rliables_on_known_inputs():
    assert iqm([1, 2, 3, 4, 100, -100, 2.5, 3.5]) == pytest.approx(np.mean([2, 2.5, 3, 3.5]))
    scores = np.arange(12.0).reshape(3, 4)
    v, lo, hi = iqm_stratified_ci(scores)
    assert iqm_stratified_ci(scores) == (v, lo, hi)  # the same on every call (rliable seeded)
    state = np.random.get_state()
    np.random.seed(0)  # rliable draws its resamples from numpy's global generator
    point, ci = rly.get_interval_estimates({"x": scores}, lambda s: np.array([metrics.aggregate_iqm(s)]),
                                           reps=2000, random_state=np.random.RandomState(0))
    np.random.set_state(state)
    assert (v, lo, hi) == (point["x"][0], ci["x"][0, 0], ci["x"][1, 0])
    rng = np.random.default_rng(0)
    for n, m in ((5, 1), (3, 4)):
        x, y = rng.random((n, 36)), rng.random((m, 36))
        y[:, 0] = x[0, 0]  # a tie counts a half
        assert probability_of_improvement(x, y) == pytest.approx(metrics.probability_of_improvement(x, y), abs=1e-12)


@pytest.mark.parametrize("shape", [(5, 44), (3, 7), (1, 11)])
def test_the_array_bootstraps_give_rliables_intervals_bit_for_bit(shape):
    """iqm_interval and improvement_probability draw and reduce rliable's resamples as arrays; the
    numbers are those of rliable's own (looping) bootstrap under the same seed."""
    from vts_rl.benchmark.verdicts import BOOTSTRAP_REPS, _rliable_random, improvement_probability, iqm_interval

    rng = np.random.default_rng(sum(shape))
    x, base = rng.lognormal(size=shape), rng.lognormal(size=(1, shape[1]))
    x[0, 0] = base[0, 0]  # a tie
    for seed in (0, 3):
        with _rliable_random(seed) as rs:
            point, ci = rly.get_interval_estimates({"x": x}, lambda s: np.array([metrics.aggregate_iqm(s)]),
                                                   reps=BOOTSTRAP_REPS, random_state=rs)
        assert iqm_interval(x, seed) == (point["x"][0], ci["x"][0, 0], ci["x"][1, 0])
        with _rliable_random(seed) as rs:
            point, ci = rly.get_interval_estimates({"xy": (-x, -base)}, probability_of_improvement,
                                                   reps=BOOTSTRAP_REPS, random_state=rs)
        assert improvement_probability(x, base, seed) == (np.ravel(point["xy"])[0], *np.ravel(ci["xy"]))


def test_the_optimal_bound_is_not_an_opponent(tmp_path):
    rows, methods = _synthetic(tmp_path)
    rows += [{**_row("optimal", c, 0.1, 0.1), "seed": s} for c in CASES for s in (0, 1)]
    methods = methods + [Method("optimal", "optimal", "vts_rl/VTS-v0", "trajectory optimum")]
    assert [opponents(rows, methods)[c][0] for c in CASES] == ["b1", "b1", "b2", "b1"]
    v = group_verdict(rows, methods, "runs", seed_groups(methods)["runs"])
    assert v["won_per_seed"] == [2, 1, 2] and "optimal" not in v["probability_of_lower_energy"]


def test_energy_as_a_multiple_of_the_optimum_where_the_suite_ran_it(tmp_path):
    rows, methods = _synthetic(tmp_path)
    v = group_verdict(rows, methods, "runs", seed_groups(methods)["runs"])
    assert "iqm_energy_x_optimal" not in v  # no optimal method: the key is absent
    rows += [{**_row("optimal", c, 2.5, 0.1), "seed": s} for c in CASES for s in (0, 1)]
    methods = methods + [Method("optimal", "optimal", "vts_rl/VTS-v0", "trajectory optimum")]
    v = group_verdict(rows, methods, "runs", seed_groups(methods)["runs"])
    # the agents' energies over the optimum's 2.5 J, per (seed, case), as rliable's IQM aggregates them
    plan = np.array([[5, 5, 15, 30], [5, 5, 25, 30], [5, 5, 15, 30]]) / 2.5
    assert v["iqm_energy_x_optimal"][0] == pytest.approx(metrics.aggregate_iqm(plan))
    lo, hi = v["iqm_energy_x_optimal"][1:]
    assert lo <= v["iqm_energy_x_optimal"][0] <= hi
    assert "the optimum" in verdict_lines([v])[0] and "x_optimal_cases" not in v  # every case


def test_energy_over_the_optimum_where_it_was_solved_in_some_cases_and_seeds_only(tmp_path):
    rows, methods = _synthetic(tmp_path)
    # the bound solved on evaluation seed 1 of the nominal cases only
    rows += [{**_row("optimal", c, 2.5, 0.1), "seed": 1} for c in CASES[:2]]
    methods = methods + [Method("optimal", "optimal", "vts_rl/VTS-v0", "trajectory optimum")]
    for r in rows:  # the agents spend 1 J more on evaluation seed 1: the ratio must read that seed only
        if r["method"].startswith("runs/") and r["seed"] == 1:
            r["total_energy_j"] += 1.0
    v = group_verdict(rows, methods, "runs", seed_groups(methods)["runs"])
    assert v["cases"] == 4 and v["x_optimal_cases"] == 2
    assert v["iqm_energy_x_optimal"][0] == pytest.approx(metrics.aggregate_iqm(np.full((3, 2), 6 / 2.5)))
    line = verdict_lines([v])[0]
    assert "2.4x the optimum" in line and "(over the 2 cases it was solved in)" in line
    suite = Suite(version=1, seeds=(0, 1), episode_steps=10, scenarios=("nominal", "friction"), references=(),
                  baselines=("b",))
    assert "2.4 [2.4, 2.4] (2 cases)" in leaderboard_md(json.loads(json.dumps(results_json(suite, rows, methods,
                                                                                           [v]))))
