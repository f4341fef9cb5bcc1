"""Receding-horizon MPC behind the physical-unit `Controller` interface.

Every control period, for every copy: read the measured state and bearing position (what the
feedback-linearization baseline reads: `ControllerInputs`, sensor noise included), sample the
reference at the ends of the next N periods (the preview: N = horizon / period; nothing later),
solve `ocp.HorizonProblem` warm-started from the previous solution shifted by one period, and send
the first period's torque [Nm] and the bearing target x + dx as a stiffness command [Nm/rad] through
the nominal mechanism. It suffers the env's action delay like every method (it does not model it).

On a failed solve (IPOPT did not report success): if the returned iterate is finite it is applied
(counted as `not_converged`); otherwise the previous plan's next period is applied (counted as
`fallback`; with no previous plan, zero torque and no bearing move) and the next solve starts cold.

Per copy and step, `records` keeps the solve's wall time [s], IPOPT's iterations and the outcome,
which the benchmark reports (median and 99th percentile solve time, failures).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..baselines import Controller, ControllerPolicy, find_batch
from ..envs.batch import ControllerInputs
from ..mechanism import stiffness_from_length
from ..params import VTSParams
from .ocp import NS, NU, HorizonProblem, MPCSettings, hold_terms

CONVERGED, NOT_CONVERGED, FALLBACK = 0, 1, 2  # per-step outcome codes of `records`


class _Plan:
    """One copy's warm start and records."""

    def __init__(self) -> None:
        self.warm: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # last solution (w, lam_x, lam_g)
        self.last_time_s = -1.0
        self.command = (0.0, 0.0)  # torque [Nm], bearing target [m] of the last step
        self.solve_time_s: list[float] = []
        self.iterations: list[int] = []
        self.outcome: list[int] = []


class MPCController(Controller):
    """Nonlinear MPC over a preview of the reference, minimizing the benchmark's energy.

    :param params: the nominal `VTSParams` (model mismatch is not known to it)
    :param period_s: the control period [s]
    :param settings: horizon, prediction model, cost and solver limits (`MPCSettings`)
    :param plant_friction: whether the plant has drive friction (the model then includes Table I's)
    """

    def __init__(self, params: VTSParams, period_s: float, settings: MPCSettings | None = None,
                 plant_friction: bool = False) -> None:
        self.params = params
        self.period_s = float(period_s)
        self.settings = settings or MPCSettings()
        self.problem = HorizonProblem(self.settings, self.period_s, params, plant_friction)
        self._horizon_s = self.period_s * np.arange(1, self.problem.n + 1)  # the preview's instants after now [s]
        self._hold_times_s = self.settings.hold_times_s(self.period_s)  # the hold term's, after now [s]
        self._mech = params.mechanism_vector()
        self._plans: dict[int, _Plan] = {}
        self._torque = np.zeros(0)

    @classmethod
    def for_env(cls, env: Any, settings: MPCSettings | None = None) -> MPCController:
        """The controller of a vts_rl env (wrapped or not, or a vector env): its nominal parameters, control
        period and whether its plant has drive friction."""
        config = find_batch(env).config
        return cls(config.params, config.period_s, settings, plant_friction=config.friction)

    def plan(self, copy: int) -> _Plan:
        """The warm start and records of copy `copy`."""
        return self._plans.setdefault(copy, _Plan())

    def _solve(self, plan: _Plan, state: np.ndarray, q_d: np.ndarray, window: np.ndarray | None = None
               ) -> tuple[float, float]:
        prob = self.problem
        cold = plan.warm is None
        if plan.warm is None:
            w0, lx0, lg0 = prob.start(state), np.zeros(prob.n_w), np.zeros(prob.n_g)
        else:
            w0, lx0, lg0 = prob.shifted(*plan.warm)
        t0 = time.perf_counter()
        w, lam_x, lam_g, stats = prob.solve(state, q_d, w0, lx0, lg0, torque_prev_nm=plan.command[0], window=window)
        plan.solve_time_s.append(time.perf_counter() - t0)
        plan.iterations.append(int(stats.get("iter_count", 0)))
        if stats.get("success", False) or np.all(np.isfinite(w)):
            plan.outcome.append(CONVERGED if stats.get("success", False) else NOT_CONVERGED)
            plan.warm = (w, lam_x, lam_g)
            tau, dx = w[NS], w[NS + 1]
        else:
            plan.outcome.append(FALLBACK)
            tau, dx = (w0[NS], w0[NS + 1]) if not cold else (0.0, 0.0)
            plan.warm = None
        return float(tau), float(state[4] + dx)

    def stiffness_command(self, inputs: ControllerInputs) -> np.ndarray:
        n = len(inputs.time_s)
        torque, target = np.zeros(n), np.zeros(n)
        for i in range(n):
            plan = self.plan(i)
            t = float(inputs.time_s[i])
            if t == 0.0:  # a new episode: forget the previous one's plan
                self._plans[i] = plan = _Plan()
            if t != plan.last_time_s:  # a copy whose episode ended does not advance: keep its command
                state = np.r_[inputs.measured_state[i], inputs.bearing_position_m[i]]
                q_d = inputs.references[i].sample(t + self._horizon_s)[:, 0]
                window = None
                if self.settings.hold_term:  # q_d and its 1st-4th derivatives over the hold term's instants
                    window = hold_terms(inputs.references[i].sample(t + self._hold_times_s), self.params.I_rp,
                                        self.params.mgla)
                plan.command = self._solve(plan, state, q_d, window)
                plan.last_time_s = t
            torque[i], target[i] = plan.command
        self._torque = torque
        return stiffness_from_length(target, self._mech)

    def torque(self, inputs: ControllerInputs, stiffness_command_nm_per_rad: np.ndarray) -> np.ndarray:
        return self._torque.copy()

    def records(self) -> dict[int, dict[str, np.ndarray]]:
        """Per copy: solve_time_s [s], iterations and outcome (CONVERGED, NOT_CONVERGED, FALLBACK) per step."""
        return {i: {"solve_time_s": np.array(p.solve_time_s), "iterations": np.array(p.iterations, dtype=np.int64),
                    "outcome": np.array(p.outcome, dtype=np.int64)} for i, p in sorted(self._plans.items())}


class MPCPolicy(ControllerPolicy):
    """`MPCController` with SB3's `predict`, on a vts_rl env in the `full` task (torque and stiffness).

    :param env: a vts_rl env (wrapped or not) or native vector env of `vts_rl/VTS-v0`
    :param settings: the controller's `MPCSettings` (default: 0.5 s preview)
    """

    def __init__(self, env: Any, settings: MPCSettings | None = None) -> None:
        mode = find_batch(env).config.mode
        if mode != "full":
            raise ValueError(f"MPCPolicy commands torque and stiffness: it needs the full task (vts_rl/VTS-v0), "
                             f"got mode {mode!r}")
        controller = MPCController.for_env(env, settings)
        super().__init__(env, controller)
        self.mpc = controller


__all__ = ["CONVERGED", "FALLBACK", "NOT_CONVERGED", "MPCController", "MPCPolicy", "NU"]
