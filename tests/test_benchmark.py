import csv
import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from vts_rl.baselines import FeedbackLinearizationPolicy
from vts_rl.benchmark import load_suite, run_suite, validate_suite, write_report
from vts_rl.benchmark.metrics import METRIC_NAMES, episode_metrics, iqm, iqm_stratified_ci, mean_ci
from vts_rl.cli import main
from vts_rl.evaluation import run_episode
from vts_rl.optimal import cache
from vts_rl.optimal.batch import SUITE_STARTS, suite_problems, tolerance_deg
from vts_rl.optimal.front import FRONT_GRID_DEG
from vts_rl.optimal.starts import IF_NOT_CONVERGED, solution_start

ROOT = Path(__file__).resolve().parents[1]
TINY = {
    "version": 1, "seeds": [0, 1], "episode_steps": 150, "scenarios": ["nominal", "friction"],
    "references": [{"kind": "sine", "frequency_hz": 1.0, "amplitude_deg": 10.0},
                   {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0},
                   {"kind": "chirp", "f_start_hz": 0.5, "f_end_hz": 3.5, "duration_s": 1.5, "amplitude_deg": 10.0}],
    "baselines": ["antiresonance", "second_mode", "stiff", "oracle"], "agents": ["agents/ppo_stiffness"],
}


def test_shipped_suites_validate_and_hold_out_the_plant_not_the_references():
    import yaml

    from vts_rl.envs.scenarios import SCENARIOS

    suite = load_suite(ROOT / "configs" / "benchmark_suite.yaml")
    held_out = {"friction", "mismatch", "noise"}
    assert held_out | {"nominal"} <= set(suite.scenarios)
    band = SCENARIOS["wide_band"]["reference_family"]["frequency_hz"]
    freqs = [r.spec["frequency_hz"] for r in suite.references if r.kind == "sine"]
    assert band[0] <= min(freqs) and max(freqs) <= band[1]  # fixed members of the training family
    for agent in suite.agents:
        assert (ROOT / agent / "final_model.zip").is_file() and (ROOT / agent / "command.txt").is_file()
        env_kwargs = yaml.safe_load((ROOT / agent / "config.yaml").read_text())["env_kwargs"]
        scenario = env_kwargs.get("scenario") or []
        assert not held_out & set([scenario] if isinstance(scenario, str) else scenario), agent
    quick = load_suite(ROOT / "configs" / "benchmark_nominal.yaml")
    assert quick.references == suite.references and quick.scenarios == ("nominal",)
    with_optimal = load_suite(ROOT / "configs" / "benchmark_optimal.yaml")
    assert with_optimal.references == suite.references and "optimal" in with_optimal.baselines
    assert with_optimal.optimal.tolerance == "antiresonance"
    assert "optimal" in suite.baselines and suite.optimal.tolerance == "antiresonance"
    assert suite.optimal.front_rms_deg  # the main report's fronts
    # the optimal suite: the main one's nominal episodes, each with its front on the grid
    # (and 0.01 deg, solved tightest first: its shipped fronts predate the outward chain, docs/optimal.md)
    assert with_optimal.optimal.front_rms_deg == (0.01, *FRONT_GRID_DEG)
    assert with_optimal.optimal.front_episodes == "all" and with_optimal.optimal.front_chain == "tightest_first"


def test_a_suite_with_optimal_needs_its_tolerance_baseline():
    with pytest.raises(ValueError, match="optimal.tolerance must name another baseline"):
        validate_suite({**TINY, "baselines": ["optimal"]})
    with pytest.raises(ValueError, match="optimal: unknown key"):
        validate_suite({**TINY, "baselines": ["antiresonance", "optimal"], "optimal": {"tol": 1}})
    with pytest.raises(ValueError, match="front_rms_deg"):
        validate_suite({**TINY, "baselines": ["antiresonance", "optimal"], "optimal": {"front_rms_deg": [0]}})
    with pytest.raises(ValueError, match="optimal.front_episodes must be one of first, all, got 'every'"):
        validate_suite({**TINY, "baselines": ["antiresonance", "optimal"], "optimal": {"front_episodes": "every"}})


