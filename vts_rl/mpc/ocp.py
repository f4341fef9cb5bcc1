"""The MPC's optimal control problem over the preview horizon, as one IPOPT solver per shape.

Prediction model: `optimal.model.period_function`, the env's control period operation for operation
(torque held, RK4 substeps, the counter bearing's move, every energy term signed), with two
differences that make it smooth and cheap: `substeps` RK4 steps per period (the env takes 10) and
the bearing's move spread evenly over the period (the `uniform` stand-in; the env front-loads it).
Its constants are the *nominal* model with Table I's drive friction where the plant has friction:
what the feedback-linearization baseline knows.

Decision variables in stage order s_0, u_0, s_1, u_1, ..., s_N with s = (q_o, dq_o, q_i, dq_i [rad,
rad/s], x [m] the bearing's active length) and u = (tau [Nm], dx [m] the bearing move asked for the
period); s_0 is pinned to the measured state by an equality row.

Cost, in joules: the energy the benchmark counts (motion, setting, stiffness-change work), each
signed term through sqrt(e^2 + eps^2) - eps (eps = `energy_smoothing_j`, a smooth |e|), plus
tracking_weight * period * (q_o,j - q_d,j)^2 at the end of each period j = 1..N, and where
`torque_rate_weight_j_per_nm2` > 0 that weight times (tau_j - tau_{j-1})^2 for j = 0..N-1, tau_{-1}
the torque it sent in the last period (a parameter): a smoother torque, which a network can learn from
(the energy alone is nearly an L1 cost whose minimizers switch from period to period). Tracking is a
cost, not a constraint as in the offline optimum: an RMS bound over a short window is infeasible
after any disturbance (a noisy measurement, a wrong model), and a solve that fails every time the
plant surprises it is no controller. The weight sets the trade-off (docs/baselines.md, MPC).

Where `hold_cost_s` > 0, a terminal cost gives the stiffness the horizon ends with its price beyond the
horizon: `hold_cost_s` seconds of the motion power [W] that tracking the previewed reference exactly
would take at that stiffness held constant (`analysis.reference_motion_energy`'s integrand, at the ends
of the horizon's periods, averaged; nominal model, + Table I friction where the plant has it). Why: the
energy of a held stiffness is spent over periods, not within a 0.25 s horizon, so without it the MPC
keeps whatever stiffness it has (on a validation reference: 170-290 Nm/rad held cost 1.9-6.8 J against
1.86 J free; studies/distillation), and a student that drifts is never pulled back. It uses nothing
beyond the preview (or `hold_window_s` of it). Measured as a teacher, it does not pay: exact tracking's
power is a poor price for what the MPC itself spends at a stiffness (on the 12 validation references
0.97-1.16x the oracle's energy against 0.57x without it; studies/distillation/README.md, "A restoring
stiffness cost"). Off by default; no baseline uses it.

Bounds: |tau| <= the torque limit, |dx| <= v_max * period (what the bearing can move in a period),
x between the nominal lengths of k_max and k_min.
"""

from __future__ import annotations

import functools
import os
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from ..layout import M_GIT, M_VMAX, M_X0
from ..optimal.model import N_MODEL, model_vector, period_function
from ..params import VTSParams

NS, NU = 5, 2  # stage state (q_o, dq_o, q_i, dq_i, x) and control (tau, dx)
HOLD_ROWS = 5  # per instant of the hold term: dq_d [rad/s], ddq_d [rad/s^2], tau_o [Nm], its 1st and 2nd derivative
HOLD_SAMPLES = 50  # the most instants the hold term averages over
SOLVERS = ("fatrop", "ipopt")
COMPILE_ENV = "VTS_RL_MPC_COMPILE"  # "0": CasADi's interpreter instead of the generated C


