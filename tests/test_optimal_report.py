"""The report's optimal-control sections (`vts_rl.benchmark.optimal_report`): the optimizer's own checks,
the front tables and plots, the score line, and which points of a front count."""

from pathlib import Path

from vts_rl.benchmark import load_suite, run_suite, validate_suite

ROOT = Path(__file__).resolve().parents[1]


def test_replay_agreement_of_a_zero_energy_optimum_is_stated_in_joules_not_percent():
    from vts_rl.benchmark.optimal_report import optimal_checks

    base = {"purpose": "episode", "scenario": "nominal", "seed": 0, "converged": True,
            "solver_status": "Solve_Succeeded", "replay_rms_error_deg": 0.1, "replay_terminated": 0,
            "solve_time_s": 10.0}
    records = [{**base, "reference": "sine 2 Hz", "optimizer_energy_j": 2.0, "replay_energy_j": 2.0002},
               {**base, "reference": "sine 3.5 Hz", "optimizer_energy_j": 1.5e-13, "replay_energy_j": 3.5e-10}]
    line = optimal_checks(records)[1]
    assert "within 0.01 % (largest relative difference); 1 optimum below 1 mJ within 3.5e-10 J" in line, line
    # a stopped iterate (it may violate the dynamics) is no check of the optimizer: the agreement is the
    # converged solves'; its replay is counted where it terminated
    stopped = {**base, "reference": "sine 7 Hz", "converged": False, "solver_status": "Infeasible_Problem_Detected",
               "optimizer_energy_j": 118.4, "replay_energy_j": 10.0, "replay_terminated": 1}
    lines = optimal_checks(records + [stopped])
    assert "within 0.01 % (largest relative difference)" in lines[1] and "1 replays terminated early" in lines[1]
    assert lines[-1] == "not converged: episode nominal / sine 7 Hz / seed 0: Infeasible_Problem_Detected"
    # the convergence rate is also given over the solves whose replay runs to the end (a terminated one has no point)
    assert lines[0].startswith("2 of 3 solves converged") and "of the 2 whose replay runs its episode to the end, 2 " \
        "(100.0 %)" in lines[0], lines[0]


def test_the_front_table_names_a_tighter_solve_that_found_less_energy_and_the_episodes_own_point():
    from vts_rl.benchmark.optimal_report import md_fronts, optimal_checks

    base = {"scenario": "nominal", "seed": 0, "reference": "sine 2 Hz", "converged": True,
            "solver_status": "Solve_Succeeded", "replay_terminated": 0, "solve_time_s": 10.0}
    episode = {**base, "purpose": "episode", "tolerance_rms_deg": 0.17, "optimizer_energy_j": 1.78,
               "replay_energy_j": 1.78, "replay_rms_error_deg": 0.17}
    loose = {**base, "purpose": "front", "tolerance_rms_deg": 0.5, "optimizer_energy_j": 2.5, "replay_energy_j": 2.5,
             "replay_rms_error_deg": 0.5, "reported": {"from_rms_deg": 0.17, "converged": True,
                                                       "optimizer_energy_j": 1.78, "replay_energy_j": 1.78,
                                                       "replay_rms_error_deg": 0.17}}
    own = {**loose, "tolerance_rms_deg": 1.0, "optimizer_energy_j": 0.9, "replay_energy_j": 0.9,
           "replay_rms_error_deg": 1.0}
    del own["reported"]
    text = "\n".join(md_fronts([loose, own], [episode], "nominal", 0))
    assert "| sine 2 Hz | 1.780 at RMS <= 0.17 deg | 1.780 (the RMS <= 0.17 deg solve) | 0.900 |" in text, text
    # a stopped iterate that misses its bound says where its replay is
    tight = {**own, "tolerance_rms_deg": 0.01, "converged": False, "replay_energy_j": 41.1,
             "replay_rms_error_deg": 0.289}
    table_lines = md_fronts([tight, loose, own], [episode], "nominal", 0)
    assert "| 41.1 (not converged; at 0.289 deg) |" in "\n".join(table_lines)
    assert ("a tighter bound's solve found less energy: front nominal / sine 2 Hz / seed 0 at RMS <= 0.5 deg: "
            "own solve 2.500 J, the RMS <= 0.17 deg solve 1.780 J (reported)") in optimal_checks([episode, loose, own])




