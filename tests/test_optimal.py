"""The optimal-control oracle, checked without trusting the optimizer.

Horizons are 1-1.5 s (100-150 control periods) so that the suite stays fast; the 10 s numbers of the shipped
suite are in docs/optimal.md, produced by `vts-rl optimal`.
"""

import contextlib
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from processes import alive, child_pids

from vts_rl import analysis, optimal
from vts_rl.baselines import find_batch
from vts_rl.optimal import cache
from vts_rl.optimal.batch import tolerance_deg
from vts_rl.optimal.episode_env import make_env
from vts_rl.params import DEFAULT_PARAMS as P
from vts_rl.references import make_reference

SINE = {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}
MULTISINE = {"kind": "multisine", "amplitudes_deg": [7.0, 3.0], "frequencies_hz": [1.5, 2.7], "phases_rad": [0.0, 0.0]}
HORIZON_S = 1.5  # three periods of the 2 Hz sine


STARTS = ("oracle", "mid_range")  # at 2 Hz the antiresonance start is the oracle's (deduplicated anyway)


@pytest.fixture(scope="module")
def sine_free():
    return optimal.solve(SINE, duration_s=HORIZON_S, tracking="exact", initial_state="free", starts=STARTS)


@pytest.fixture(scope="module")
def sine_constant():
    return optimal.solve(SINE, duration_s=HORIZON_S, tracking="exact", initial_state="free", stiffness="constant",
                         starts=STARTS)


def test_steady_sine_optimum_is_at_or_below_the_best_constant_stiffness_and_stays_near_it(sine_free, sine_constant):
    assert sine_free.converged and sine_constant.converged
    assert sine_free.total_energy_j <= sine_constant.total_energy_j * (1 + 1e-6)
    k_best, e_flat = analysis.best_constant_stiffness(make_reference(SINE), duration_s=HORIZON_S)
    assert np.all(np.abs(sine_free.stiffness_nm_per_rad - k_best) < 1.0)
    assert np.all(np.abs(sine_constant.stiffness_nm_per_rad - k_best) < 1.0)
    # the env's held torque costs a little more than the continuous inverse dynamics, not orders more
    assert e_flat < sine_constant.total_energy_j < 1.1 * e_flat


def test_solution_replays_in_the_env_and_an_independent_integrator_tracks_the_reference(sine_free):
    episode, metrics = optimal.replay(sine_free)
    assert not metrics["terminated"] and episode.steps == len(sine_free.input_torque_nm)
    assert metrics["total_energy_j"] == pytest.approx(sine_free.total_energy_j, rel=0.01)
    assert metrics["rms_error_deg"] < 1e-6
    link = optimal.integrate_independently(sine_free)
    assert np.degrees(np.max(np.abs(link - sine_free.reference_rad[1:]))) < 1e-3


def test_every_constraint_holds_and_energies_are_non_negative(sine_free):
    s = sine_free
    for key in ("motion_energy_j", "setting_energy_j", "stiffness_work_j"):
        assert getattr(s, key) >= 0.0
    assert s.total_energy_j == pytest.approx(s.motion_energy_j + s.setting_energy_j + s.stiffness_work_j)
    assert np.all(np.abs(s.input_torque_nm) <= P.torque_limit_nm + 1e-9)
    assert np.all((s.bearing_position_m >= P.active_length_min_m - 1e-12)
                  & (s.bearing_position_m <= P.active_length_max_m + 1e-12))
    speed = np.abs(np.diff(s.bearing_position_m)) / 0.01
    assert np.all(speed <= P.bearing_speed_max_m_per_s * (1 + 1e-9))
    assert s.max_error_deg < 1e-6


def test_time_varying_optimum_is_never_worse_than_the_best_constant_on_a_multisine():
    kwargs = {"duration_s": 1.0, "tracking": "exact", "starts": ("oracle",)}
    free = optimal.solve(MULTISINE, **kwargs)
    constant = optimal.solve(MULTISINE, stiffness="constant", **kwargs)
    assert free.converged and constant.converged
    assert free.total_energy_j <= constant.total_energy_j * (1 + 1e-6)
    assert np.ptp(free.stiffness_nm_per_rad) > 1.0  # it does use the bearing
    _, metrics = optimal.replay(free)
    assert metrics["total_energy_j"] == pytest.approx(free.total_energy_j, rel=0.01)
    assert metrics["rms_error_deg"] < 1e-6


