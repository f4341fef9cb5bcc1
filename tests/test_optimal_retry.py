"""`vts-rl optimal --retry-unconverged` (`vts_rl.optimal.retry`): a cached solution that did not converge is
solved again under the same key; the new one is kept where it converged, the old one stays otherwise."""

from __future__ import annotations

import functools

from vts_rl.optimal import batch, cache, retry, stage_ipm, waves
from vts_rl.optimal.solver import solve
from vts_rl.optimal.starts import solution_start

SINE = {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}


def short_problem() -> dict:
    return batch.problem(SINE, "nominal", 0, {"rms_deg": 0.5}, episode_steps=30, starts=["oracle"])


def unconverged_solution(monkeypatch, prob: dict, start_solutions: dict | None = None):
    # tol out of reach and no acceptable level: every interior point ends at its iteration limit
    monkeypatch.setattr(stage_ipm, "solve", functools.partial(stage_ipm.solve, tol=1e-14, max_iter=30,
                                                              acceptable_tol=0.0))
    sol = solve(**prob, start_solutions=start_solutions or {})
    monkeypatch.undo()
    assert not sol.converged
    return sol


def test_an_unconverged_solution_is_replaced_where_the_new_solve_converges(tmp_path, monkeypatch):
    prob = short_problem()
    key = cache.problem_key(prob)
    old = unconverged_solution(monkeypatch, prob)
    cache.save(tmp_path, key, old)
    ((found, cached),) = retry.unconverged([prob, prob], tmp_path).values()  # once per key
    assert found == prob and cached.solver_status == old.solver_status
    (result,) = list(retry.retry([prob], tmp_path))
    _, was, new, kept = result
    assert kept and new.converged and was.solver_status == old.solver_status
    assert cache.lookup(key, [tmp_path]).converged
    assert "kept" in retry.retry_line(prob, was, new, kept)
    assert list(retry.retry([prob], tmp_path)) == []  # nothing left to retry


def test_an_unconverged_retry_leaves_the_old_solution(tmp_path, monkeypatch):
    prob = short_problem()
    key = cache.problem_key(prob)
    old = unconverged_solution(monkeypatch, prob)
    cache.save(tmp_path, key, old)
    before = cache.npz_path(tmp_path, key).read_bytes()
    monkeypatch.setattr(stage_ipm, "solve", functools.partial(stage_ipm.solve, tol=1e-14, max_iter=20,
                                                              acceptable_tol=0.0))
    (result,) = list(retry.retry([prob], tmp_path))
    assert not result[3] and not result[2].converged
    assert cache.npz_path(tmp_path, key).read_bytes() == before
    assert "the old one stays" in retry.retry_line(*result)


def test_a_chained_problem_is_retried_from_its_neighbours_new_solution(tmp_path, monkeypatch):
    """A front point that starts from another retried point is solved after it, from the solution that
    stays for it (here the new, converged one), as a fresh solve of the chain would be; not from the
    neighbour's old solution read before any solve."""
    first = short_problem()
    first_key = cache.problem_key(first)
    chained = batch.problem(SINE, "nominal", 0, {"rms_deg": 0.6}, episode_steps=30,
                            starts=[solution_start(first_key)])
    old_first = unconverged_solution(monkeypatch, first)
    cache.save(tmp_path, first_key, old_first)
    cache.save(tmp_path, cache.problem_key(chained), unconverged_solution(monkeypatch, chained, {first_key: old_first}))
    seen = []

    def recording_solve(**kw):
        seen.append({k: sol.total_energy_j for k, sol in kw["start_solutions"].items()})
        return solve(**kw)

    monkeypatch.setattr(waves, "solve", recording_solve)
    # the dependent first: the order of the list is not the order of the solves
    results = {cache.problem_key(p): (new, kept) for p, _, new, kept in retry.retry([chained, first], tmp_path)}
    new_first, kept_first = results[first_key]
    assert kept_first and results[cache.problem_key(chained)][1]
    assert seen == [{}, {first_key: new_first.total_energy_j}]
    assert new_first.total_energy_j != old_first.total_energy_j  # else the test could not tell them apart
