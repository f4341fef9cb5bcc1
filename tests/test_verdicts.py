"""Verdicts from per-case statistics: on synthetic rows with known answers, and the aggregates against
rliable on known inputs."""

import json

import numpy as np
import pytest
from rliable import library as rly
from rliable import metrics
from synthetic_runs import agent_seed_runs, row

from vts_rl.benchmark.cases import case_passes, opponents
from vts_rl.benchmark.groups import seed_groups
from vts_rl.benchmark.metrics import iqm, iqm_stratified_ci
from vts_rl.benchmark.optimal_report import optimum_points
from vts_rl.benchmark.results_file import RESULTS_SCHEMA, leaderboard_md, results_json, verdict_lines
from vts_rl.benchmark.rliable_stats import probability_of_improvement
from vts_rl.benchmark.suite import Method
from vts_rl.benchmark.verdicts import EpisodeArrays, group_verdict, least_energy_at, paired_scores, verdicts
from vts_rl.suite_spec import Gate, Suite

CASES = [("nominal", "sine 1 Hz"), ("nominal", "sine 2 Hz"), ("friction", "sine 1 Hz"), ("friction", "sine 2 Hz")]


def _row(method, case, energy, rms, terminated=0, seed=0):
    return row(method, case[0], case[1], energy, rms, terminated, seed)


def _synthetic(tmp_path):
    """b1 terminates in case 2, so b2 is the opponent there; elsewhere b1 has the least energy (gate 1.5 deg)."""
    base = [Method("b1", "baseline", "vts_rl/VTS-v0", "law"), Method("b2", "baseline", "vts_rl/VTS-v0", "stiff")]
    rows = []
    for j, case in enumerate(CASES):
        for seed in (0, 1):  # two evaluation seeds, averaged per case
            rows.append(_row("b1", case, 10.0 + seed, 1.0, terminated=int(j == 2), seed=seed))
            rows.append(_row("b2", case, 20.0 + seed, 0.5, seed=seed))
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


def _suite(seeds=(0, 1)):
    return Suite(version=1, seeds=tuple(seeds), episode_steps=10, scenarios=("nominal", "friction"), references=(),
                 baselines=("b1", "b2"))


def _verdict(rows, methods, name="runs", seeds=(0, 1)):
    ep = EpisodeArrays.of(rows, {}, optimum_points(rows))
    members = seed_groups(methods).get(name, [name])
    return group_verdict(ep, methods, name, members, Gate())


def test_opponent_is_the_least_energy_baseline_that_passes_the_gate(tmp_path):
    rows, methods = _synthetic(tmp_path)
    opp = opponents(rows, methods)
    assert [opp[c][0] for c in CASES] == ["b1", "b1", "b2", "b1"]  # b1 terminated in case 2
    assert opp[CASES[0]][1:] == (10.5, 1.0)  # means over the two evaluation seeds
    for r in rows:  # b1 tracks outside the gate (1.5 deg) in case 3: b2 is the opponent there
        if r["method"] == "b1" and (r["scenario"], r["reference"]) == CASES[3]:
            r["rms_error_deg"] = 1.6
    assert opponents(rows, methods)[CASES[3]][0] == "b2"


def test_a_win_needs_the_winner_to_pass_the_gate(tmp_path):
    rows, methods = _synthetic(tmp_path)
    v = _verdict(rows, methods)
    d = v["all"]
    # case 1: every seed spends 5 J against the opponent's 10.5 J, but at 2 deg > the 1.5 deg gate: lost
    assert d["won_per_seed"] == [2, 1, 2] and d["passed_per_seed"] == [3, 3, 3] and d["cases"] == 4
    assert d["lost_per_seed"] == [2, 3, 2] and d["tied_per_seed"] == [0, 0, 0] and d["alone_per_seed"] == [0, 0, 0]
    assert d["won"][0] == pytest.approx(5 / 3) and d["won"][1] <= d["won"][0] <= d["won"][2]
    assert [(c["scenario"], c["reference"]) for c in v["won_cases"]] == [CASES[0], CASES[2]]  # 2 of 3 seeds
    assert CASES[1] in [(c["scenario"], c["reference"]) for c in v["lost_cases"]]
    line = verdict_lines([v])[0]
    assert "passes the gate in 3.0" in line and "wins 1.7" in line and "sine 1 Hz [nominal, friction]" in line
    # energy over the opponent's, over the cases where both pass (case 1 fails the gate: left out)
    energy = np.array([[5 / 10.5, 15 / 20.5, 30 / 10.5], [5 / 10.5, 25 / 20.5, 30 / 10.5],
                       [5 / 10.5, 15 / 20.5, 30 / 10.5]])
    assert d["iqm_energy_x_opponent"][0] == pytest.approx(metrics.aggregate_iqm(energy))