def test_an_rms_bound_is_met_and_replayed():
    sol = optimal.solve(MULTISINE, duration_s=1.0, tracking={"rms_deg": 0.2}, starts=("oracle",))
    assert sol.converged and sol.rms_error_deg <= 0.2 * (1 + 5e-5)  # IPOPT's feasibility tolerance
    _, metrics = optimal.replay(sol)
    assert metrics["total_energy_j"] == pytest.approx(sol.total_energy_j, rel=0.01)
    assert metrics["rms_error_deg"] == pytest.approx(sol.rms_error_deg, abs=1e-4)


def test_episode_start_with_model_mismatch_uses_the_episodes_true_plant():
    sol = optimal.solve(SINE, duration_s=1.0, tracking={"rms_deg": 0.3}, initial_state="episode",
                        env_kwargs={"scenario": "mismatch"}, seed=3, starts=("antiresonance",))
    assert sol.converged
    episode, metrics = optimal.replay(sol)
    assert metrics["total_energy_j"] == pytest.approx(sol.total_energy_j, rel=0.01)
    assert metrics["rms_error_deg"] <= 0.3 * (1 + 5e-5)
    # the start is the episode's own, not the optimizer's choice
    env = make_env(SINE, 1.0, 100.0, {"scenario": "mismatch"}, None)
    env.reset(seed=3)
    np.testing.assert_array_equal(find_batch(env).states[0], sol.state[0])


def test_an_infeasible_problem_is_reported_not_returned_as_a_number():
    # 0.5 deg of start perturbation cannot be removed within one 10 ms period
    sol = optimal.solve(SINE, duration_s=0.1, tracking={"max_deg": 1e-3}, initial_state="episode", seed=0,
                        starts=("antiresonance",))
    assert not sol.converged
    assert sol.solver_status == "Infeasible_Problem_Detected"


@pytest.mark.parametrize("tracking, fragment", [("tight", "tracking must be"), ({"rms_deg": -1}, "tracking must be"),
                                                ({"rms_deg": 1, "max_deg": 1}, "tracking must be")])
def test_bad_arguments_are_named(tracking, fragment):
    with pytest.raises(ValueError, match=fragment):
        optimal.solve(SINE, tracking=tracking)
    with pytest.raises(ValueError, match="initial_state"):
        optimal.solve(SINE, initial_state="rest")


def test_cache_round_trip_and_keys(tmp_path, sine_free):
    key = cache.problem_key(sine_free.problem)
    assert cache.lookup(key, [tmp_path]) is None
    cache.save(tmp_path, key, sine_free)
    back = cache.lookup(key, [tmp_path])
    np.testing.assert_array_equal(back.input_torque_nm, sine_free.input_torque_nm)
    np.testing.assert_array_equal(back.bearing_target_m, sine_free.bearing_target_m)
    # the file keeps the controls and the start; the rest is the env's trajectory under them, the optimizer's
    # to its dynamics residual (converged: ~1e-14 here)
    np.testing.assert_array_equal(back.state[0], sine_free.state[0])
    np.testing.assert_allclose(back.state, sine_free.state, rtol=0, atol=1e-9)
    np.testing.assert_allclose(back.stiffness_nm_per_rad, sine_free.stiffness_nm_per_rad, rtol=1e-9)
    assert back.total_energy_j == sine_free.total_energy_j and back.problem == sine_free.problem
    other = {**sine_free.problem, "seed": 1}
    assert cache.problem_key(other) != key
    assert tolerance_deg(0.2921234) == pytest.approx(0.292124) and tolerance_deg(0.3) == 0.3
    assert math.isclose(tolerance_deg(0.1234561), 0.123457)


def test_a_worker_loads_a_solution_saved_meanwhile_instead_of_solving_it_again(tmp_path, sine_free, monkeypatch):
    from vts_rl.optimal import batch

    prob = sine_free.problem
    assert prob["starts"] == list(STARTS)  # the record names the starts (part of the key)
    cache.save(tmp_path, cache.problem_key(prob), sine_free)

    def no_solve(**_):
        raise AssertionError("solved a problem whose solution is in the folder")

    monkeypatch.setattr(batch, "solve", no_solve)
    key, sol = batch._solve_and_save(prob, str(tmp_path), {})
    assert key == cache.problem_key(prob) and sol.total_energy_j == sine_free.total_energy_j