def test_fronts_on_every_episode_chain_outward_from_the_episode_bound():
    suite = validate_suite({**TINY, "baselines": ["antiresonance", "optimal"], "seeds": [0, 1],
                            "optimal": {"front_rms_deg": [1.0, 0.2, 2.0, 0.5], "front_episodes": "all"}})
    tolerances = {(sc, spec.label, seed): 0.7 for sc in suite.scenarios for spec in suite.references
                  for seed in suite.seeds}
    problems = suite_problems(suite, tolerances)
    fronts = [p for purpose, p in problems if purpose == "front"]
    episodes = [p for purpose, p in problems if purpose == "episode"]
    assert len(fronts) == 4 * len(episodes)  # every episode, every bound
    def same(p, seed):
        return (p["seed"] == seed and p["reference"] == fronts[0]["reference"]
                and p["env_kwargs"]["scenario"] == "friction")
    for seed in (0, 1):
        own = {p["tracking"]["rms_deg"]: p for p in fronts if same(p, seed)}
        assert sorted(own) == [0.2, 0.5, 1.0, 2.0]
        episode, = [p for p in episodes if same(p, seed)]
        assert episode["starts"] == list(SUITE_STARTS)  # the chain's head: the episode's own 0.7 deg bound
        def start_of(bound):
            return own[bound]["starts"]
        # looser bounds from the next tighter solve (feasible for them), tighter ones from the next looser
        assert start_of(1.0) == [solution_start(cache.problem_key(episode))]
        assert start_of(2.0) == [solution_start(cache.problem_key(own[1.0]))]
        # tighter ones fall back on the rollouts where the looser neighbour's start does not converge
        assert start_of(0.5) == [solution_start(cache.problem_key(episode)), IF_NOT_CONVERGED, *SUITE_STARTS]
        assert start_of(0.2) == [solution_start(cache.problem_key(own[0.5])), IF_NOT_CONVERGED, *SUITE_STARTS]


def test_barrier_mu_adds_each_start_again_at_each_barrier_and_leaves_the_default_keys_alone():
    """`optimal.barrier_mu`: every start of every problem (rollouts, the chain's solution starts, the
    fallback's) followed by itself at each barrier; without it the problems are those shipped."""
    base = {**TINY, "baselines": ["antiresonance", "optimal"]}
    plain = validate_suite({**base, "optimal": {"front_rms_deg": [1.0, 0.5]}})
    suite = validate_suite({**base, "optimal": {"front_rms_deg": [1.0, 0.5], "barrier_mu": [100]}})
    assert suite.optimal.barrier_mu == (100.0,) and suite.optimal.as_dict()["barrier_mu"] == [100.0]
    assert "barrier_mu" not in plain.optimal.as_dict()
    tolerances = {(sc, spec.label, seed): 0.7 for sc in suite.scenarios for spec in suite.references
                  for seed in suite.seeds}
    problems = suite_problems(suite, tolerances)
    episode = [p for purpose, p in problems if purpose == "episode"][0]
    assert episode["starts"] == ["oracle", "oracle@mu=100", "antiresonance", "antiresonance@mu=100"]
    own = {p["tracking"]["rms_deg"]: p for purpose, p in problems
           if purpose == "front" and p["reference"] == episode["reference"]
           and p["env_kwargs"] == episode["env_kwargs"] and p["seed"] == episode["seed"]}
    head = solution_start(cache.problem_key(episode))
    assert own[1.0]["starts"] == [head, head + "@mu=100"]
    assert own[0.5]["starts"] == [head, head + "@mu=100", IF_NOT_CONVERGED, "oracle", "oracle@mu=100",
                                  "antiresonance", "antiresonance@mu=100"]
    plain_keys = {cache.problem_key(p) for _, p in suite_problems(plain, tolerances)}
    assert not plain_keys & {cache.problem_key(p) for _, p in problems}  # other problems, other keys
    for bad in ([0], [-1.0], ["100"], [True], [100, 100.0], [float("nan")], 100):
        with pytest.raises(ValueError, match="optimal.barrier_mu must be a list of distinct positive numbers"):
            validate_suite({**base, "optimal": {"barrier_mu": bad}})


