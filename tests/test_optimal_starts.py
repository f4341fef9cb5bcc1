"""The starts of an optimal-control solve and the fronts' chains: each bound starts from its neighbour's
solution, the least energy at a bound or tighter is reported, IF_NOT_CONVERGED starts, barrier starts."""

import dataclasses

import numpy as np
import pytest

from vts_rl import optimal
from vts_rl.optimal import cache

SINE = {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}


def test_a_bound_reports_the_least_energy_found_at_it_or_any_tighter_bound_of_the_same_episode():
    """A trajectory meeting RMS <= 0.2 deg meets 0.5 deg: the looser bound never shows more energy. Only
    the same episode counts (another seed's cheaper solution does not), converged beats not, and a
    tie keeps the problem's own solution."""
    from types import SimpleNamespace

    from vts_rl.optimal.batch import least_energy_found, problem

    ref = {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}

    def case(bound, seed=0):
        return problem(ref, "nominal", seed, {"rms_deg": bound}, 1000)

    probs = [case(0.2), case(0.5), case(1.0), case(2.0), case(0.1, seed=1), case(0.05, seed=1), case(0.5, seed=1)]
    energy = [1.0, 1.5, 0.8, 0.8, 5.0, 0.1, 7.0]
    converged = [True, True, True, True, True, False, True]
    keys = [cache.problem_key(p) for p in probs]
    rms = [0.2, 0.5, 1.0, 2.0, 0.1, 0.05, 0.5]  # each at its bound
    sols = {k: SimpleNamespace(total_energy_j=e, converged=c, rms_error_deg=r)
            for k, e, c, r in zip(keys, energy, converged, rms)}
    chosen = least_energy_found(probs, sols)
    assert chosen[keys[0]] == keys[0]  # nothing tighter
    assert chosen[keys[1]] == keys[0]  # its own solve found a worse local optimum than the 0.2 deg one
    assert chosen[keys[2]] == keys[2] and chosen[keys[3]] == keys[3]  # 0.8 J at 1 deg; 2 deg ties: its own
    assert chosen[keys[4]] == keys[4]  # the tighter 0.1 J did not converge
    assert chosen[keys[6]] == keys[4]  # seed 1 takes seed 1's solutions, never seed 0's cheaper ones
    # a tighter stopped iterate that misses this bound is no answer here, however little it spends (a 0.01 deg
    # solve that ended at 0.22 deg, for the 0.05 deg bound)
    stopped, loose = case(0.01, seed=2), case(0.05, seed=2)
    sols[cache.problem_key(stopped)] = SimpleNamespace(total_energy_j=0.5, converged=False, rms_error_deg=0.22)
    sols[cache.problem_key(loose)] = SimpleNamespace(total_energy_j=3.0, converged=False, rms_error_deg=0.05)
    assert least_energy_found([stopped, loose], sols)[cache.problem_key(loose)] == cache.problem_key(loose)
    other_starts = problem(ref, "nominal", 0, {"rms_deg": 3.0}, 1000, starts=("mid_range",))
    sols[cache.problem_key(other_starts)] = SimpleNamespace(total_energy_j=2.0, converged=True, rms_error_deg=3.0)
    # the same episode solved from other starts is the same episode
    assert least_energy_found(probs + [other_starts], sols)[cache.problem_key(other_starts)] == keys[2]
    exact = problem(ref, "nominal", 0, "exact", 1000)
    assert least_energy_found([exact], {cache.problem_key(exact): sols[keys[0]]}) == {
        cache.problem_key(exact): cache.problem_key(exact)}


def test_a_looser_bound_starts_from_the_tighter_solution_once_it_is_solved(tmp_path, capsys):
    """solve_all solves a problem that starts from another's solution after that one (listed first or
    not, two workers), from its trajectory: feasible at the looser bound, so never more energy."""
    from vts_rl.optimal import batch
    from vts_rl.optimal.starts import solution_start

    tight = batch.problem(SINE, "nominal", 0, {"rms_deg": 0.2}, 50, starts=("oracle",))
    loose = batch.problem(SINE, "nominal", 0, {"rms_deg": 1.0}, 50,
                          starts=(solution_start(cache.problem_key(tight)),))
    solved = batch.solve_all([loose, tight], tmp_path, jobs=2, progress=True)
    a, b = solved[cache.problem_key(tight)], solved[cache.problem_key(loose)]
    assert a.converged and b.converged and b.start == loose["starts"][0]
    assert b.total_energy_j <= a.total_energy_j * (1 + 1e-6) and b.rms_error_deg <= 1.0 * (1 + 5e-5)
    log = capsys.readouterr().out
    assert log.index("RMS <= 0.2 deg") < log.index("RMS <= 1 deg") and "(starts: solution " in log
    _, metrics = optimal.replay(b)
    assert metrics["total_energy_j"] == pytest.approx(b.total_energy_j, rel=1e-4)  # issue: 1 %
    # a start from a solution of another episode (seed 1: another start state) is refused
    with pytest.raises(optimal.solver.UserError, match="another horizon or start state"):
        optimal.solve(**{**loose, "seed": 1}, start_solutions={cache.problem_key(tight): a})
    # ... but one whose start is the episode's to rounding is taken (solutions written before the fixed start
    # was returned to the bit carry the interior point's copy of it, one ulp off)
    off = dataclasses.replace(a, state=a.state.copy())
    off.state[0, 0] = np.nextafter(off.state[0, 0], np.inf)
    again = optimal.solve(**loose, start_solutions={cache.problem_key(tight): off})
    assert again.converged and np.array_equal(again.state[0], a.state[0])  # the episode's start, exactly
    with pytest.raises(ValueError, match="neither solved nor among the problems"):
        batch.solve_all([loose], tmp_path / "empty", jobs=1, progress=False)


