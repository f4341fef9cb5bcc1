"""Benchmark suites (versioned YAML in configs/) and the methods they compare."""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass
from pathlib import Path

from ..envs.scenarios import SCENARIOS
from ..references import make_reference
from ..yaml_files import read_yaml

SUITE_KEYS = ("version", "seeds", "episode_steps", "scenarios", "references", "baselines", "agents", "optimal")
OPTIMAL_KEYS = ("tolerance", "front_rms_deg")
OPTIMAL = "optimal"
BASELINES = {
    # name: (stiffness policy of FeedbackLinearizationPolicy, description)
    "antiresonance": ("antiresonance", "feedback linearization + antiresonance law (eq. 14)"),
    "second_mode": ("second_mode", "feedback linearization + second-mode law (eq. 15)"),
    "stiff": ("k_max", "feedback linearization, stiffness held at k_max (stiffest admissible)"),
    "oracle": ("oracle", "feedback linearization + best constant stiffness for the episode's reference "
                         "(inverse dynamics, nominal model)"),
    "dominant_sine": ("dominant_sine", "feedback linearization + best constant stiffness for a sine at the "
                                       "dominant frequency (v1's 'oracle')"),
    OPTIMAL: (None, "trajectory-optimal torque and stiffness for the episode's true plant and start "
                    "(CasADi/IPOPT), replayed open loop; RMS error bounded by the tolerance baseline's"),
}


def reference_label(spec: dict) -> str:
    kind = spec["kind"]
    if kind == "sine":
        return f"sine {spec['frequency_hz']:g} Hz"
    if kind == "chirp":
        return f"chirp {spec['f_start_hz']:g}-{spec['f_end_hz']:g} Hz"
    if kind == "multisine":
        return "multisine " + "+".join(f"{f:g}" for f in spec["frequencies_hz"]) + " Hz"
    return "steps " + "/".join(f"{f:g}" for f in spec["frequencies_hz"]) + " Hz"


def load_suite(path) -> dict:
    return validate_suite(read_yaml(path, "suite"), str(path))


def _validate_references(refs, origin) -> None:
    """Every reference builds, and no two share a label: the report groups episodes by label, so two
    references with one label (say two multi-sines at the same frequencies) would merge silently."""
    if not refs:
        raise ValueError(f"{origin}: references must list at least one reference")
    first: dict[str, int] = {}
    for j, ref in enumerate(refs):
        try:
            make_reference(ref)
        except ValueError as exc:
            raise ValueError(f"{origin}: references: {exc}") from None
        label = reference_label(ref)
        if label in first:
            raise ValueError(f"{origin}: references {first[label]} and {j} share the label {label!r} (the report "
                             "groups by it); make them differ in kind or frequencies, or drop one")
        first[label] = j


def validate_suite(suite, origin="suite") -> dict:
    if not isinstance(suite, dict):
        raise ValueError(f"{origin}: a suite must be a mapping")
    for key in suite:
        if key not in SUITE_KEYS:
            raise ValueError(f"{origin}: unknown key {key!r}; known: {', '.join(SUITE_KEYS)}")
    suite = {"version": 1, "seeds": [0], "episode_steps": 1000, "scenarios": ["nominal"], "references": [],
             "baselines": list(BASELINES), "agents": [], **copy.deepcopy(suite)}
    _validate_references(suite["references"], origin)
    for name in suite["scenarios"]:
        if name not in SCENARIOS:
            raise ValueError(f"{origin}: unknown scenario {name!r}; known: {', '.join(SCENARIOS)}")
    for name in suite["baselines"]:
        if name not in BASELINES:
            raise ValueError(f"{origin}: unknown baseline {name!r}; known: {', '.join(BASELINES)}")
    if OPTIMAL in suite["baselines"]:
        suite["optimal"] = _validate_optimal(suite.get("optimal"), suite["baselines"], origin)
    seeds = suite["seeds"]
    integers = isinstance(seeds, list) and all(isinstance(s, int) and not isinstance(s, bool) for s in seeds)
    if not seeds or not integers:
        raise ValueError(f"{origin}: seeds must be a non-empty list of integers, got {seeds!r}")
    steps = suite["episode_steps"]
    if not isinstance(steps, int) or isinstance(steps, bool) or steps < 1:
        raise ValueError(f"{origin}: episode_steps must be a positive integer, got {steps!r}")
    if not isinstance(suite["agents"], list):
        raise ValueError(f"{origin}: agents must be a list of paths")
    return suite


def _validate_optimal(opt, baselines, origin) -> dict:
    """The suite's `optimal` section with its defaults: tolerance baseline and front tolerances."""
    from ..optimal.batch import DEFAULT_FRONT_RMS_DEG

    opt = {"tolerance": "antiresonance", "front_rms_deg": list(DEFAULT_FRONT_RMS_DEG), **(opt or {})}
    for key in opt:
        if key not in OPTIMAL_KEYS:
            raise ValueError(f"{origin}: optimal: unknown key {key!r}; known: {', '.join(OPTIMAL_KEYS)}")
    tol = opt["tolerance"]
    if tol not in baselines or tol == OPTIMAL:
        raise ValueError(f"{origin}: optimal.tolerance must name another baseline of the suite, got {tol!r}")
    front = opt["front_rms_deg"]
    if not isinstance(front, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and 0 < v < 90 for v in front):
        raise ValueError(f"{origin}: optimal.front_rms_deg must be a list of RMS errors in (0, 90) deg, got {front!r}")
    return opt


@dataclass(frozen=True)
class Method:
    """One compared method: a name, the env id it acts in, and how to build its policy."""

    name: str
    kind: str          # "baseline" | "agent"
    env_id: str
    description: str
    agent_path: str | None = None
    training_seed: int | None = None

    def policy(self, env):
        from ..baselines import FeedbackLinearizationPolicy

        if self.kind == OPTIMAL:
            raise ValueError("the optimal method has no feedback policy: its episodes are replays "
                             "(vts_rl.benchmark.run)")
        if self.kind == "baseline":
            stiffness = BASELINES[self.name][0]
            if stiffness == "k_max":
                stiffness = env.unwrapped.params.stiffness_max_nm_per_rad
            return FeedbackLinearizationPolicy(env, stiffness=stiffness)
        return _cached_agent(self.agent_path)


_AGENTS: dict = {}


def _cached_agent(path):
    from ..agents import load_agent

    if path not in _AGENTS:
        _AGENTS[path] = load_agent(path)
    return _AGENTS[path]


def methods_for(suite: dict, extra_agents=(), root=None) -> list:
    """Baselines of the suite, then its agents and any extra agent paths."""
    from ..agents import load_agent

    out = [Method(name, OPTIMAL if name == OPTIMAL else "baseline", "vts_rl/VTS-v0", BASELINES[name][1])
           for name in suite["baselines"]]
    root = Path(root) if root is not None else Path.cwd()
    for raw in list(suite["agents"]) + list(extra_agents):
        path = Path(raw)
        if not path.is_absolute() and not path.exists():
            path = root / path
        agent = load_agent(path)
        env_id = agent.env_id or "vts_rl/VTS-v0"
        folder = Path(str(agent.path)).parent
        seed = None
        if (folder / "meta.json").is_file():
            seed = json.loads((folder / "meta.json").read_text()).get("seed")
        out.append(Method(agent.name, "agent", env_id, f"{str(agent.algo).upper()} agent on {env_id}",
                          str(path), seed))
        _AGENTS[str(path)] = agent
    names = [m.name for m in out]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise ValueError(f"two methods share the name {sorted(dup)[0]!r}; rename an agent folder")
    return out