def test_fronts_solved_tightest_first_keep_their_old_chain():
    """`front_chain: tightest_first` (the fronts shipped before the outward chain): each bound from the next
    tighter solve, the tightest from the rollouts; an unknown chain is refused."""
    suite = validate_suite({**TINY, "baselines": ["antiresonance", "optimal"],
                            "optimal": {"front_rms_deg": [1.0, 0.5], "front_chain": "tightest_first"}})
    assert suite.optimal.front_chain == "tightest_first"
    assert suite.optimal.as_dict()["front_chain"] == "tightest_first"
    tolerances = {(sc, spec.label, seed): 0.7 for sc in suite.scenarios for spec in suite.references
                  for seed in suite.seeds}
    problems = suite_problems(suite, tolerances)
    episode = [p for purpose, p in problems if purpose == "episode"][0]
    own = {p["tracking"]["rms_deg"]: p for purpose, p in problems
           if purpose == "front" and p["reference"] == episode["reference"]
           and p["env_kwargs"] == episode["env_kwargs"] and p["seed"] == episode["seed"]}
    assert own[0.5]["starts"] == list(SUITE_STARTS)  # tighter than the episode's 0.7 deg: from the rollouts
    assert own[1.0]["starts"] == [solution_start(cache.problem_key(episode))]
    assert "front_chain" not in validate_suite({**TINY, "baselines": ["antiresonance", "optimal"]}).optimal.as_dict()
    with pytest.raises(ValueError, match="optimal.front_chain must be one of outward, tightest_first, got 'up'"):
        validate_suite({**TINY, "baselines": ["antiresonance", "optimal"], "optimal": {"front_chain": "up"}})


def test_the_optimal_method_may_solve_a_subset_of_the_scenarios_and_seeds():
    suite = {**TINY, "baselines": ["antiresonance", "optimal"], "scenarios": ["nominal", "friction"],
             "seeds": [0, 1, 2]}
    full = validate_suite(suite).optimal
    assert full.scenarios is None and full.seeds is None  # absent: every one (Suite.optimal_cases)
    part = validate_suite({**suite, "optimal": {"scenarios": ["friction"], "seeds": [2, 0]}}).optimal
    assert part.scenarios == ("friction",) and part.seeds == (0, 2)  # in the suite's order
    for bad in ({"scenarios": ["noise"]}, {"seeds": [3]}, {"seeds": []}, {"seeds": [0, 0]}, {"seeds": [True]},
                {"scenarios": "nominal"}):
        key = next(iter(bad))
        with pytest.raises(ValueError, match=f"optimal.{key} must be a non-empty list of the suite's {key}"):
            validate_suite({**suite, "optimal": bad})
    with pytest.raises(ValueError, match="optimal must be a mapping"):
        validate_suite({**suite, "optimal": [1]})


def test_two_references_with_one_label_are_an_error_not_a_merged_column():
    a = {"kind": "multisine", "amplitudes_deg": [7.0, 3.0], "frequencies_hz": [1.5, 2.7], "phases_rad": [0.0, 0.0]}
    b = {**a, "amplitudes_deg": [3.0, 7.0]}  # other amplitudes, the same frequencies: the same label
    with pytest.raises(ValueError, match="references 0 and 1 share the label 'multisine 1.5\\+2.7 Hz'"):
        validate_suite({**TINY, "references": [a, b]})
    validate_suite({**TINY, "references": [a, {**a, "frequencies_hz": [1.5, 2.9]}]})  # distinct labels pass


def test_report_on_a_tiny_suite_has_every_column_and_plot(tmp_path):
    suite = validate_suite({**TINY, "targets": [{"kind": "rms_at_most", "agents": ["ppo_stiffness"],
                                                 "scenario": "nominal", "rms_deg": 0.5}]})
    result = run_suite(suite, root=ROOT)
    rows = result.rows
    assert len(rows) == 5 * 2 * 3 * 2
    report = write_report(tmp_path, suite, result, command="test")
    text = report.read_text()
    for label in ("## Verdicts", "Cases: who tracks", "RMS tracking error [deg]", "total energy [J]",
                  "mean input power [W]",
                  "peak abs torque tau_i [Nm]", "max abs tracking error", "steps at the torque limit",
                  "terminated early", "setting energy",
                  "stiffness-change work", "ppo_stiffness"):
        assert label in text, label
    # the paper points are computed, not the paper's constants printed back: the report's own k_a, k_02
    from vts_rl import analysis

    k_a, k_02 = float(analysis.antiresonance_stiffness(2.0)), float(analysis.second_mode_stiffness(2.0))
    assert f"k_a(2 Hz) = {k_a:.3f} Nm/rad" in text and f"k_02(2 Hz) = {k_02:.3f} Nm/rad" in text
    assert abs(k_a - 123.41) < 0.05 and abs(k_02 - 73.59) < 0.05  # the paper's values, to its digits
    for png in ("error_vs_frequency.png", "energy_vs_frequency.png", "pareto.png", "traces.png"):
        assert (tmp_path / png).stat().st_size > 10_000, png
        assert f"({png})" in text
    import gzip

    with gzip.open(tmp_path / "episodes.csv.gz", "rt") as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == len(rows) and set(METRIC_NAMES) <= set(table[0])
    assert {r["method"] for r in table} == {"antiresonance", "second_mode", "stiff", "oracle", "ppo_stiffness"}
    from vts_rl.benchmark.report import read_episodes

    assert read_episodes(tmp_path) == json.loads(json.dumps(rows))
    # the same bytes on every run (no timestamp in the gzip header)
    first = (tmp_path / "episodes.json.gz").read_bytes()
    write_report(tmp_path, suite, result, command="test")
    assert (tmp_path / "episodes.json.gz").read_bytes() == first
    # the suite's target, measured and written into the report and the results file
    (target,) = json.loads((tmp_path / "results.json").read_text())["targets"]
    assert target["agent"] == "ppo_stiffness" and target["kind"] == "rms_at_most" and "## Targets" in text


