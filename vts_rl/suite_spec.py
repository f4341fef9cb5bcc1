"""A benchmark suite as a typed, validated value, and the reference labels every report uses.

`benchmark.suite.load_suite` reads a YAML suite, validates it and builds one `Suite`; everything that
runs or reports a suite (`benchmark/`, `optimal/`, training's quick suite) reads this value. It lives
below both `benchmark/` and `optimal/`, so neither imports the other for it. The value is frozen:
a variant is `suite.replace(agents=())` (`dataclasses.replace`).
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass, field
from typing import Any, Mapping

from .references import make_reference

# the optimal method's front without a `front_rms_deg` [deg]
DEFAULT_FRONT_RMS_DEG = (0.1, 0.2, 0.5, 1.0)
# what a suite's reference must state (its label is made of these)
DEFINING_KEYS = {"sine": ("frequency_hz",), "chirp": ("f_start_hz", "f_end_hz"), "steps": ("frequencies_hz",),
                 "multisine": ("frequencies_hz",), "gait": ("joint", "cadence_hz")}


def reference_label(spec: Mapping[str, Any]) -> str:
    """The reference's name in the report: the suite's `name`, else kind and frequencies."""
    if isinstance(spec, ReferenceSpec):
        return spec.label
    if spec.get("name") is not None:
        return str(spec["name"])
    ref: Any = make_reference(dict(spec))  # the kind decides which fields it has
    kind = spec["kind"]
    if kind == "sine":
        return f"sine {ref.frequency_hz:g} Hz"
    if kind == "chirp":
        return f"chirp {ref.f_start_hz:g}-{ref.f_end_hz:g} Hz"
    if kind == "multisine":
        return "multisine " + "+".join(f"{f:g}" for f in ref.frequencies_hz) + " Hz"
    if kind == "gait":
        return f"gait {spec['joint']} {spec['cadence_hz']:g} Hz"
    return "steps " + "/".join(f"{f:g}" for f in ref.frequencies_hz) + " Hz"


@dataclass(frozen=True)
class ReferenceSpec:
    """One reference of a suite.

    :param spec: the mapping as the suite states it (kind, its fields in deg/Hz/s, an optional name):
        what the env's `reference` argument and an optimal-control problem receive (its cache key)
    :param label: its name in reports (`reference_label`)
    :param split: "iid" (drawn from the suite's training family), "ood" (a listed reference of a suite
        that declares a training family: outside it) or "" (a suite without a split)
    """

    spec: Mapping[str, Any] = field(compare=True)
    label: str = ""
    split: str = ""

    @classmethod
    def of(cls, spec: Mapping[str, Any], split: str = "") -> ReferenceSpec:
        return cls(copy.deepcopy(dict(spec)), reference_label(spec), split)

    @property
    def kind(self) -> str:
        return str(self.spec["kind"])

    def as_dict(self) -> dict[str, Any]:
        """A fresh copy of the spec (safe to pass on and to change)."""
        return copy.deepcopy(dict(self.spec))


@dataclass(frozen=True)
class Gate:
    """Protocol v3's tracking gate and tie tolerances (`benchmark.gate`).

    A method passes a case when none of its episodes terminated and each episode's RMS error is at most
    min(relative x the reference's own RMS, max_deg). Energies within tie_energy (relative) of each other
    are a tie; "no worse tracking" allows tie_rms_deg.

    :param relative: the gate as a fraction of the reference's own RMS [-]
    :param max_deg: the gate's ceiling [deg]
    :param tie_energy: relative energy difference below which two methods tie [-]
    :param tie_rms_deg: RMS error difference [deg] that still counts as no worse tracking
    """

    relative: float = 0.1
    max_deg: float = 1.0
    tie_energy: float = 0.01
    tie_rms_deg: float = 0.01

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class IIDSection:
    """References drawn from the training family (the IID test split).

    :param count: how many
    :param seed: the seed of the numpy Generator that draws them (`ReferenceFamily.draw`)
    """

    count: int
    seed: int

    def as_dict(self) -> dict[str, Any]:
        return {"count": self.count, "seed": self.seed}


# how a front's solves start (`optimal.batch`): outward from the episode's own bound (the default), or
# tightest bound first (the fronts solved before 2026-12-24, kept valid by configs/benchmark_optimal.yaml)
FRONT_CHAIN_OUTWARD, FRONT_CHAIN_TIGHTEST_FIRST = "outward", "tightest_first"
FRONT_CHAINS = (FRONT_CHAIN_OUTWARD, FRONT_CHAIN_TIGHTEST_FIRST)


@dataclass(frozen=True)
class OptimalSection:
    """The suite's optimal method.

    :param tolerance: the baseline whose RMS error [deg] on an episode bounds the optimum's there
    :param front_rms_deg: RMS bounds [deg] of the energy-vs-error front (on the first solved episode)
    :param scenarios: the scenarios whose episodes are solved (None: all of the suite's)
    :param seeds: the evaluation seeds whose episodes are solved (None: all of the suite's)
    :param references: indices of the references whose episodes are solved (None: all of the suite's)
    :param front_episodes: "first": the front on the first solved scenario and seed of each reference;
        "all": on every solved episode (each method is then placed against its own episode's front)
    :param front_chain: how a front's solves start (`optimal.batch`): "outward" from the episode's own
        bound, or "tightest_first" (the fronts solved before 2026-12-24: configs/benchmark_optimal.yaml)
    :param barrier_mu: each start of every problem again with stage_ipm's barrier begun at each of these
        (`optimal.starts.with_barriers`; scaled units, e.g. (100.0,)); () the default barrier only
    """

    tolerance: str
    front_rms_deg: tuple[float, ...]
    scenarios: tuple[str, ...] | None = None
    seeds: tuple[int, ...] | None = None
    references: tuple[int, ...] | None = None
    front_episodes: str = "first"
    front_chain: str = FRONT_CHAIN_OUTWARD
    barrier_mu: tuple[float, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"tolerance": self.tolerance, "front_rms_deg": list(self.front_rms_deg)}
        if self.front_episodes != "first":
            out["front_episodes"] = self.front_episodes
        if self.front_chain != FRONT_CHAIN_OUTWARD:
            out["front_chain"] = self.front_chain
        if self.barrier_mu:
            out["barrier_mu"] = list(self.barrier_mu)
        if self.scenarios is not None:
            out["scenarios"] = list(self.scenarios)
        if self.seeds is not None:
            out["seeds"] = list(self.seeds)
        if self.references is not None:
            out["references"] = list(self.references)
        return out


@dataclass(frozen=True)
class LadderSection:
    """Robustness ladders (`benchmark.ladders`).

    :param references: indices into the suite's references
    :param levels: (perturbation, its levels) pairs, in `ladders.PERTURBATIONS` order
    """

    references: tuple[int, ...]
    levels: tuple[tuple[str, tuple[float, ...]], ...]

    @property
    def perturbations(self) -> tuple[str, ...]:
        return tuple(p for p, _ in self.levels)

    def levels_of(self, perturbation: str) -> tuple[float, ...]:
        return dict(self.levels)[perturbation]

    def as_dict(self) -> dict[str, Any]:
        return {"references": list(self.references),
                **{p: list(v) for p, v in self.levels}}


@dataclass(frozen=True)
class Target:
    """One measured target of the suite (`benchmark.targets`).

    :param kind: "energy_per_reference", "rms_at_most", "beats_opponent", "wins_share", "passes_every_case"
        or "beats_at_trackable_level" or "score_at_least"
    :param agents: agent group names it is measured for
    :param scenario: the scenario it is measured in
    :param single_sine_within: energy_per_reference: allowed excess on single sines [fraction]
    :param rms_deg: rms_at_most: the RMS error bound [deg]
    :param split: wins_share, score_at_least: the cases it is measured on ("iid", "ood" or "all")
    :param against: wins_share: the model-based methods whose least-energy passing one is each case's opponent;
        beats_at_trackable_level: the model-based methods to beat
    :param share: wins_share: the share of the split's cases to win, at least [fraction]
    :param perturbation: beats_at_trackable_level: the ladder (`ladders.PERTURBATIONS`) it is measured on
    :param ratio: score_at_least: the share of the other method's normalized score to reach, at least
    """

    kind: str
    agents: tuple[str, ...]
    scenario: str
    single_sine_within: float | None = None
    rms_deg: float | None = None
    split: str | None = None
    against: tuple[str, ...] | None = None
    share: float | None = None
    perturbation: str | None = None
    ratio: float | None = None

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"kind": self.kind, "agents": list(self.agents), "scenario": self.scenario}
        for key in ("single_sine_within", "rms_deg", "split", "share", "perturbation", "ratio"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        if self.against is not None:
            out["against"] = list(self.against)
        return out


@dataclass(frozen=True)
class Suite:
    """A validated benchmark suite (`benchmark.suite.load_suite`).

    :param version: suite format version
    :param seeds: evaluation seeds
    :param episode_steps: episode length [control periods]
    :param scenarios: scenario names (`envs.scenarios.SCENARIOS`)
    :param references: the references, each a `ReferenceSpec`
    :param baselines: model-based method names (`methods.BASELINES`)
    :param agents: agent paths, relative to the project root
    :param optimal: the optimal method's section, if the suite names `optimal`
    :param training_family: the family agents may train on (the env's `reference_family` format), if declared
    :param ladders: robustness ladders, if any
    :param targets: measured targets, if any
    :param protocol: the benchmark protocol the verdicts follow (3: tracking gate, `benchmark.gate`)
    :param gate: the tracking gate and tie tolerances
    :param iid: how the IID references were drawn (they follow the listed ones in `references`), if any
    """

    version: int
    seeds: tuple[int, ...]
    episode_steps: int
    scenarios: tuple[str, ...]
    references: tuple[ReferenceSpec, ...]
    baselines: tuple[str, ...]
    agents: tuple[str, ...] = ()
    optimal: OptimalSection | None = None
    training_family: Mapping[str, Any] | None = None
    ladders: LadderSection | None = None
    targets: tuple[Target, ...] = ()
    protocol: int = 3
    gate: Gate = Gate()
    iid: IIDSection | None = None

    def replace(self, **changes: Any) -> Suite:
        """A copy with some fields changed (sequences become tuples)."""
        for key in ("seeds", "scenarios", "baselines", "agents", "targets"):
            if key in changes:
                changes[key] = tuple(changes[key])
        return dataclasses.replace(self, **changes)

    def reference_specs(self) -> list[dict[str, Any]]:
        """The references as plain mappings (fresh copies)."""
        return [r.as_dict() for r in self.references]

    def optimal_cases(self) -> tuple[list[str], list[int]]:
        """(scenarios, seeds) whose episodes the optimal method solves: its section's, by default (and
        without one) the suite's own. The front is on the first of each."""
        opt = self.optimal
        scenarios = opt.scenarios if opt is not None and opt.scenarios is not None else self.scenarios
        seeds = opt.seeds if opt is not None and opt.seeds is not None else self.seeds
        return list(scenarios), list(seeds)

    def optimal_references(self) -> list[ReferenceSpec]:
        """The references whose episodes the optimal method solves (its section's subset, else all)."""
        opt = self.optimal
        if opt is None or opt.references is None:
            return list(self.references)
        return [self.references[j] for j in opt.references]

    def as_dict(self) -> dict[str, Any]:
        """The suite as plain data (the YAML's keys, defaults filled in)."""
        out: dict[str, Any] = {"version": self.version, "protocol": self.protocol, "gate": self.gate.as_dict(),
                               "seeds": list(self.seeds), "episode_steps": self.episode_steps,
                               "scenarios": list(self.scenarios),
                               "references": [r.as_dict() for r in self.references if r.split != "iid"],
                               "baselines": list(self.baselines), "agents": list(self.agents)}
        if self.optimal is not None:
            out["optimal"] = self.optimal.as_dict()
        if self.training_family is not None:
            out["training_family"] = copy.deepcopy(dict(self.training_family))
        if self.ladders is not None:
            out["ladders"] = self.ladders.as_dict()
        if self.targets:
            out["targets"] = [t.as_dict() for t in self.targets]
        if self.iid is not None:
            out["iid_references"] = self.iid.as_dict()
        return out