def test_an_interrupted_solve_resumes_at_its_next_start_with_the_same_solution(tmp_path, monkeypatch):
    from vts_rl.optimal import ipopt_solve

    kw = dict(duration_s=0.5, tracking="exact", initial_state="free", starts=STARTS)
    whole = optimal.solve(SINE, **kw)
    real = ipopt_solve.solve_from
    solved: list = []

    def interrupted_after_one_start(*args, **kwargs):
        if solved:
            raise KeyboardInterrupt  # the session ends during the second start
        solved.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(ipopt_solve, "solve_from", interrupted_after_one_start)
    with pytest.raises(KeyboardInterrupt):
        optimal.solve(SINE, **kw, checkpoint_dir=tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"{STARTS[0]}.npz"]

    def count(*args, **kwargs):
        solved.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(ipopt_solve, "solve_from", count)
    resumed = optimal.solve(SINE, **kw, checkpoint_dir=tmp_path)
    assert len(solved) == 2  # only the second start was solved again
    for name in optimal.OptimalSolution.ARRAYS:
        np.testing.assert_array_equal(getattr(resumed, name), getattr(whole, name), err_msg=name)
    assert resumed.total_energy_j == whole.total_energy_j and resumed.start == whole.start
    untimed = [[{k: v for k, v in a.items() if k != "solve_time_s"} for a in s.attempts] for s in (resumed, whole)]
    assert untimed[0] == untimed[1]


def test_a_suite_may_solve_the_optimum_on_some_scenarios_and_seeds_only():
    from vts_rl.benchmark.suite import reference_label, validate_suite
    from vts_rl.optimal.batch import suite_problems

    data = {"version": 1, "scenarios": ["nominal", "friction"], "seeds": [0, 1], "episode_steps": 1000,
            "references": [SINE], "baselines": ["antiresonance", "optimal"],
            "optimal": {"front_rms_deg": [1.0], "scenarios": ["friction"], "seeds": [1]}}
    suite = validate_suite(data)
    tol = {(sc, reference_label(SINE), seed): 0.3 for sc in suite.scenarios for seed in suite.seeds}
    probs = suite_problems(suite, tol)
    assert [(purpose, p["env_kwargs"]["scenario"], p["seed"]) for purpose, p in probs] == [
        ("episode", "friction", 1), ("front", "friction", 1)]  # the front on the first solved case
    full = suite_problems(validate_suite({**data, "optimal": {"front_rms_deg": []}}), tol)
    assert [(p["env_kwargs"]["scenario"], p["seed"]) for _, p in full] == [
        ("nominal", 0), ("nominal", 1), ("friction", 0), ("friction", 1)]  # default: every episode


def test_a_terminated_solve_campaign_stops_its_worker_processes(tmp_path):
    """`kill PID` of `vts-rl optimal --jobs 2`: the workers (minutes-long solves) stop with it. (Frequencies
    no shipped solution has: both are solved, in two workers.)"""
    import yaml

    refs = [{**SINE, "frequency_hz": 2.2}, {**SINE, "frequency_hz": 1.3}]
    suite = {"version": 1, "seeds": [0], "episode_steps": 1000, "scenarios": ["nominal"], "references": refs,
             "baselines": ["antiresonance", "optimal"], "optimal": {"front_rms_deg": []}}
    (tmp_path / "suite.yaml").write_text(yaml.safe_dump(suite))
    proc = subprocess.Popen([sys.executable, "-m", "vts_rl.cli", "optimal", "--suite", str(tmp_path / "suite.yaml"),
                             "--out", str(tmp_path / "out"), "--jobs", "2"], stderr=subprocess.PIPE,
                            start_new_session=True)
    try:
        _terminate_and_check(proc)
    finally:  # a failure leaves nothing running: the campaign and its workers are one process group
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)


def _terminate_and_check(proc):
    deadline = time.time() + 120
    children: list = []
    while len(children) < 3 and time.time() < deadline and proc.poll() is None:  # two workers + their tracker
        time.sleep(0.2)
        children = child_pids(proc.pid)
    time.sleep(3.0)  # inside their solves
    assert proc.poll() is None and len(children) >= 3
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and b"interrupted" in err, err.decode()
    deadline = time.time() + 10  # the resource tracker ends once it sees its parent gone
    while alive(children) and time.time() < deadline:
        time.sleep(0.2)
    assert not alive(children), f"outlived its campaign: {alive(children)}"
