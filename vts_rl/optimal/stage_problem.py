"""The episode problem in stage layout, for `stage_ipm`: per control period k the state
X_k = (q_o, dq_o, q_i, dq_i [rad, rad/s], bearing position x [m], e) and the inputs
U_k = (tau [Nm], dx [m]).

X_{k+1} = F(X_k, U_k) is the env's period map (`model.period_function`, operation for operation) and e
accumulates the squared tracking error, e_{k+1} = e_k + (q_o,k+1 - q_d,k+1)^2 / (N b^2), so that the
RMS bound b is the state bound e_N <= 1: one entry per period instead of the dense constraint row of
`transcription.PeriodNLP` (the solver-speed study measured the same optimum, within 5e-5, and a 4-5x
cheaper Jacobian). The 60 signed energy terms of a period are returned as they are; the solver
takes their absolute values exactly.

Variables are scaled to order one (`Z_SCALE`) and the terms to units of TERM_SCALE_J, as for IPOPT.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from .model import N_MODEL, TERMS_PER_SUBSTEP, period_function
from .transcription import TERM_SCALE_J

NX, NU = 6, 2
NZ = NX + NU
# q_o [rad], dq_o [rad/s], q_i [rad], dq_i [rad/s], x [m], e [1]; tau [Nm], dx [m]
X_SCALE = np.array([0.1, 1.0, 0.1, 1.0, 0.01, 1.0])
U_SCALE = np.array([10.0, 1e-3])
Z_SCALE = np.concatenate([X_SCALE, U_SCALE])


def stage_expressions(n_sub: int, dt_sub_s: float) -> tuple[list, list, list]:
    """(inputs, values' outputs, derivatives' outputs) of one stage as SX expressions, as AD writes them
    (`stage_functions` merges their common subexpressions)."""
    period = period_function(n_sub, dt_sub_s)
    n_terms = TERMS_PER_SUBSTEP * n_sub
    z = ca.SX.sym("z", NZ)
    model = ca.SX.sym("model", N_MODEL)
    pattern = ca.SX.sym("pattern", n_sub)
    uniform = ca.SX.sym("uniform")
    q_d = ca.SX.sym("q_d")
    inv_nb2 = ca.SX.sym("inv_nb2")
    lam = ca.SX.sym("lam", NX)
    y = ca.SX.sym("y", n_terms)
    zu = z * ca.DM(Z_SCALE)
    state_next, x_next, terms = period(zu[0:4], zu[4], zu[6], zu[7], model, pattern, uniform)
    e_next = zu[5] + (state_next[0] - q_d) ** 2 * inv_nb2
    f = ca.vertcat(state_next, x_next, e_next) / ca.DM(X_SCALE)
    t = terms / TERM_SCALE_J
    lagrangian = ca.dot(lam, f) + ca.dot(y, t)
    hess = ca.hessian(lagrangian, z)[0]
    inputs = [z, model, pattern, uniform, q_d, inv_nb2, lam, y]
    return inputs, [f, t], [f, t, ca.jacobian(f, z), ca.jacobian(t, z), hess]


@functools.lru_cache(maxsize=None)
def stage_functions(n_sub: int, dt_sub_s: float) -> tuple[ca.Function, ca.Function]:
    """(values, derivatives) of one stage in scaled variables.

    values(z[8], model, pattern, uniform, q_d_next, inv_nb2) -> (F~[6], T~[n_terms])
    derivatives(..., lam[6], y[n_terms]) -> (F~, T~, dF~/dz [6x8], dT~/dz [n_terms x 8],
                                             Hessian of lam'F~ + y'T~ [8x8])
    """
    inputs, value_outputs, derivative_outputs = stage_expressions(n_sub, dt_sub_s)
    # ca.cse merges the repeated subexpressions that AD writes (38,112 -> 24,613 instructions for the
    # derivatives at n_sub = 10; compiled, 1.4x faster: benchmarks/bench_stage_kernels.py). The same
    # operations on the same operands, so the same values to the bit (tests/test_stage_ipm.py).
    values = ca.Function("stage_values", inputs[:6], ca.cse(value_outputs))
    derivs = ca.Function("stage_derivatives", inputs, ca.cse(derivative_outputs))
    return values, derivs


@functools.lru_cache(maxsize=None)
def mapped(n_sub: int, dt_sub_s: float, n: int) -> tuple[ca.Function, ca.Function]:
    """The stage functions mapped over n periods (built once per process and shape)."""
    values, derivs = stage_functions(n_sub, dt_sub_s)
    return values.map(n, "serial"), derivs.map(n, "serial")


@dataclass
class StageProblem:
    """One solve's data in stage layout (N periods), physical units."""

    model: np.ndarray  # (N_MODEL,)
    q_d: np.ndarray  # (N,) link reference at the period ends 1..N [rad]
    lo: np.ndarray  # (N+1, NZ) bounds, physical units; stage N: the leading NX entries
    hi: np.ndarray
    fixed0: np.ndarray  # (NX,) entries of X_0 held at their value (e_0 = 0 always is)
    rms_bound_rad: float | None  # [rad]; None: no RMS bound (e_N unbounded)
    n_sub: int
    dt_sub_s: float
    pattern: np.ndarray  # (n_sub, N)
    uniform: bool

    @property
    def n(self) -> int:
        return len(self.q_d)


def inv_nb2(prob: StageProblem) -> float:
    """The accumulator's weight 1 / (N b^2) [rad^-2] (0 without an RMS bound)."""
    return 0.0 if prob.rms_bound_rad is None else 1.0 / (prob.n * prob.rms_bound_rad ** 2)


def stage_inputs(prob: StageProblem, zs: np.ndarray) -> list:
    """The mapped functions' inputs for the scaled stages zs (N+1, NZ), without the multipliers."""
    n = prob.n
    return [zs[:-1].T, np.repeat(prob.model[:, None], n, axis=1), prob.pattern,
            np.full((1, n), 1.0 if prob.uniform else 0.0), prob.q_d[None, :], np.full((1, n), inv_nb2(prob))]


def evaluate(prob: StageProblem, zs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(F~ (N, NX), T~ (N, n_terms)) at scaled stages zs (N+1, NZ)."""
    values, _ = mapped(prob.n_sub, prob.dt_sub_s, prob.n)
    f, t = values(*stage_inputs(prob, zs))
    return np.array(f).T, np.array(t).T


def blocks(dm: Any, n: int, rows: int, cols: int) -> np.ndarray:
    """(n, rows, cols) from a mapped function's (rows, n * cols) output."""
    return np.array(dm).reshape(rows, n, cols).transpose(1, 0, 2)
