"""The structured interior point (`vts_rl.optimal.stage_ipm`), the default solver of `optimal.solve` for
RMS and max tracking: the same problem as IPOPT's, so the same answers, checked against IPOPT on a
short horizon and against a shipped IPOPT solution of a 10 s episode; compiled and interpreted stage
functions agree."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from vts_rl import optimal
from vts_rl.optimal import cache, stage_compiled, stage_eval
from vts_rl.optimal.stage_problem import NX, NZ, StageProblem

SINE = {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}
# the solver-speed study's case: 2 Hz sine, nominal, seed 0, RMS <= the antiresonance law's error
SHIPPED_KEY = "19dbfcd4ec35315e"


@pytest.mark.skipif(shutil.which("gcc") is None, reason="compiling needs gcc")
def test_compiled_stage_functions_equal_the_interpreters(monkeypatch):
    rng = np.random.default_rng(0)
    n, n_sub = 7, 10
    model = np.array([0.08, 0.01, 1.5, 0.5, 0.05, 0.01, 0.6, 0.01, 0.05, 0.1, 0.01])
    prob = StageProblem(model=model, q_d=0.1 * rng.standard_normal(n), lo=np.zeros((n + 1, NZ)),
                        hi=np.zeros((n + 1, NZ)), fixed0=np.ones(NX, bool), rms_bound_rad=0.01, n_sub=n_sub,
                        dt_sub_s=0.001, pattern=rng.choice([-1.0, 0.0, 1.0], size=(n_sub, n)), uniform=False)
    zs = rng.standard_normal((n + 1, NZ))
    zs[:, 4] = 5.0  # x = 50 mm
    lam, y = rng.standard_normal((n, NX)), rng.uniform(-1, 1, (n, 6 * n_sub))
    fast = [*stage_eval.values(prob, zs), *stage_eval.derivatives(prob, zs, lam, y)]
    assert stage_compiled.compiled_stages(n_sub, 0.001, n) is not None
    monkeypatch.setenv(stage_compiled.SWITCH_ENV, "0")
    stage_compiled.compiled_stages.cache_clear()
    slow = [*stage_eval.values(prob, zs), *stage_eval.derivatives(prob, zs, lam, y)]
    stage_compiled.compiled_stages.cache_clear()
    for a, b in zip(fast, slow):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


def test_merged_subexpressions_give_the_same_values_to_the_bit():
    import casadi as ca

    from vts_rl.optimal.stage_problem import stage_expressions, stage_functions

    n_sub = 10
    inputs, _, outputs = stage_expressions(n_sub, 0.001)
    plain = ca.Function("plain", inputs, outputs)
    _, merged = stage_functions(n_sub, 0.001)
    assert merged.n_instructions() < 0.8 * plain.n_instructions()
    rng = np.random.default_rng(1)
    model = [0.08, 0.01, 1.5, 0.5, 0.05, 0.01, 0.6, 0.01, 0.05, 0.1, 0.01]
    for _ in range(3):
        args = [rng.standard_normal(NZ), model, rng.choice([-1.0, 0.0, 1.0], size=n_sub), 0.0,
                0.1 * rng.standard_normal(), 30.0, rng.standard_normal(NX), rng.uniform(-1, 1, 6 * n_sub)]
        for a, b in zip(plain(*args), merged(*args)):
            assert np.array_equal(np.array(a), np.array(b))


def test_same_answer_as_ipopt_on_a_short_horizon():
    kwargs = dict(duration_s=0.5, tracking={"rms_deg": 0.3}, initial_state="episode", seed=0, starts=["oracle"])
    new = optimal.solve(SINE, **kwargs, method="stage_ipm")
    old = optimal.solve(SINE, **kwargs, method="ipopt")
    assert new.converged and old.converged
    assert new.attempts[0]["solver"] == "stage_ipm" and old.attempts[0]["solver"] == "ipopt"
    assert new.total_energy_j == pytest.approx(old.total_energy_j, rel=1e-3)
    assert new.rms_error_deg <= 0.3 * (1 + 1e-6)
    # the fixed start is returned as the episode's, to the bit (a "solution:KEY" start is checked against it)
    assert np.array_equal(new.state[0], old.state[0]) and new.bearing_position_m[0] == old.bearing_position_m[0]
    _, metrics = optimal.replay(new)
    assert metrics["total_energy_j"] == pytest.approx(new.total_energy_j, rel=1e-9)
    assert not metrics["terminated"]


def test_a_fresh_solve_matches_a_shipped_ipopt_solution():
    (path,) = [p for p in cache.SHIPPED.glob("*/*.npz") if p.stem.startswith(SHIPPED_KEY)]
    shipped = cache.load(path)
    problem = dict(shipped.problem)
    problem["starts"] = [a["start"] for a in shipped.attempts]
    fresh = optimal.solve(**problem, method="stage_ipm")
    assert fresh.converged and shipped.converged
    # within 1e-3 of IPOPT's answer, or lower (a better local optimum)
    assert fresh.total_energy_j <= shipped.total_energy_j * (1 + 1e-3)
    assert fresh.rms_error_deg <= shipped.problem["tracking"]["rms_deg"] * (1 + 1e-6)
    _, metrics = optimal.replay(fresh)
    assert metrics["total_energy_j"] == pytest.approx(fresh.total_energy_j, rel=1e-9)


def test_exact_tracking_needs_ipopt():
    with pytest.raises(ValueError, match="stage_ipm"):
        optimal.solve(SINE, duration_s=0.1, tracking="exact", method="stage_ipm")
    with pytest.raises(ValueError, match="method"):
        optimal.solve(SINE, duration_s=0.1, tracking={"rms_deg": 1.0}, method="fast")


def test_a_step_that_cannot_be_computed_ends_that_stage_not_the_solve(monkeypatch):
    from vts_rl.optimal import stage_ipm, stage_kernels

    real_factor, real_solve = stage_kernels.factor, stage_ipm.solve
    calls = {"n": 0}
    statuses: list = []

    def factor(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:  # inside the first start's smooth stage
            raise np.linalg.LinAlgError("Array must not contain infs or NaNs.")
        return real_factor(*args, **kwargs)

    def solve(*args, **kwargs):
        res = real_solve(*args, **kwargs)
        statuses.append(res.status)
        return res

    monkeypatch.setattr(stage_kernels, "factor", factor)
    monkeypatch.setattr(stage_ipm, "solve", solve)
    sol = optimal.solve(SINE, duration_s=0.3, tracking={"rms_deg": 0.5}, initial_state="episode", seed=0,
                        starts=["oracle", "mid_range"])
    # the smooth stage stopped at its last iterate; its pattern rounds and the next start went on
    assert statuses[0] == stage_ipm.STEP_FAILED == "Error_In_Step_Computation"
    assert [a["start"] for a in sol.attempts] == ["oracle", "mid_range"] and sol.converged


def _stage_ipm_with(monkeypatch, **options):
    """optimal.solve's interior points run with `options` (tol, max_iter, acceptable_tol); returns the
    stage results as they come."""
    from vts_rl.optimal import stage_ipm

    real, results = stage_ipm.solve, []

    def solve(*args, **kwargs):
        results.append(real(*args, **{**kwargs, **options}))
        return results[-1]

    monkeypatch.setattr(stage_ipm, "solve", solve)
    return results


SHORT = dict(duration_s=0.3, tracking={"rms_deg": 0.5}, initial_state="episode", seed=0, starts=["oracle"])


def test_a_run_that_misses_tol_returns_its_best_acceptable_iterate_as_acceptable(monkeypatch):
    from vts_rl.optimal import stage_ipm

    reference = optimal.solve(SINE, **SHORT)
    # tol 1e-14 is out of reach: every interior point runs to its iteration limit
    results = _stage_ipm_with(monkeypatch, tol=1e-14, max_iter=120)
    sol = optimal.solve(SINE, **SHORT)
    assert results and all(r.status == stage_ipm.ACCEPTABLE == "Solved_To_Acceptable_Level" for r in results)
    assert all(r.iterations == 120 for r in results)
    assert sol.converged and sol.solver_status == stage_ipm.ACCEPTABLE
    assert sol.total_energy_j == pytest.approx(reference.total_energy_j, rel=1e-5)
    _, metrics = optimal.replay(sol)
    assert metrics["total_energy_j"] == pytest.approx(sol.total_energy_j, rel=1e-9)
    # without an acceptable level the same runs are what they are: not converged
    monkeypatch.undo()
    results = _stage_ipm_with(monkeypatch, tol=1e-14, max_iter=120, acceptable_tol=0.0)
    sol = optimal.solve(SINE, **SHORT)
    assert all(r.status == "Maximum_Iterations_Exceeded" and not r.converged for r in results)
    assert not sol.converged


def test_line_searches_that_accept_nothing_end_the_run_at_a_feasible_iterate(monkeypatch):
    from vts_rl.optimal import stage_ipm

    real_search = stage_ipm._line_search

    def search(prob, bounds, pt, step, lin, mu, alpha_max):
        feasible = max(np.abs(lin.r_row).max(), np.abs(lin.r_dyn).max()) <= 1e3 * 1e-8
        # once the iterate is feasible nothing is accepted (the stall seen on the 3.245 Hz sine at 1 deg)
        return (1e-12, False) if feasible else real_search(prob, bounds, pt, step, lin, mu, alpha_max)

    monkeypatch.setattr(stage_ipm, "_line_search", search)
    results = _stage_ipm_with(monkeypatch, acceptable_tol=0.0)
    optimal.solve(SINE, **SHORT)
    first = results[0]
    assert first.status == stage_ipm.LINE_SEARCH_FAILED and not first.converged
    accepted = [h["accepted"] for h in first.history]
    n = stage_ipm.LINE_SEARCH_FAILURES
    # accepted steps until the iterate is feasible, then LINE_SEARCH_FAILURES rejected ones and the stop
    assert accepted[-n:] == [False] * n and all(accepted[:-n]) and len(accepted) > n
    assert first.iterations == len(accepted) + 1