def test_ties_and_cases_where_no_model_based_method_tracks(tmp_path):
    rows, methods = _synthetic(tmp_path)
    for r in rows:
        case = (r["scenario"], r["reference"])
        if r["method"].startswith("runs/") and case == CASES[3]:
            r["total_energy_j"] = 10.5 * (1.004 if r["seed"] == 0 else 0.996)  # within 1 %: a tie
        if r["kind"] == "baseline" and case == CASES[0]:
            r["rms_error_deg"] = 3.0  # no model-based method passes case 0
    d = _verdict(rows, methods)["all"]
    assert d["tied_per_seed"] == [1, 1, 1] and d["alone_per_seed"] == [1, 1, 1]
    assert d["won_per_seed"] == [1, 0, 1]  # case 0 is no win without an opponent


def test_a_terminated_episode_is_a_failure_not_an_energy(tmp_path):
    rows, methods = _synthetic(tmp_path)
    for r in rows:
        if r["method"] == "runs/seed_0" and r["seed"] == 1 and (r["scenario"], r["reference"]) == CASES[0]:
            r["terminated"], r["total_energy_j"] = 1, 0.01  # a short, cheap episode
    d = _verdict(rows, methods)["all"]
    assert d["won_per_seed"] == [1, 1, 2] and d["passed_per_seed"] == [2, 3, 3]


def test_the_interval_covers_the_evaluation_episodes(tmp_path):
    """One training seed, and the energy varies over the evaluation seeds: the interval is not a point."""
    rows, methods = _synthetic(tmp_path)
    rows = [r for r in rows if r["method"] in ("b1", "b2", "runs/seed_0")]
    methods = [m for m in methods if m.name in ("b1", "b2", "runs/seed_0")]
    extra = []
    for r in rows:
        for seed in range(2, 10):
            extra.append({**r, "seed": seed, "total_energy_j": r["total_energy_j"] * (1 + 0.4 * (seed % 3 - 1))
                          if r["method"] == "runs/seed_0" else r["total_energy_j"]})
    rows += extra
    d = _verdict(rows, methods, "runs")["all"]
    lo, hi = d["iqm_energy_x_opponent"][1:]
    assert lo < d["iqm_energy_x_opponent"][0] < hi and hi / lo > 1.1


def _with_optimum(tmp_path):
    """`_synthetic` with a stiff baseline (40 J, 0.3 deg) and the optimum solved on evaluation seed 0 only:
    2.5 J at RMS 0.2 deg on every case, and 1 J at 0.95 deg on case 0's front."""
    rows, methods = _synthetic(tmp_path)
    methods = methods + [Method("stiff", "baseline", "vts_rl/VTS-v0", "stiff"),
                         Method("optimal", "optimal", "vts_rl/VTS-v0", "trajectory optimum")]
    for c in CASES:
        for seed in (0, 1):
            rows.append(_row("stiff", c, 40.0, 0.3, seed=seed))
    rows += [_row("optimal", c, 2.5, 0.2, seed=0) for c in CASES]
    fronts = [{"scenario": CASES[0][0], "reference": CASES[0][1], "seed": 0, "replay_energy_j": 1.0,
               "replay_rms_error_deg": 0.95, "converged": True, "replay_terminated": 0}]
    return rows, methods, optimum_points(rows, fronts)


def _agents_scores():
    """The agents' scores on cases 0-2 under `_with_optimum` (case 3: they track better than every point)."""
    # case 0: the agents track at 0.9 deg, between the 0.2 deg (2.5 J) and 0.95 deg (1 J) points: E* on the
    # log-log line between them, never the looser point's 1 J
    t = (np.log(0.9 * (1 + 1e-4)) - np.log(0.2)) / (np.log(0.95) - np.log(0.2))
    e0 = float(np.exp(np.log(2.5) + t * (np.log(1.0) - np.log(2.5))))
    assert 1.0 < e0 < 2.5
    e_star = np.array([e0, 2.5, 2.5])
    e_me = np.array([[5, 5, 15], [5, 5, 25], [5, 5, 15]], dtype=float)
    return e_me, e_star, (40.0 - e_me) / (40.0 - e_star)


def test_the_normalized_score_is_stiff_0_optimum_1_at_the_methods_own_error(tmp_path):
    rows, methods, points = _with_optimum(tmp_path)
    ep = EpisodeArrays.of(rows, {}, points)
    v = group_verdict(ep, methods, "runs", seed_groups(methods)["runs"], Gate())
    d = v["all"]
    # case 3: the agents track at 0.1 deg, better than every solved bound: no score, flagged
    e_me, e_star, score = _agents_scores()
    assert d["score_cases"] == 3 and d["iqm_normalized_score"][0] == pytest.approx(metrics.aggregate_iqm(score))
    assert d["tracks_better_than_optimum"] == ["sine 2 Hz [friction]"]
    assert d["iqm_x_optimal"][0] == pytest.approx(metrics.aggregate_iqm(e_me / e_star))
    stiff = group_verdict(ep, methods, "stiff", ["stiff"], Gate())["all"]
    assert stiff["iqm_normalized_score"][:1] == [0.0]
    # a method at 1.0 deg on case 0, looser than every point, is placed against the loosest (0.95 deg) one
    assert least_energy_at(ep, "b1")[0][0, 0] == 1.0
    # an optimum solved at a method's own error meets it to the solver's tolerance: it counts as at it
    rows = [{**r, "rms_error_deg": 0.9 * (1 + 5e-5)} if r["method"] == "optimal" else r for r in rows]
    ep = EpisodeArrays.of(rows, {}, optimum_points(rows))
    assert least_energy_at(ep, "runs/seed_0")[0][0, 0] == 2.5  # the agent at 0.9 deg, the optimum at 0.900045
    assert np.isnan(least_energy_at(ep, "runs/seed_0")[0][2, 0])  # at 0.4 deg it tracks better


