"""Multiple shooting over control periods with the env's own period map (`model.period_function`).

Decision variables, one block per control period n = 0..N-1:
    state s_n (4), bearing position x_n [m], torque tau_n [Nm], bearing move dx_n [m],
    and the positive and negative parts (p, m >= 0) of every signed energy term of the period,
then the final state s_N and x_N. Each absolute value |term| is p + m with term = p - m; at a
minimum of sum(p + m) one of the two is zero, so the objective is the env's total energy
exactly (no smoothing). The split parts are scaled by TERM_SCALE_J for the solver.

Tracking enters as bounds on the link angle at the period ends (exact: equal to q_d; max: within
+-tol) or as one constraint on the sum of squared errors (rms). The plant is a parameter, so one
compiled problem serves every scenario; what changes between solves is bounds and parameters.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from .compiled import compiled
from .compiled import enabled as compiled_enabled
from .model import N_MODEL, TERMS_PER_SUBSTEP, pattern_move_bounds, period_function

TERM_SCALE_J = 1e-4
# The objective is TERM_SCALE_J per unit of a split part. Unscaled, IPOPT's barrier (mu ~ 1e-2 early on)
# outweighs that gradient and inflates every pair p = m ~ mu / TERM_SCALE_J: on a 10 s episode problem
# the first stage climbed from 3 to 200 J and took 431 iterations back down. Scaling the objective by
# 1 / TERM_SCALE_J (one unit per part) took 91, the whole solve 181 s instead of 468 s, and it ended
# 6 % lower (2 Hz sine, RMS <= 0.174 deg, seed 0: 1.780 J against 1.901 J; docs/optimal.md).
IPOPT_OPTIONS = {"tol": 1e-9, "acceptable_tol": 1e-7, "max_iter": 600, "mu_strategy": "adaptive",
                 "obj_scaling_factor": 1.0 / TERM_SCALE_J, "print_level": 0, "sb": "yes"}


@dataclass(frozen=True)
class Layout:
    """Where each quantity sits in the decision vector."""

    n_periods: int
    n_terms: int

    @property
    def block(self) -> int:
        return 7 + 2 * self.n_terms

    @property
    def size(self) -> int:
        return self.n_periods * self.block + 5

    def parts(self, n: int) -> tuple:
        start = n * self.block + 7
        return slice(start, start + self.n_terms), slice(start + self.n_terms, start + 2 * self.n_terms)


class PeriodNLP:
    """The trajectory-optimization problem for n_periods control periods (one IPOPT solver, built once)."""

    def __init__(self, n_periods: int, n_sub: int, dt_sub_s: float, rms_constraint: bool,
                 compile_c: bool = False) -> None:
        self.n_periods = n_periods
        self.n_sub = n_sub
        self.dt_sub_s = dt_sub_s
        self.rms_constraint = rms_constraint
        n_terms = TERMS_PER_SUBSTEP * n_sub
        self.layout = lay = Layout(n_periods, n_terms)
        self.period = _period_map(n_sub, dt_sub_s, compile_c)
        w = ca.MX.sym("w", lay.size)
        # model constants, the uniform-bearing flag, the RMS bound [rad], q_d at the period ends 1..N,
        # the bearing pattern
        p = ca.MX.sym("p", N_MODEL + 2 + n_periods + n_sub * n_periods)
        model = p[:N_MODEL]
        uniform = p[N_MODEL]
        rms_bound = p[N_MODEL + 1]
        q_d = p[N_MODEL + 2:N_MODEL + 2 + n_periods]
        pattern = ca.reshape(p[N_MODEL + 2 + n_periods:], n_sub, n_periods)
        body = ca.reshape(w[:n_periods * lay.block], lay.block, n_periods)
        last = w[n_periods * lay.block:]
        states = body[0:4, :]
        xs = body[4, :]
        taus = body[5, :]
        dxs = body[6, :]
        pos = body[7:7 + n_terms, :]
        neg = body[7 + n_terms:, :]
        nxt_states = ca.horzcat(states[:, 1:], last[0:4])
        nxt_x = ca.horzcat(xs[:, 1:], last[4])
        mapped = self.period.map(n_periods, "serial")
        s_new, x_new, terms = mapped(states, xs, taus, dxs, ca.repmat(model, 1, n_periods), pattern,
                                     ca.repmat(uniform, 1, n_periods))
        g = [ca.vec(s_new - nxt_states), ca.vec(x_new - nxt_x), ca.vec(terms / TERM_SCALE_J - (pos - neg))]
        if rms_constraint:
            link = ca.horzcat(states[0, 1:], last[0])
            # (RMS / bound)^2 <= 1: of order one whatever the bound (IPOPT's feasibility tolerance is absolute)
            g.append(ca.sumsqr(link.T - q_d) / (n_periods * rms_bound ** 2))
        self._n_eq = sum(int(gi.numel()) for gi in g[:3])
        objective = TERM_SCALE_J * (ca.sum1(ca.sum2(pos)) + ca.sum1(ca.sum2(neg)))
        nlp = {"x": w, "p": p, "f": objective, "g": ca.vertcat(*g)}
        # interpreted: expanded to scalar expressions, the constraint Jacobian evaluates 2x faster (measured);
        # compiled: the map of the compiled period function (expanding would inline it again)
        opts = {"print_time": False, "expand": not compile_c}
        options: dict[str, Any] = {"ipopt": dict(IPOPT_OPTIONS), **opts}
        self.solver = ca.nlpsol("vts_optimal", "ipopt", nlp, options)  # type: ignore[arg-type]  # casadi stubs
        self._terms = ca.Function("terms", [w, p], [terms])

    def bounds(self, *, q_d: np.ndarray, tau_max: float, x_range: tuple[float, float], dx_max: float,
               tracking: str, tolerance_rad: float, s0: np.ndarray | None = None, x0: float | None = None,
               max_link_angle: float = 1.0, max_velocity: float = 50.0) -> tuple[np.ndarray, ...]:
        """(lbx, ubx, lbg, ubg) for one solve. q_d: (N,) link reference at the period ends 1..N."""
        lay = self.layout
        lbx = np.full(lay.size, -np.inf)
        ubx = np.full(lay.size, np.inf)
        blocks = np.arange(lay.n_periods + 1) * lay.block
        for off, lim in ((0, max_link_angle), (1, max_velocity), (3, max_velocity)):
            lbx[blocks + off], ubx[blocks + off] = -lim, lim
        lbx[blocks + 4], ubx[blocks + 4] = x_range
        body = blocks[:-1]
        lbx[body + 5], ubx[body + 5] = -tau_max, tau_max
        lbx[body + 6], ubx[body + 6] = -dx_max, dx_max
        for n in range(lay.n_periods):
            pos, neg = lay.parts(n)
            lbx[pos], ubx[pos] = 0.0, np.inf
            lbx[neg], ubx[neg] = 0.0, np.inf
        ends = blocks[1:]  # link angle at the period ends
        if tracking == "exact":
            lbx[ends], ubx[ends] = q_d, q_d
        elif tracking == "max":
            lbx[ends] = np.maximum(q_d - tolerance_rad, -max_link_angle)
            ubx[ends] = np.minimum(q_d + tolerance_rad, max_link_angle)
        if s0 is not None:
            lbx[0:4], ubx[0:4] = s0, s0
            lbx[4], ubx[4] = x0, x0
        lbg = np.zeros(self._n_eq + (1 if self.rms_constraint else 0))
        ubg = lbg.copy()
        if self.rms_constraint:
            lbg[-1] = 0.0
            ubg[-1] = 1.0
        return lbx, ubx, lbg, ubg

    def pack(self, states: np.ndarray, xs: np.ndarray, taus: np.ndarray, dxs: np.ndarray, model: np.ndarray,
             pattern: np.ndarray | None = None, uniform: bool = True) -> np.ndarray:
        """A decision vector from a trajectory: states (N+1, 4), xs (N+1,), taus (N,), dxs (N,), with the
        split energy parts of that trajectory under the given bearing model."""
        lay = self.layout
        w = np.zeros(lay.size)
        body = np.zeros((lay.block, lay.n_periods))
        body[0:4] = np.asarray(states[:-1]).T
        body[4] = xs[:-1]
        body[5] = taus
        body[6] = dxs
        w[:lay.n_periods * lay.block] = body.T.reshape(-1)
        w[lay.n_periods * lay.block:] = np.concatenate([states[-1], [xs[-1]]])
        terms = self.signed_terms(w, model, pattern, uniform)
        body[7:7 + lay.n_terms] = np.maximum(terms, 0.0) / TERM_SCALE_J
        body[7 + lay.n_terms:] = np.maximum(-terms, 0.0) / TERM_SCALE_J
        w[:lay.n_periods * lay.block] = body.T.reshape(-1)
        return w

    def unpack(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(states (N+1, 4), xs (N+1,), taus (N,), dxs (N,)) from a decision vector."""
        lay = self.layout
        body = np.asarray(w[:lay.n_periods * lay.block]).reshape(lay.n_periods, lay.block).T
        last = np.asarray(w[lay.n_periods * lay.block:])
        states = np.vstack([body[0:4].T, last[0:4]])
        xs = np.concatenate([body[4], [last[4]]])
        return states, xs, body[5].copy(), body[6].copy()

    def parameters(self, model: np.ndarray, q_d: np.ndarray | None, pattern: np.ndarray | None, uniform: bool,
                   rms_bound_rad: float = 1.0) -> np.ndarray:
        pattern = np.zeros((self.n_sub, self.n_periods)) if pattern is None else np.asarray(pattern, dtype=float)
        q_d = np.zeros(self.n_periods) if q_d is None else q_d
        return np.concatenate([model, [1.0 if uniform else 0.0, rms_bound_rad], q_d, pattern.T.reshape(-1)])

    def signed_terms(self, w: np.ndarray, model: np.ndarray, pattern: np.ndarray | None = None,
                     uniform: bool = False) -> np.ndarray:
        """(n_terms, N) signed energy terms [J] of a decision vector."""
        return np.array(self._terms(w, self.parameters(model, None, pattern, uniform)))

    def solve(self, w0: np.ndarray, model: np.ndarray, q_d: np.ndarray, bounds: tuple[np.ndarray, ...],
              pattern: np.ndarray | None = None, uniform: bool = False,
              rms_bound_rad: float = 1.0) -> tuple[np.ndarray, float, dict[str, Any]]:
        """One IPOPT solve from w0, with the bearing moving by `pattern` or uniformly. Returns (w, f, stats)."""
        lbx, ubx, lbg, ubg = bounds
        w0 = np.clip(w0, lbx, ubx)
        res = self.solver(x0=w0, p=self.parameters(model, q_d, pattern, uniform, rms_bound_rad), lbx=lbx,
                          ubx=ubx, lbg=lbg, ubg=ubg)
        return np.array(res["x"]).ravel(), float(res["f"]), self.solver.stats()

    def dx_indices(self) -> np.ndarray:
        return np.arange(self.n_periods) * self.layout.block + 6

    def with_pattern(self, bounds: tuple[np.ndarray, ...], pattern: np.ndarray, reach: float,
                     dx_max: float) -> tuple[np.ndarray, ...]:
        """Bounds that keep every move inside its pattern: m full substeps, then the remainder,
        m reach <= |dx| <= (m + 1) reach (and the period's largest move)."""
        lbx, ubx, lbg, ubg = (b.copy() for b in bounds)
        idx = self.dx_indices()
        lbx[idx], ubx[idx] = pattern_move_bounds(pattern, reach, dx_max, bounds[0][idx], bounds[1][idx])
        return lbx, ubx, lbg, ubg


_CACHE: dict = {}


@functools.lru_cache(maxsize=None)
def _period_map(n_sub: int, dt_sub_s: float, compile_c: bool) -> ca.Function:
    """One period function per process and shape: its compiled derivatives are shared by every problem."""
    period = period_function(n_sub, dt_sub_s)
    return compiled(period) if compile_c else period


def period_nlp(n_periods: int, n_sub: int, dt_sub_s: float, rms_constraint: bool,
               compile_c: bool | None = None) -> PeriodNLP:
    """The problem, built once per process for each shape; `compile_c` None: `compiled.enabled()`."""
    compile_c = compiled_enabled() if compile_c is None else compile_c
    key = (n_periods, n_sub, round(dt_sub_s, 15), rms_constraint, compile_c)
    if key not in _CACHE:
        _CACHE[key] = PeriodNLP(n_periods, n_sub, dt_sub_s, rms_constraint, compile_c)
    return _CACHE[key]


def max_bearing_move_m(n_sub: int, dt_sub_s: float, v_max: float) -> float:
    """The largest bearing move of one control period [m]."""
    return n_sub * v_max * dt_sub_s
