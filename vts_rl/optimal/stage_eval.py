"""Values and derivatives of a `stage_problem.StageProblem` at a trajectory: compiled C where it can be
built (`stage_compiled`), else CasADi's interpreter; the same numbers either way."""

from __future__ import annotations

import numpy as np

from .stage_compiled import compiled_stages
from .stage_problem import NX, NZ, StageProblem, blocks, evaluate, inv_nb2, mapped, stage_inputs


def values(prob: StageProblem, zs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(F~ (N, NX), T~ (N, n_terms)) at the scaled stages zs (N+1, NZ)."""
    fast = compiled_stages(prob.n_sub, prob.dt_sub_s, prob.n)
    if fast is not None:
        return fast.values(zs, prob.model, prob.pattern, float(prob.uniform), prob.q_d, inv_nb2(prob))
    return evaluate(prob, zs)


def derivatives(prob: StageProblem, zs: np.ndarray, lam: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
    """(F~, T~, dF~/dz (N, NX, NZ), dT~/dz (N, nt, NZ), Hessian of lam'F~ + y'T~ (N, NZ, NZ)) at zs, with
    the costates lam (N, NX) of the dynamics ending at stages 1..N and the term duals y (N, nt)."""
    n = prob.n
    fast = compiled_stages(prob.n_sub, prob.dt_sub_s, n)
    if fast is not None:
        return fast.derivatives(zs, prob.model, prob.pattern, float(prob.uniform), prob.q_d, inv_nb2(prob), lam, y)
    out = mapped(prob.n_sub, prob.dt_sub_s, n)[1](*stage_inputs(prob, zs), lam.T, y.T)
    f, t = np.array(out[0]).T, np.array(out[1]).T
    nt = t.shape[1]
    return f, t, blocks(out[2], n, NX, NZ), blocks(out[3], n, nt, NZ), blocks(out[4], n, NZ, NZ)