def test_the_front_is_drawn_as_energy_over_rms_error():
    """front_plot's line is (RMS error, energy); before it plotted (energy, RMS error)."""
    from vts_rl.benchmark.plots import front_points

    fronts = [{"reference": "r", "replay_energy_j": e, "replay_rms_error_deg": rms, "converged": True}
              for e, rms in ((2.0, 0.5), (0.5, 2.0), (1.0, 1.0))]
    assert front_points(fronts, "r") == [(0.5, 2.0), (1.0, 1.0), (2.0, 0.5)]
    # a solve whose replay terminated (no trajectory within the env's limits) is no point of the front
    fronts.append({"reference": "r", "replay_energy_j": 0.1, "replay_rms_error_deg": 30.0, "converged": False,
                   "replay_terminated": 1})
    assert front_points(fronts, "r") == [(0.5, 2.0), (1.0, 1.0), (2.0, 0.5)]


def test_the_score_line_says_what_the_optimum_was_solved_at():
    """The report states, per suite, which episodes have an optimum and at which bounds; without a front the
    score is an upper bound of the score at a method's own error, and it says so."""
    from vts_rl.benchmark.report import _score_line

    with_front = load_suite(ROOT / "configs" / "benchmark_optimal.yaml")
    line = _score_line(with_front)
    assert "(10 of 10 references; scenarios nominal; seeds 0, 1)" in line
    assert "a front at 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5 deg on every solved episode" in line
    assert "upper bound" not in line
    data = with_front.as_dict()
    data["optimal"]["front_rms_deg"] = []
    assert "so the score is an upper bound" in _score_line(validate_suite(data))


def test_the_optimum_of_an_iid_reference_is_reported_under_its_suite_label(tmp_path):
    """A drawn reference's problem holds it without the suite's name ("iid 01: ..."): its optimal row and
    record carry the suite's label, as every other method's rows do (the v2 fronts run stopped on a KeyError)."""
    suite = validate_suite({"version": 1, "seeds": [0], "episode_steps": 50, "scenarios": ["nominal"],
                            "training_family": {"kinds": ["sine"], "frequency_hz": [1.5, 2.5],
                                                "amplitude_deg": [5.0, 10.0]},
                            "references": [{"kind": "sine", "frequency_hz": 0.3, "amplitude_deg": 10.0}],
                            "iid_references": {"count": 1, "seed": 1},
                            "baselines": ["antiresonance", "optimal"], "agents": [],
                            "optimal": {"front_rms_deg": []}})  # every reference, the drawn one included
    label = suite.references[1].label
    assert label.startswith("iid 01: ")
    result = run_suite(suite, root=ROOT, optimal_cache=tmp_path / "cache", jobs=1, solve_progress=False)
    assert [r["reference"] for r in result.rows if r["method"] == "optimal"] == ["sine 0.3 Hz", label]
    assert [r["reference"] for r in result.optimal] == ["sine 0.3 Hz", label]


def test_a_front_point_whose_reported_trajectory_terminated_is_no_point():
    """A bound may report a tighter solve's trajectory; where that one's replay terminated, neither the
    verdicts nor the plot use it, whatever the bound's own replay did."""
    from vts_rl.benchmark.optimal_report import optimum_points
    from vts_rl.benchmark.plots import front_points

    base = {"scenario": "nominal", "seed": 0, "reference": "sine 7 Hz", "converged": False, "replay_terminated": 0,
            "replay_energy_j": 130.0, "replay_rms_error_deg": 31.0}
    via_terminated = {**base, "reported": {"from_rms_deg": 0.01, "converged": False, "replay_energy_j": 116.0,
                                           "replay_rms_error_deg": 0.221, "replay_terminated": 1}}
    assert optimum_points([], [via_terminated]) == {} and front_points([via_terminated], "sine 7 Hz") == []
    assert optimum_points([], [base]) == {("nominal", "sine 7 Hz", 0): [(31.0, 130.0)]}
