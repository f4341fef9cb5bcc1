"""The compared methods: the model-based baselines by name, the optimum, and trained agents.

Lives below `benchmark/` and `optimal/` (both name methods) so that neither imports the other for it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from .errors import UserError

if TYPE_CHECKING:
    from .evaluation import Policy


OPTIMAL = "optimal"
# the MPC baselines: name -> `mpc.MPCSettings` keywords (the rest at their defaults). mpc_h0.25_w1e4: the
# tracking weight chosen against the gate on validation references only (studies/mpc_tracking_weight);
# mpc_h0.25_w1e4_r1e-4: with a torque-rate term, the teacher whose torque a network can fit, its weight
# chosen on validation references and training-family rollouts only (studies/distillation)
MPC_METHODS: dict[str, dict[str, Any]] = {
    "mpc_h0.25": {"horizon_s": 0.25}, "mpc_h0.5": {"horizon_s": 0.5}, "mpc_h1": {"horizon_s": 1.0},
    "mpc_h0.25_w1e4": {"horizon_s": 0.25, "tracking_weight_w_per_rad2": 1e4},
    "mpc_h0.25_w1e4_r1e-4": {"horizon_s": 0.25, "tracking_weight_w_per_rad2": 1e4,
                             "torque_rate_weight_j_per_nm2": 1e-4},
}


def _mpc_description(settings: dict[str, Any]) -> str:
    weight = settings.get("tracking_weight_w_per_rad2")
    weighted = "" if weight is None else f" (tracking weight {weight:g} W/rad^2)"
    rate = settings.get("torque_rate_weight_j_per_nm2")
    rated = "" if rate is None else f" and a torque-rate cost ({rate:g} J/Nm^2)"
    return (f"receding-horizon nonlinear MPC (FATROP), {settings['horizon_s']:g} s reference preview: least "
            f"energy plus a tracking cost{weighted}{rated} on the nominal model (+ Table I friction where the plant "
            "has it), from the measured state (noise included); the env's delay acts on it, unmodelled")


BASELINES = {
    # name: (stiffness policy of FeedbackLinearizationPolicy, description)
    "antiresonance": ("antiresonance", "feedback linearization + antiresonance law (eq. 14)"),
    "second_mode": ("second_mode", "feedback linearization + second-mode law (eq. 15)"),
    "stiff": ("k_max", "feedback linearization, stiffness held at k_max (stiffest admissible)"),
    "oracle": ("oracle", "feedback linearization + best constant stiffness for the episode's reference "
                         "(inverse dynamics, nominal model)"),
    "dominant_sine": ("dominant_sine", "feedback linearization + best constant stiffness for a sine at the "
                                       "dominant frequency (v1's 'oracle')"),
    **{name: (None, _mpc_description(settings)) for name, settings in MPC_METHODS.items()},
    OPTIMAL: (None, "trajectory-optimal torque and stiffness for the episode's true plant and start "
                    "(CasADi; vts_rl.optimal), replayed open loop; least energy at the tolerance baseline's RMS error "
                    "and at the suite's front bounds"),
}


def is_mpc(name: str) -> bool:
    """Whether a method name is one of the MPC baselines (`MPC_METHODS`)."""
    return name in MPC_METHODS


@dataclass(frozen=True)
class Method:
    """One compared method: a name, the env id it acts in, and how to build its policy."""

    name: str
    kind: str          # "baseline" | "agent"
    env_id: str
    description: str
    agent_path: str | None = None
    training_seed: int | None = None
    agent_algo: str | None = None  # given for bare model files (--algo); else from their config
    # with a suite's training_family: whether the agent trained only inside it (None: unknown, a bare zip)
    held_out: bool | None = None
    # how an agent learned (`agents.agent_lineage`): "RL", "imitation" or "imitation + RL", and its teacher
    category: str | None = None
    teacher: str | None = None

    def policy(self, env: Any) -> Policy:
        from .baselines import FeedbackLinearizationPolicy

        if self.kind == OPTIMAL:
            raise UserError("the optimal method has no feedback policy: its episodes are replays "
                             "(vts_rl.benchmark.run)")
        if self.kind == "baseline" and is_mpc(self.name):
            from .mpc import MPCPolicy, MPCSettings

            return MPCPolicy(env, MPCSettings(**MPC_METHODS[self.name]))
        if self.kind == "baseline":
            law = BASELINES[self.name][0]
            assert law is not None  # every baseline but the optimal one has a stiffness policy
            stiffness: str | float = (env.unwrapped.params.stiffness_max_nm_per_rad if law == "k_max" else law)
            return FeedbackLinearizationPolicy(env, stiffness=stiffness)
        return _cached_agent(self.agent_path, self.agent_algo, self.env_id)

    def batch_policy(self, env: Any) -> Policy:
        """The policy of batched evaluation (`evaluation_batch.run_batch`): a baseline acts on every copy
        of `env`'s batch at once; an agent through its compiled actor (`AgentPolicy.batch_policy`)."""
        policy = self.policy(env)
        return policy.batch_policy() if self.kind == "agent" else policy  # type: ignore[attr-defined]


_AGENTS: dict = {}


def _cached_agent(path, algo=None, env_id=None):
    from .agents import load_agent

    if path not in _AGENTS:
        _AGENTS[path] = load_agent(path, algo=algo, env_id=env_id)
    return _AGENTS[path]