def test_paired_scores_compare_two_methods_over_the_cases_both_have_a_score_on(tmp_path):
    rows, methods, points = _with_optimum(tmp_path)
    groups = seed_groups(methods)
    pairs = [("runs", "b1", "all"), ("runs", "stiff", "all"), ("b1", "runs", "all")]
    paired = paired_scores(rows, methods, _suite(), points, groups, pairs)
    # the agents have a score on cases 0-2 (3: tighter than the optimum), b1 on 0, 1 and 3 (2: terminated)
    _, _, agents = _agents_scores()
    b1 = np.array([(40.0 - 10.0) / (40.0 - 1.0), (40.0 - 10.0) / (40.0 - 2.5)])  # seed 0's 10 J; E* 1 J, 2.5 J
    r = paired[("runs", "b1", "all")]
    assert r["cases"] == 2
    assert r["score"][0] == pytest.approx(metrics.aggregate_iqm(agents[:, :2]))
    assert r["other_score"][0] == pytest.approx(metrics.aggregate_iqm(b1[None]))
    assert r["score"][1] <= r["score"][0] <= r["score"][2]
    assert paired[("b1", "runs", "all")] == {**r, "score": r["other_score"], "other_score": r["score"]}
    # the verdicts' own-case scores differ: b1's over 3 cases, the agents' over 3 others
    v = {d["group"]: d["all"] for d in verdicts(rows, methods, _suite(), points)}
    assert v["b1"]["score_cases"] == v["runs"]["score_cases"] == 3
    assert v["b1"]["iqm_normalized_score"][0] != pytest.approx(r["other_score"][0])
    # the stiff spring has a score everywhere the optimum is solved: over the agents' own three cases the
    # paired numbers are the verdicts', intervals included (the same bootstrap draws)
    s = paired[("runs", "stiff", "all")]
    assert s["cases"] == 3 and s["other_score"][0] == 0.0
    assert s["score"] == v["runs"]["iqm_normalized_score"]


def test_results_file_has_the_protocol_and_the_leaderboard_comes_from_it(tmp_path):
    rows, methods = _synthetic(tmp_path)
    vs = verdicts(rows, methods, _suite())
    data = json.loads(json.dumps(results_json(_suite(), rows, methods, vs)))  # what is written is JSON
    assert data["schema"] == RESULTS_SCHEMA and data["protocol"] == 3 and data["suite"]["gate"]["max_deg"] == 1.0
    assert set(data) == {"schema", "protocol", "episodes_key", "suite", "methods", "cases", "case_table", "verdicts"}
    assert len(data["cases"]) == len(methods) * len(CASES)
    board = leaderboard_md(data)
    assert "protocol v3" in board and "| runs | agent | 3 | 3.0 [3.0, 3.0] / 4 | 1.7" in board
    assert "| b1 | baseline | 1 |" in board  # model-based methods have their own rows


def test_no_reported_win_has_a_winner_outside_the_gate(tmp_path):
    rng = np.random.default_rng(0)
    rows, methods = _synthetic(tmp_path)
    for r in rows:
        r["rms_error_deg"] = float(rng.uniform(0.1, 3.0))
        r["total_energy_j"] = float(rng.uniform(1, 30))
    v = _verdict(rows, methods)
    passes = {m.name: case_passes(rows, m.name) for m in methods}
    for c in v["won_cases"]:
        case = (c["scenario"], c["reference"])
        assert sum(passes[m][case] for m in v["members"]) > len(v["members"]) / 2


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
    from vts_rl.benchmark.rliable_stats import BOOTSTRAP_REPS, improvement_probability, iqm_interval, rliable_random

    rng = np.random.default_rng(sum(shape))
    x, base = rng.lognormal(size=shape), rng.lognormal(size=(1, shape[1]))
    x[0, 0] = base[0, 0]  # a tie
    for seed in (0, 3):
        with rliable_random(seed) as rs:
            point, ci = rly.get_interval_estimates({"x": x}, lambda s: np.array([metrics.aggregate_iqm(s)]),
                                                   reps=BOOTSTRAP_REPS, random_state=rs)
        assert iqm_interval(x, seed) == (point["x"][0], ci["x"][0, 0], ci["x"][1, 0])
        with rliable_random(seed) as rs:
            point, ci = rly.get_interval_estimates({"xy": (-x, -base)}, probability_of_improvement,
                                                   reps=BOOTSTRAP_REPS, random_state=rs)
        assert improvement_probability(x, base, seed) == (np.ravel(point["xy"])[0], *np.ravel(ci["xy"]))