@dataclass(frozen=True)
class MPCSettings:
    """What an MPC controller is: its preview, prediction model, cost and solver limits.

    :param horizon_s: preview horizon [s], rounded to whole control periods
    :param substeps: RK4 steps per control period in the prediction model
    :param tracking_weight_w_per_rad2: weight of the squared tracking error [W/rad^2] (1e5: 1 deg of
        error held for a second costs about 30 J)
    :param energy_smoothing_j: eps of the smooth absolute value of each energy term [J]
    :param max_iter: IPOPT's iteration limit per control step
    :param tol: the solver's convergence tolerance
    :param solver: "fatrop" (CasADi's bundled stage-structured interior point) or "ipopt"
    :param mu_init: the barrier parameter a warm-started solve begins with
    :param warm_duals: also warm-start the multipliers from the shifted solution (else primal only)
    :param torque_rate_weight_j_per_nm2: weight of the squared torque change from one period to the next
        [J/Nm^2]; 0 (the default) leaves the term, and its parameter, out of the problem
    :param hold_cost_s: seconds of holding the horizon's last stiffness priced by the terminal cost [s]
        (see the module docstring); 0 (the default) leaves the term, and its parameters, out
    :param hold_window_s: the stretch of the reference the hold term averages over, from now [s]; 0 (the
        default): the horizon's (no preview beyond it); longer: a preview of the reference that far
    """

    horizon_s: float = 0.5
    substeps: int = 2
    tracking_weight_w_per_rad2: float = 1e5
    energy_smoothing_j: float = 1e-4
    max_iter: int = 100
    tol: float = 1e-6
    solver: str = "fatrop"
    mu_init: float = 1e-4
    warm_duals: bool = False
    torque_rate_weight_j_per_nm2: float = 0.0
    hold_cost_s: float = 0.0
    hold_window_s: float = 0.0

    def __post_init__(self) -> None:
        if self.solver not in SOLVERS:
            raise ValueError(f"MPCSettings: solver must be one of {', '.join(SOLVERS)}, got {self.solver!r}")
        for name in ("horizon_s", "tracking_weight_w_per_rad2", "energy_smoothing_j", "tol", "mu_init"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value <= 0:
                raise ValueError(f"MPCSettings: {name} must be a positive number, got {value!r}")
        for name in ("substeps", "max_iter"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"MPCSettings: {name} must be a positive integer, got {value!r}")
        for name in ("torque_rate_weight_j_per_nm2", "hold_cost_s", "hold_window_s"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value < 0:
                raise ValueError(f"MPCSettings: {name} must be a number >= 0, got {value!r}")

    @property
    def rate_term(self) -> bool:
        """Whether the cost has the torque-rate term (and p the last applied torque)."""
        return self.torque_rate_weight_j_per_nm2 > 0

    @property
    def hold_term(self) -> bool:
        """Whether the cost has the terminal hold term (and p the previewed reference's terms)."""
        return self.hold_cost_s > 0

    def periods(self, period_s: float) -> int:
        """Control periods N in the horizon (at least 1)."""
        return max(1, int(round(self.horizon_s / period_s)))

    def as_dict(self) -> dict[str, Any]:
        """The settings as plain values; the torque-rate weight only where it is on, so that the settings
        of every controller from before the term existed (and the keys of their cached episodes) stay."""
        out = asdict(self)
        if not self.rate_term:
            del out["torque_rate_weight_j_per_nm2"]
        if not self.hold_term:
            del out["hold_cost_s"]
        if not self.hold_window_s:
            del out["hold_window_s"]
        return out

    def hold_times_s(self, period_s: float) -> np.ndarray:
        """The instants after now [s] the hold term averages over: the ends of the horizon's periods, or
        over `hold_window_s` at most HOLD_SAMPLES of them, evenly spaced in whole periods."""
        n = self.periods(period_s)
        if self.hold_window_s:
            n = max(1, int(round(self.hold_window_s / period_s)))
        stride = max(1, -(-n // HOLD_SAMPLES))
        return period_s * np.arange(stride, n + 1, stride)


def _smooth_abs(value: ca.SX, eps: float) -> ca.SX:
    return ca.sqrt(value * value + eps * eps) - eps


def _nlp(settings: MPCSettings, period_s: float, n: int) -> dict:
    """The NLP dict (x, p, f, g) of an n-period horizon; p = (s_0 (5), q_d (n) [rad], model (N_MODEL)), with
    the torque-rate term the last applied torque [Nm], with the hold term the previewed reference's
    exact-tracking terms (HOLD_ROWS x n, `hold_terms`)."""
    step = period_function(settings.substeps, period_s / settings.substeps)
    s0 = ca.SX.sym("s0", NS)
    q_d = ca.SX.sym("q_d", n)
    model = ca.SX.sym("model", N_MODEL)
    pattern = ca.DM.zeros(settings.substeps)
    stages = [ca.SX.sym("s_0", NS)]
    rows = [stages[0] - s0]
    cost = ca.SX(0.0)
    weight = settings.tracking_weight_w_per_rad2 * period_s
    tau_prev = ca.SX.sym("tau_prev")
    previous = tau_prev
    for j in range(n):
        s, u = stages[-1], ca.SX.sym(f"u_{j}", NU)
        s_next, x_next, terms = step(s[:4], s[4], u[0], u[1], model, pattern, 1)
        cost += ca.sum1(_smooth_abs(terms, settings.energy_smoothing_j)) + weight * (s_next[0] - q_d[j]) ** 2
        if settings.rate_term:
            cost += settings.torque_rate_weight_j_per_nm2 * (u[0] - previous) ** 2
            previous = u[0]
        stages += [u, ca.SX.sym(f"s_{j + 1}", NS)]
        rows.append(stages[-1] - ca.vertcat(s_next, x_next))
    p = [s0, q_d, model] + ([tau_prev] if settings.rate_term else [])
    if settings.hold_term:
        window = ca.SX.sym("window", HOLD_ROWS, len(settings.hold_times_s(period_s)))
        cost += settings.hold_cost_s * _hold_power(stages[-1][4], window, model, settings.energy_smoothing_j)
        p.append(ca.vec(window))
    return {"x": ca.vertcat(*stages), "p": ca.vertcat(*p), "f": cost, "g": ca.vertcat(*rows)}




def hold_terms(reference_derivatives: np.ndarray, inertia_kg_m2: float, mgla_nm: float) -> np.ndarray:
    """(HOLD_ROWS, n) of the hold term from the reference's (n, 5) q_d and 1st-4th derivatives at the
    horizon's period ends: what exact tracking needs of the link, whatever the stiffness."""
    from ..analysis import link_torque_derivatives

    r = np.asarray(reference_derivatives, dtype=float)
    tau_o, d_tau_o, dd_tau_o = link_torque_derivatives(r[:, 0], r[:, 1], r[:, 2], r[:, 3], r[:, 4],
                                                       inertia_kg_m2, mgla_nm)
    return np.vstack([r[:, 1], r[:, 2], tau_o, d_tau_o, dd_tau_o])


def _hold_power(x_m: ca.SX, window: ca.SX, m: ca.SX, eps: float) -> ca.SX:
    """Mean smooth |tau_i dq_i| [W] over the window of exact tracking at the stiffness of bearing length
    x_m held: `analysis._motion_energy`'s integrand (compliance (x + x_0) / GIt, drive friction of the
    model), the smooth |.| of the energy terms on power."""
    c = (x_m + m[7]) / m[6]
    dq, ddq, tau_o, d_tau_o, dd_tau_o = (window[j, :] for j in range(HOLD_ROWS))
    dq_i = dq + c * d_tau_o
    tau_i = m[1] * (ddq + c * dd_tau_o) + tau_o + m[4] * dq_i + m[3] * ca.tanh(dq_i / m[5])
    return ca.sum2(_smooth_abs(tau_i * dq_i, eps)) / window.size2()


def _solver_options(settings: MPCSettings, n: int) -> dict[str, Any]:
    if settings.solver == "ipopt":
        return {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": settings.tol,
                "ipopt.max_iter": settings.max_iter, "ipopt.mu_init": settings.mu_init,
                "ipopt.warm_start_init_point": "yes"}
    # FATROP finds the stages (s_k, u_k) and the gap-closing rows s_{k+1} - F(s_k, u_k) itself
    return {"print_time": False, "structure_detection": "auto", "equality": [True] * (NS * (n + 1)),
            "fatrop.print_level": 0, "fatrop.tol": settings.tol, "fatrop.max_iter": settings.max_iter,
            "fatrop.mu_init": settings.mu_init}


def _compiled_solver(solver: str, nlp: dict, options: dict[str, Any], n: int) -> ca.Function | None:
    """The solver with its NLP functions generated as C and built once per machine (the shared library
    cache of `optimal.stage_compiled`), or None where that is off or impossible (no gcc)."""
    from ..optimal.stage_compiled import build_library, enabled

    if not enabled():
        return None
    interpreted = ca.nlpsol("vts_mpc", solver, nlp, options)
    with tempfile.TemporaryDirectory() as folder:  # generate_dependencies writes into the working folder
        here = os.getcwd()
        os.chdir(folder)
        try:
            source = Path(interpreted.generate_dependencies("vts_mpc_nlp.c", {"with_header": False})).read_text()
        finally:
            os.chdir(here)
    library = build_library(source, f"vts_mpc_{n}")
    return ca.nlpsol("vts_mpc", solver, str(library), options)


def _solver(settings: MPCSettings, period_s: float) -> ca.Function:
    return _cached_solver(settings, period_s, os.environ.get(COMPILE_ENV, "1") != "0")


@functools.lru_cache(maxsize=16)
def _cached_solver(settings: MPCSettings, period_s: float, compile_c: bool) -> ca.Function:
    n = settings.periods(period_s)
    nlp = _nlp(settings, period_s, n)
    options = _solver_options(settings, n)
    solver = _compiled_solver(settings.solver, nlp, options, n) if compile_c else None
    return solver or ca.nlpsol("vts_mpc", settings.solver, nlp, {**options, "expand": True})


class HorizonProblem:
    """The NLP of one controller: its solver, bounds and model constants.

    :param settings: the controller's settings
    :param period_s: the control period [s]
    :param params: the nominal `VTSParams`
    :param friction: whether the model includes Table I's drive friction
    """

    def __init__(self, settings: MPCSettings, period_s: float, params: VTSParams, friction: bool) -> None:
        self.settings = settings
        self.period_s = float(period_s)
        self.n = settings.periods(period_s)
        self.solver = _solver(settings, self.period_s)
        mech = params.mechanism_vector()
        self.mech = mech
        self.model = model_vector(params.plant_vector(friction=friction), mech)
        self.dx_max_m = float(mech[M_VMAX] * period_s)
        self.x_min_m = float(mech[M_GIT] / params.stiffness_max_nm_per_rad - mech[M_X0])
        self.x_max_m = float(mech[M_GIT] / params.stiffness_min_nm_per_rad - mech[M_X0])
        inf = np.inf
        stage_lo = np.array([-inf, -inf, -inf, -inf, self.x_min_m])
        stage_hi = np.array([inf, inf, inf, inf, self.x_max_m])
        u_lo = np.array([-params.torque_limit_nm, -self.dx_max_m])
        u_hi = np.array([params.torque_limit_nm, self.dx_max_m])
        free0 = np.full(NS, -inf), np.full(NS, inf)  # s_0 is pinned by its equality row, not a bound
        self.lbx = np.concatenate([free0[0]] + [np.r_[u_lo, stage_lo] for _ in range(self.n)])
        self.ubx = np.concatenate([free0[1]] + [np.r_[u_hi, stage_hi] for _ in range(self.n)])
        self.n_w = NS + self.n * (NU + NS)
        self.n_g = NS * (self.n + 1)

    def start(self, state: np.ndarray) -> np.ndarray:
        """A cold start: the measured state held, zero torque, no bearing move."""
        return np.concatenate([state] + [np.r_[0.0, 0.0, state] for _ in range(self.n)])

    def shifted(self, w: np.ndarray, lam_x: np.ndarray, lam_g: np.ndarray) -> tuple[np.ndarray, ...]:
        """The previous solution moved one period on (its last stage repeated): the warm start."""
        k = NU + NS
        return np.r_[w[k:], w[-k:]], np.r_[lam_x[k:], lam_x[-k:]], np.r_[lam_g[NS:], lam_g[-NS:]]

    def solve(self, state: np.ndarray, q_d: np.ndarray, w0: np.ndarray, lam_x0: np.ndarray,
              lam_g0: np.ndarray, torque_prev_nm: float = 0.0, window: np.ndarray | None = None
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        """(w, lam_x, lam_g, IPOPT's stats) from the measured stage state (5,) and q_d (N,) [rad] at the
        ends of the horizon's periods; `torque_prev_nm` [Nm], the torque sent in the last period, enters
        only the torque-rate term, `window` (HOLD_ROWS, N) (`hold_terms`) only the hold term."""
        duals = {"lam_x0": lam_x0, "lam_g0": lam_g0} if self.settings.warm_duals else {}
        p = [state, q_d, self.model] + ([np.array([torque_prev_nm])] if self.settings.rate_term else [])
        if self.settings.hold_term:
            if window is None:
                raise ValueError("HorizonProblem.solve: the hold term needs the previewed reference's window")
            p.append(np.asarray(window, dtype=float).ravel(order="F"))  # ca.vec is column-major
        sol = self.solver(x0=w0, p=np.concatenate(p), lbx=self.lbx, ubx=self.ubx,
                          lbg=0.0, ubg=0.0, **duals)
        return (np.asarray(sol["x"]).ravel(), np.asarray(sol["lam_x"]).ravel(), np.asarray(sol["lam_g"]).ravel(),
                self.solver.stats())