def test_each_front_point_starts_from_its_neighbour_towards_the_episode_bound():
    from vts_rl.benchmark.suite import reference_label, validate_suite
    from vts_rl.optimal.batch import SUITE_STARTS, suite_problems
    from vts_rl.optimal.starts import IF_NOT_CONVERGED, solution_start

    refs = [SINE, {"kind": "sine", "frequency_hz": 3.5, "amplitude_deg": 10.0}]
    suite = validate_suite({"version": 1, "scenarios": ["nominal"], "seeds": [0], "episode_steps": 1000,
                            "references": refs, "baselines": ["antiresonance", "optimal"],
                            "optimal": {"front_rms_deg": [2.0, 0.5, 1.0]}})
    tol = {("nominal", reference_label(refs[0]), 0): 0.2, ("nominal", reference_label(refs[1]), 0): 0.98}
    probs = suite_problems(suite, tol)
    episodes = {reference_label(p["reference"]): p for purpose, p in probs if purpose == "episode"}
    fronts = {(reference_label(p["reference"]), p["tracking"]["rms_deg"]): p for purpose, p in probs
              if purpose == "front"}
    assert all(p["starts"] == list(SUITE_STARTS) for p in episodes.values())

    def from_(p):
        return [solution_start(cache.problem_key(p))]

    a, b = (reference_label(r) for r in refs)
    assert fronts[(a, 0.5)]["starts"] == from_(episodes[a])
    assert fronts[(a, 1.0)]["starts"] == from_(fronts[(a, 0.5)])
    assert fronts[(a, 2.0)]["starts"] == from_(fronts[(a, 1.0)])
    # tighter than the episode's own bound: from it, then from the rollouts if that does not converge
    assert fronts[(b, 0.5)]["starts"] == from_(episodes[b]) + [IF_NOT_CONVERGED, *SUITE_STARTS]
    assert fronts[(b, 1.0)]["starts"] == from_(episodes[b])
    assert fronts[(b, 2.0)]["starts"] == from_(fronts[(b, 1.0)])


@pytest.mark.parametrize("first_converges", [True, False])
def test_starts_after_if_not_converged_are_tried_only_where_none_before_converged(monkeypatch, first_converges):
    from vts_rl.optimal import stage_solve
    from vts_rl.optimal.starts import IF_NOT_CONVERGED

    real = stage_solve.solve_from
    tried: list = []

    def solve_from(*args, **kwargs):
        z, energy, status, iterations, rounds, pattern = real(*args, **kwargs)
        tried.append(status)
        if not tried[1:] and not first_converges:
            status = "Maximum_Iterations_Exceeded"  # as if the first start had stopped
        return z, energy, status, iterations, rounds, pattern

    monkeypatch.setattr(stage_solve, "solve_from", solve_from)
    sol = optimal.solve(SINE, duration_s=0.3, tracking={"rms_deg": 0.5}, initial_state="episode", seed=0,
                        starts=["oracle", IF_NOT_CONVERGED, "mid_range"])
    assert [a["start"] for a in sol.attempts] == (["oracle"] if first_converges else ["oracle", "mid_range"])
    assert sol.converged and sol.problem["starts"] == ["oracle", IF_NOT_CONVERGED, "mid_range"]
    if not first_converges:
        assert sol.start == "mid_range"  # converged beats a stopped start


def test_barrier_start_names_round_trip_and_name_bad_values():
    from vts_rl.optimal.batch import start_label
    from vts_rl.optimal.starts import solution_key, solution_start, split_barrier, with_barrier

    assert with_barrier("oracle", 100) == "oracle@mu=100" and split_barrier("oracle@mu=100") == ("oracle", 100.0)
    assert split_barrier("oracle") == ("oracle", None)
    assert with_barrier("oracle@mu=100", 10.0) == "oracle@mu=10"  # a new barrier replaces the old
    start = with_barrier(solution_start("0123456789abcdef"), 100)
    assert solution_key(start) == "0123456789abcdef" and start_label(start) == "solution 0123456789@mu=100"
    for bad in ("oracle@mu=x", "oracle@mu=-1", "oracle@mu=nan", "oracle@mu="):
        with pytest.raises(optimal.solver.UserError, match="barrier mu after '@mu=' must be a positive number"):
            split_barrier(bad)
    with pytest.raises(optimal.solver.UserError, match="barrier mu must be a positive number, got 0"):
        with_barrier("oracle", 0)


def test_a_barrier_start_begins_every_interior_point_at_its_mu(monkeypatch):
    from vts_rl.optimal import stage_ipm

    real = stage_ipm.solve
    used: list = []

    def solve(*args, **kwargs):
        used.append(kwargs["mu_init"])
        return real(*args, **kwargs)

    monkeypatch.setattr(stage_ipm, "solve", solve)
    sol = optimal.solve(SINE, duration_s=0.3, tracking={"rms_deg": 0.5}, initial_state="episode", seed=0,
                        starts=["oracle", "oracle@mu=100"])
    # the same rollout at another barrier is a start of its own, not a duplicate
    assert [a["start"] for a in sol.attempts] == ["oracle", "oracle@mu=100"] and sol.converged
    first = sum(1 for mu in used if mu == stage_ipm.MU_INIT)
    assert first >= 2 and used == [stage_ipm.MU_INIT] * first + [100.0] * (len(used) - first) and len(used) > first
    with pytest.raises(optimal.solver.UserError, match="a barrier mu applies to stage_ipm"):
        optimal.solve(SINE, duration_s=0.3, tracking={"rms_deg": 0.5}, initial_state="episode", seed=0,
                      starts=["oracle@mu=100"], method="ipopt")
