"""The optimal-control solutions that ship in the package (vts_rl/data/optimal), checked as data.

Each file must be what its name says (the key of the problem it records), belong to a shipped suite
(no orphans in the wheel) and replay in its own env to the optimizer's energy and within its RMS
bound; and the README's optimal report must find every solution it needs without solving.
"""

import functools
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from vts_rl import cli
from vts_rl.benchmark import load_suite
from vts_rl.benchmark.run import optimal_problems
from vts_rl.benchmark.suite import reference_label, validate_suite
from vts_rl.optimal import cache, checkpoint
from vts_rl.optimal.batch import SUITE_STARTS, finished_line, starts_spread
from vts_rl.optimal.replay import replay
from vts_rl.optimal.solver import CONVERGED

ROOT = Path(__file__).resolve().parents[1]
# the suites whose solutions the package may ship
SOLVED_SUITES = ("benchmark_suite.yaml", "benchmark_optimal.yaml", "benchmark_v2.yaml", "benchmark_broad.yaml")
SHIPPED_FILES = sorted(cache.SHIPPED.rglob("*.npz"))
ENERGY_RTOL = 0.01  # the replay bound
# optima of ~0 J (a free resonance, 1.5e-13 J) are compared absolutely; 1e-3 J was 4 % of the 0.0236 J
# optimum (the audit); the 121 shipped replays agree within 9.6e-8 J below 0.01 J (7.2e-5 relative above)
ENERGY_ATOL_J = 1e-6
RMS_RTOL = 1e-4  # IPOPT's constraint tolerance on the RMS bound, relative


@functools.lru_cache(maxsize=None)  # several tests read the same suite's problems (its baseline runs: seconds)
def _problems(suite_file: str) -> list:
    return optimal_problems(load_suite(ROOT / "configs" / suite_file))


def _recorded_problem(solution) -> dict:
    problem = dict(solution.problem)
    problem.setdefault("starts", list(SUITE_STARTS))  # records written before the starts were recorded
    return problem


@pytest.mark.parametrize("suite_file", ["benchmark_suite.yaml", "benchmark_optimal.yaml", "benchmark_v2.yaml",
                                        "benchmark_broad.yaml"])
def test_every_solution_of_a_suite_the_readme_runs_ships(suite_file):
    """The README's commands must finish in minutes on a fresh clone, not start hours of solves: the main
    suite, the quick optimal one, v2 and the broad_band suite name `optimal`, and every one of the episodes
    it is solved for (tolerances from their antiresonance episodes) and front points has a shipped
    solution, found by the same key the benchmark computes."""
    suite = load_suite(ROOT / "configs" / suite_file)
    assert "optimal" in suite.baselines
    problems = _problems(suite_file)
    scenarios, seeds = suite.optimal_cases()
    refs = suite.optimal_references()
    episodes = len(refs) * len(scenarios) * len(seeds)
    fronts = episodes if suite.optimal.front_episodes == "all" else len(refs)
    assert len(problems) == episodes + fronts * len(suite.optimal.front_rms_deg)
    missing = [p for _, p in problems if cache.lookup(cache.problem_key(p), []) is None]
    assert not missing, f"{len(missing)} solutions of {suite_file} missing"


def test_every_shipped_solution_is_named_by_its_problem_and_belongs_to_a_shipped_suite():
    assert SHIPPED_FILES
    keys = {cache.problem_key(p) for name in SOLVED_SUITES for _, p in _problems(name)}
    for path in SHIPPED_FILES:
        assert cache.problem_key(_recorded_problem(cache.load(path))) == path.stem, path
    orphans = [path.name for path in SHIPPED_FILES if path.stem not in keys]
    assert not orphans, f"shipped solutions no shipped suite asks for: {orphans}"


@pytest.mark.parametrize("path", SHIPPED_FILES, ids=[p.stem[:8] for p in SHIPPED_FILES])
def test_every_shipped_solution_replays_in_its_env(path):
    solution = cache.load(path)
    _, metrics = replay(solution)
    if metrics["terminated"]:
        # a problem the solver found no trajectory within the env's limits for (the 7 Hz sine of v2, where
        # every method terminates): shipped so that no report solves it again, never a point of a front
        # (`optimal_report.optimum_points` leaves terminated replays out)
        assert not solution.converged and solution.solver_status not in CONVERGED
        return
    if not solution.converged:
        # a solve that did not converge says so, and the reports use it only through its replay (the
        # trajectory the env really runs, an upper bound on the least energy at the error it reaches):
        # its last iterate may still violate the dynamics (the 0.05 deg bound that an episode's start
        # cannot reach: 3.599 J as iterated, 3.663 J replayed at 0.179 deg)
        assert solution.solver_status not in CONVERGED
        return
    assert metrics["total_energy_j"] == pytest.approx(solution.total_energy_j, rel=ENERGY_RTOL, abs=ENERGY_ATOL_J)
    bound_deg = solution.problem["tracking"]["rms_deg"]
    assert metrics["rms_error_deg"] <= bound_deg * (1 + RMS_RTOL)