def test_report_is_deterministic_under_its_seeds(tmp_path):
    suite = validate_suite({**TINY, "agents": [], "scenarios": ["noise"], "seeds": [3]})
    a = run_suite(suite, root=ROOT).rows
    b = run_suite(suite, root=ROOT).rows
    assert a == b


def test_benchmark_baseline_rows_equal_the_baseline_loop():
    suite = validate_suite({**TINY, "agents": [], "baselines": ["antiresonance"], "scenarios": ["nominal"],
                            "seeds": [0], "episode_steps": 1000,
                            "references": [{"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}]})
    row = run_suite(suite, root=ROOT).rows[0]
    env = gym.make("vts_rl/VTS-v0", reference={"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0})
    ep = run_episode(env, FeedbackLinearizationPolicy(env, stiffness="antiresonance"), seed=0)
    direct = episode_metrics(ep, env.unwrapped.params.torque_limit_nm)
    assert {k: row[k] for k in METRIC_NAMES} == direct
    # and the steady state is the one tests/test_baseline.py checks: below 0.1 deg after the transient
    m = ep.window(2.0)
    assert math.degrees(np.sqrt(np.mean(ep.info["tracking_error_rad"][m] ** 2))) < 0.1


def test_statistics():
    mean, lo, hi = mean_ci([1.0, 2.0, 3.0, 4.0])
    assert mean == 2.5 and lo < mean < hi
    assert iqm([1, 2, 3, 4, 100, -100, 2.5, 3.5]) == pytest.approx(np.mean([2, 2.5, 3, 3.5]))
    v, lo, hi = iqm_stratified_ci(np.arange(12.0).reshape(3, 4))
    assert lo <= v <= hi


def test_cli_benchmark_and_bad_suites(tmp_path):
    suite = tmp_path / "suite.yaml"
    import yaml

    suite.write_text(yaml.safe_dump({**TINY, "agents": [], "scenarios": ["nominal"], "seeds": [0],
                                     "references": TINY["references"][:1], "baselines": ["antiresonance"]}))
    assert main(["benchmark", "--suite", str(suite), "--out", str(tmp_path / "rep"), "--quiet"]) == 0
    assert (tmp_path / "rep" / "report.md").is_file()
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({**TINY, "scenario": ["nominal"]}))
    assert main(["benchmark", "--suite", str(bad), "--out", str(tmp_path / "x"), "--quiet"]) == 2
    with pytest.raises(ValueError, match="unknown baseline 'pid'"):
        validate_suite({**TINY, "baselines": ["pid"]})


def test_iqm_over_three_training_seeds(tmp_path):
    import shutil

    for seed in range(3):
        shutil.copytree(ROOT / "agents" / "ppo_stiffness", tmp_path / "grp" / f"seed_{seed}")
    suite = validate_suite({**TINY, "agents": [], "baselines": ["antiresonance"], "scenarios": ["nominal"],
                            "seeds": [0], "references": TINY["references"][:2]})
    result = run_suite(suite, extra_agents=[tmp_path / "grp" / f"seed_{s}" for s in range(3)], root=ROOT)
    assert {m.name for m in result.methods} >= {"grp/seed_0", "grp/seed_1", "grp/seed_2"}
    text = write_report(tmp_path / "rep", suite, result).read_text()
    # the seeds form one group (configs equal but for the seed); its verdict and IQMs are over the three
    assert "**grp** (3 training seeds)" in text and "passes the gate in" in text
    verdict = [v for v in json.loads((tmp_path / "rep" / "results.json").read_text())["verdicts"]
               if v["kind"] == "agent"][0]
    assert verdict["group"] == "grp" and verdict["seeds"] == 3 and len(verdict["all"]["won_per_seed"]) == 3
    assert "| grp | agent (RL) | 3 |" in (tmp_path / "rep" / "leaderboard.md").read_text()


def test_the_optimal_method_is_replayed_bounded_by_the_baseline_and_reported(tmp_path, monkeypatch):
    # 1 s episodes and one front tolerance: three solves, about 50 s here (150 steps and two: 120 s)
    suite = validate_suite({"version": 1, "seeds": [0], "episode_steps": 100, "scenarios": ["nominal", "friction"],
                            "references": [{"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}],
                            "baselines": ["antiresonance", "oracle", "optimal"], "agents": [],
                            "optimal": {"front_rms_deg": [1.0]}})
    result = run_suite(suite, root=ROOT, optimal_cache=tmp_path / "cache", jobs=1, solve_progress=False)
    for scenario in ("nominal", "friction"):
        law = [r for r in result.rows if r["method"] == "antiresonance" and r["scenario"] == scenario][0]
        opt = [r for r in result.rows if r["method"] == "optimal" and r["scenario"] == scenario][0]
        # met to IPOPT's feasibility tolerance: 1e-4 on (RMS / bound)^2, i.e. 5e-5 of the bound
        assert opt["rms_error_deg"] <= tolerance_deg(law["rms_error_deg"]) * (1 + 5e-5)
        assert opt["total_energy_j"] < law["total_energy_j"]
        # on the episode's front at their own errors: the optimum itself at 1 (the front through its own point,
        # within RMS_MATCH_REL of its error), the law above it
        assert opt["energy_x_optimal"] == pytest.approx(1.0, rel=1e-3) and law["energy_x_optimal"] > 1.0
        # nominal has the 1 deg front point beyond both errors; friction only the episode's own solve
        expected = "on the front" if scenario == "nominal" else "looser than the front"
        assert opt["optimum_position"] == law["optimum_position"] == expected
    assert all(r["converged"] for r in result.optimal + result.fronts) and len(result.fronts) == 1
    # the front point's bound (1 deg) is looser than the episode's: it never shows more energy
    from vts_rl.benchmark.optimal_report import reported_point

    nominal = [r for r in result.optimal if r["scenario"] == "nominal"][0]
    assert nominal["tolerance_rms_deg"] < 1.0
    assert reported_point(result.fronts[0])[0] <= reported_point(nominal)[0] * (1 + 1e-6)
    text = write_report(tmp_path / "rep", suite, result).read_text()
    assert "x optimal" in text and "normalized energy score" in text and "Optimal-control checks" in text
    assert (tmp_path / "rep" / "fronts.png").stat().st_size > 10_000 and "(fronts.png)" in text
    assert json.loads((tmp_path / "rep" / "optimal.json").read_text())["episodes"][0]["converged"]
    # a second run reads every solution from the cache: the solver is never called
    import vts_rl.optimal.batch as batch

    def no_solve(*args):
        raise AssertionError("solved again despite the cache")

    monkeypatch.setattr(batch, "_solve_and_save", no_solve)
    again = run_suite(suite, root=ROOT, optimal_cache=tmp_path / "cache", jobs=1, solve_progress=False)
    assert [r for r in again.rows if r["method"] == "optimal"] == [r for r in result.rows if r["method"] == "optimal"]
    # the optimum on one scenario only (its episode is cached): the other's episodes carry no multiple
    part = validate_suite({**suite.as_dict(), "optimal": {"front_rms_deg": [], "scenarios": ["friction"]}})
    some = run_suite(part, root=ROOT, optimal_cache=tmp_path / "cache", jobs=1, solve_progress=False)
    assert [r["scenario"] for r in some.rows if r["method"] == "optimal"] == ["friction"] and not some.fronts
    assert all((r["energy_x_optimal"] is None) == (r["scenario"] == "nominal") for r in some.rows)
    text = write_report(tmp_path / "part", part, some).read_text()
    assert ("5 episodes: 2 methods x 2 scenarios x 1 references x 1 seeds (100 steps each), and the optimal "
            "method's 1 (scenarios friction; seeds 0).") in text
