"""`vts-rl optimal --retry-unconverged` (`vts_rl.optimal.retry`): a cached solution that did not converge is
solved again under the same key; the new one is kept where it converged, the old one stays otherwise."""

from __future__ import annotations

import functools

from vts_rl.optimal import batch, cache, retry, stage_ipm
from vts_rl.optimal.solver import solve

SINE = {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}


def short_problem() -> dict:
    return batch.problem(SINE, "nominal", 0, {"rms_deg": 0.5}, episode_steps=30, starts=["oracle"])


def unconverged_solution(monkeypatch, prob: dict):
    # tol out of reach and no acceptable level: every interior point ends at its iteration limit
    monkeypatch.setattr(stage_ipm, "solve", functools.partial(stage_ipm.solve, tol=1e-14, max_iter=30,
                                                              acceptable_tol=0.0))
    sol = solve(**prob)
    monkeypatch.undo()
    assert not sol.converged
    return sol


def test_an_unconverged_solution_is_replaced_where_the_new_solve_converges(tmp_path, monkeypatch):
    prob = short_problem()
    key = cache.problem_key(prob)
    old = unconverged_solution(monkeypatch, prob)
    cache.save(tmp_path, key, old)
    assert [p for p, _, _ in retry.unconverged([prob, prob], tmp_path)] == [prob]  # once per key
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