def test_a_shipped_file_holds_the_controls_and_start_and_loads_the_trajectory_the_env_runs(tmp_path):
    """The file keeps what fixes a solution (torques, bearing targets, start: float64); loading restores
    the states the env runs under them, the replay's link angle, and saving again gives the same bytes."""
    path = next(p for p in SHIPPED_FILES if cache.load(p).converged)  # its replay runs the whole episode
    with np.load(path, allow_pickle=False) as data:
        assert set(data.files) == {"meta", *cache.STORED, "start_state", "start_bearing_position_m"}
        assert all(data[name].dtype == np.float64 for name in data.files if name != "meta")
    solution = cache.load(path)
    episode, _ = replay(solution)
    np.testing.assert_allclose(solution.state[1:, 0], episode.link_angle_rad, rtol=0, atol=1e-9)  # period ends 1..N
    assert len(solution.state) == len(solution.input_torque_nm) + 1
    again = cache.save(tmp_path, path.stem, solution)
    assert again.read_bytes() == path.read_bytes()


def test_a_finished_solve_is_one_log_line_naming_its_case():
    """What `vts-rl optimal` prints as each solve of a campaign finishes (hours between lines)."""
    solution = cache.load(SHIPPED_FILES[0])
    line = finished_line(solution)
    problem = solution.problem
    assert "\n" not in line and line.startswith(f"solved {problem['env_kwargs']['scenario']} | ")
    for part in (reference_label(problem["reference"]), f"seed {problem['seed']}",
                 f"RMS <= {problem['tracking']['rms_deg']:g} deg", f"{solution.total_energy_j:.6g} J",
                 solution.solver_status):
        assert part in line


def test_status_lists_the_solved_and_the_missing_problems_and_writes_nothing(tmp_path, capsys):
    data = load_suite(ROOT / "configs" / "benchmark_optimal.yaml").as_dict()
    data.update(seeds=[0], references=[{"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0},
                                       {"kind": "sine", "frequency_hz": 2.2, "amplitude_deg": 10.0}])
    data["optimal"]["front_rms_deg"] = [0.5, 1.0]  # the 2 Hz ones ship (the main suite's front)
    suite = validate_suite(data)
    path = tmp_path / "suite.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "solutions"
    unsolved, = [p for purpose, p in optimal_problems(suite)
                 if p["reference"]["frequency_hz"] == 2.2 and purpose == "episode"]
    attempt = {"start": "oracle", "solver_status": "Solve_Succeeded", "converged": True, "total_energy_j": 1.25,
               "iterations": 9, "pattern_rounds": 1, "solve_time_s": 60.0}  # a start finished before an interruption
    checkpoint.save_start(checkpoint.partial_dir(out, cache.problem_key(unsolved)), "oracle", np.zeros(3),
                          np.zeros(2), attempt)
    assert cli.main(["optimal", "--suite", str(path), "--out", str(out), "--status"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("episode solved nominal | sine 2 Hz | seed 0 | RMS <= ")
    assert lines[1].startswith("episode missing nominal | sine 2.2 Hz | seed 0 | RMS <= ")
    assert lines[1].endswith(" deg (started; checkpointed: oracle 1.25 J, 60 s)")
    assert lines[2].startswith("front   solved nominal | sine 2 Hz | seed 0 | RMS <= 0.5 deg: ")
    assert "Solve_Succeeded" in lines[2] and " (starts: solution " in lines[2]  # started from the episode's
    assert lines[3].startswith("front   solved nominal | sine 2 Hz | seed 0 | RMS <= 1 deg: ")
    waits = " (waits for the {} deg solve it starts from)"
    assert lines[4] == "front   missing nominal | sine 2.2 Hz | seed 0 | RMS <= 0.5 deg" + waits.format(
        unsolved["tracking"]["rms_deg"])
    assert lines[5] == "front   missing nominal | sine 2.2 Hz | seed 0 | RMS <= 1 deg" + waits.format(0.5)
    assert lines[6].startswith("3 of 6 solved; solve time min ")
    # per solver (the targets: median and 99th percentile per problem, share converged)
    solvers = [line for line in lines[7:] if " problems, solve time median " in line]
    assert solvers and all("99th percentile" in line and "; converged " in line for line in solvers)
    assert sum(int(line.split(": ")[1].split(" ")[0]) for line in solvers) == 3
    assert not out.exists()


def test_the_log_line_names_each_start_where_a_solve_had_two():
    """Where two starts end at different local optima, the line shows both (the solution is the best found)."""
    two = next(s for s in map(cache.load, SHIPPED_FILES) if [a["converged"] for a in s.attempts] == [True, True])
    line = finished_line(two)
    for attempt in two.attempts:
        assert f"{attempt['start']} {attempt['total_energy_j']:.4g} J" in line
    low, high = starts_spread(two) or (math.nan, math.nan)
    energies = sorted(max(a["total_energy_j"], 0.0) for a in two.attempts)
    assert (low, high) == (energies[0], energies[1])
    assert two.total_energy_j == pytest.approx(low, rel=1e-6, abs=1e-6)  # the kept solution is the better start
