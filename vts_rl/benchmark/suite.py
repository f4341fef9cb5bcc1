"""Benchmark suites (versioned YAML in configs/) and the methods they compare."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any, Sequence

from ..envs.scenarios import SCENARIOS
from ..errors import UserError, check_number, is_number
from ..methods import _AGENTS, BASELINES, OPTIMAL, Method, _cached_agent
from ..references import ReferenceFamily, make_reference
from ..suite_spec import (
    DEFAULT_FRONT_RMS_DEG,
    DEFINING_KEYS,
    FRONT_CHAIN_OUTWARD,
    FRONT_CHAINS,
    Gate,
    IIDSection,
    OptimalSection,
    ReferenceSpec,
    Suite,
    reference_label,
)
from ..typing_aliases import PathLike
from ..yaml_files import read_yaml
from .gate import PROTOCOL_VERSION
from .ladders import validate_ladders
from .split import SPLIT_KEY, draw_iid_references, trained_within, validate_split
from .targets import validate_targets

# re-exported: where the methods and labels were read from before they moved below benchmark/ and optimal/
__all__ = ["BASELINES", "OPTIMAL", "Method", "_cached_agent", "reference_label", "load_suite", "validate_suite",
           "methods_for", "Suite"]


SUITE_KEYS = ("version", "seeds", "episode_steps", "scenarios", "references", "baselines", "agents", "optimal",
              "training_family", "ladders", "targets", "protocol", "gate", "iid_references")
GATE_KEYS = ("relative", "max_deg", "tie_energy", "tie_rms_deg")
# scenarios / seeds: the episodes that get an optimum (default: all of the suite's; a subset keeps a
# suite of many episodes within the hours its solves take, and the report says which cases it covers)
OPTIMAL_KEYS = ("tolerance", "front_rms_deg", "scenarios", "seeds", "references", "front_episodes", "front_chain",
                "barrier_mu")
FRONT_EPISODES = ("first", "all")
SUITE_VERSION = 1
def load_suite(path: PathLike) -> Suite:
    """Read and validate a suite file.

    :param path: the suite YAML
    :returns: the typed suite, its defaults filled in
    :raises UserError: one line naming the file, key and value
    """
    return validate_suite(read_yaml(path, "suite"), str(path))


def _validate_references(refs, origin) -> None:
    """Every reference builds, and no two share a label: the report groups episodes by label, so two
    references with one label (say two multi-sines at the same frequencies) would merge silently."""
    if not isinstance(refs, list) or not refs:
        raise UserError(f"{origin}: references must be a non-empty list of references, got {refs!r}")
    first: dict[str, int] = {}
    for j, ref in enumerate(refs):
        name = ref.get("name") if isinstance(ref, dict) else None
        if name is not None and (not isinstance(name, str) or not name.strip()):
            raise UserError(f"{origin}: references[{j}].name must be a non-empty string, got {name!r}")
        try:
            make_reference(ref)
        except UserError as exc:
            raise UserError(f"{origin}: references[{j}]: {exc}") from None
        for key in DEFINING_KEYS.get(ref["kind"], ()):
            if key not in ref:
                raise UserError(f"{origin}: references[{j}]: a {ref['kind']} reference needs {key} (a suite states "
                                "what it tests; no defaults)")
        label = reference_label(ref)
        if label in first:
            raise UserError(f"{origin}: references {first[label]} and {j} share the label {label!r} (the report "
                            "groups by it); give one a `name`, or make them differ in kind or frequencies")
        first[label] = j


def _names(suite, key, known, origin) -> None:
    value = suite[key]
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise UserError(f"{origin}: {key} must be a list of names from {', '.join(known)}, got {value!r}")
    for name in value:
        if name not in known:
            raise UserError(f"{origin}: unknown {key[:-1]} {name!r}; known: {', '.join(known)}")
    if len(set(value)) != len(value):
        raise UserError(f"{origin}: {key} lists a name twice: {value!r}")


def validate_suite(suite: Any, origin: str = "suite") -> Suite:
    """The typed `Suite` of a suite's plain data (a mapping as in the YAML files).

    :param suite: the mapping (an already built `Suite` is returned as it is)
    :param origin: where it came from, for the one-line errors (the file name)
    :raises UserError: one line naming the origin, key and value
    """
    if isinstance(suite, Suite):
        return suite
    if not isinstance(suite, dict):
        raise UserError(f"{origin}: a suite must be a mapping of keys, got {suite!r}")
    for key in suite:
        if key not in SUITE_KEYS:
            raise UserError(f"{origin}: unknown key {key!r}; known: {', '.join(SUITE_KEYS)}")
    suite = {"version": SUITE_VERSION, "seeds": [0], "episode_steps": 1000, "scenarios": ["nominal"],
             "references": [], "baselines": list(BASELINES), "agents": [], **copy.deepcopy(suite)}
    if suite["version"] != SUITE_VERSION or isinstance(suite["version"], bool):
        raise UserError(f"{origin}: version must be {SUITE_VERSION} (the suite format this package reads), "
                        f"got {suite['version']!r}")
    _validate_references(suite["references"], origin)
    _names(suite, "scenarios", tuple(SCENARIOS), origin)
    _names(suite, "baselines", tuple(BASELINES), origin)
    if not suite["scenarios"] or not suite["baselines"] and not suite["agents"]:
        raise UserError(f"{origin}: a suite needs at least one scenario and one baseline or agent")
    if "optimal" in suite and OPTIMAL not in suite["baselines"]:
        raise UserError(f"{origin}: optimal is set but baselines does not list {OPTIMAL!r}")
    seeds = suite["seeds"]
    if not isinstance(seeds, list) or not seeds:
        raise UserError(f"{origin}: seeds must be a non-empty list of integers >= 0, got {seeds!r}")
    for s in seeds:
        check_number(s, f"{origin}: seeds entry", integer=True, low=0)
    if len(set(seeds)) != len(seeds):
        raise UserError(f"{origin}: seeds lists a seed twice: {seeds!r}")
    check_number(suite["episode_steps"], f"{origin}: episode_steps", integer=True, low=1)
    if suite.get("protocol", PROTOCOL_VERSION) != PROTOCOL_VERSION or isinstance(suite.get("protocol"), bool):
        raise UserError(f"{origin}: protocol must be {PROTOCOL_VERSION} (the verdict rules this package applies), "
                        f"got {suite['protocol']!r}")
    gate = _validate_gate(suite.get("gate", {}), origin)
    iid, iid_refs = _validate_iid(suite.get("iid_references"), suite.get(SPLIT_KEY), origin)
    optimal = _validate_optimal(suite.get("optimal"), suite, origin) if OPTIMAL in suite["baselines"] else None
    agents = suite["agents"]
    if not isinstance(agents, list) or not all(isinstance(a, str) and a for a in agents):
        raise UserError(f"{origin}: agents must be a list of paths (run or agent folders, model .zip), "
                        f"got {agents!r}")
    validate_split(suite.get(SPLIT_KEY), suite["references"], origin)
    ladders = validate_ladders(suite["ladders"], len(suite["references"]), origin) if "ladders" in suite else None
    listed_split = "ood" if suite.get(SPLIT_KEY) is not None else ""
    splits = [s for s in (listed_split, "iid" if iid_refs else "") if s]
    targets = (validate_targets(suite["targets"], suite["agents"], suite["scenarios"], origin, suite["baselines"],
                                splits, ladders.perturbations if ladders else ()) if "targets" in suite else ())
    references = tuple(ReferenceSpec.of(r, listed_split) for r in suite["references"])
    references += tuple(ReferenceSpec.of(r, "iid") for r in iid_refs)
    labels = [r.label for r in references]
    if len(set(labels)) != len(labels):
        raise UserError(f"{origin}: iid_references: a drawn reference's label equals a listed one's; name the "
                        "listed one")
    return Suite(version=int(suite["version"]), seeds=tuple(int(s) for s in seeds),
                 episode_steps=int(suite["episode_steps"]), scenarios=tuple(suite["scenarios"]),
                 references=references, baselines=tuple(suite["baselines"]), agents=tuple(agents), optimal=optimal,
                 training_family=suite.get(SPLIT_KEY), ladders=ladders, targets=targets,
                 protocol=PROTOCOL_VERSION, gate=gate, iid=iid)


def _validate_gate(gate, origin) -> Gate:
    """The suite's `gate` mapping (any of GATE_KEYS; the rest default) as a `Gate`."""
    if not isinstance(gate, dict):
        raise UserError(f"{origin}: gate must be a mapping of {', '.join(GATE_KEYS)}, got {gate!r}")
    for key, value in gate.items():
        if key not in GATE_KEYS:
            raise UserError(f"{origin}: gate: unknown key {key!r}; known: {', '.join(GATE_KEYS)}")
        check_number(value, f"{origin}: gate.{key}", low=0, low_open=key in ("relative", "max_deg"))
    return Gate(**{k: float(v) for k, v in gate.items()})


def _validate_iid(section, family, origin) -> tuple[IIDSection | None, list]:
    """The suite's `iid_references: {count, seed}` and the references it draws from the training family."""
    if section is None:
        return None, []
    if family is None:
        raise UserError(f"{origin}: iid_references draws from training_family, which the suite does not declare")
    if not isinstance(section, dict) or set(section) != {"count", "seed"}:
        raise UserError(f"{origin}: iid_references must be {{count: N, seed: S}}, got {section!r}")
    check_number(section["count"], f"{origin}: iid_references.count", integer=True, low=1)
    check_number(section["seed"], f"{origin}: iid_references.seed", integer=True, low=0)
    iid = IIDSection(int(section["count"]), int(section["seed"]))
    return iid, draw_iid_references(family, iid.count, iid.seed)


def _validate_optimal(opt, suite, origin) -> OptimalSection:
    """The suite's `optimal` section with its defaults: tolerance baseline and front tolerances; the
    scenarios and seeds whose episodes it solves, where given, checked and put in the suite's order."""
    if opt is not None and not isinstance(opt, dict):
        raise UserError(f"{origin}: optimal must be a mapping of {', '.join(OPTIMAL_KEYS)}, got {opt!r}")
    opt = {"tolerance": "antiresonance", "front_rms_deg": list(DEFAULT_FRONT_RMS_DEG), **(opt or {})}
    for key in opt:
        if key not in OPTIMAL_KEYS:
            raise UserError(f"{origin}: optimal: unknown key {key!r}; known: {', '.join(OPTIMAL_KEYS)}")
    # absent: all of the suite's (`optimal_cases`), not filled in, so that a suite changed
    # after loading (fewer seeds, say) still means all of its own
    for key in [k for k in ("scenarios", "seeds") if k in opt]:
        chosen = opt[key]
        if (not isinstance(chosen, list) or not chosen or len(set(map(str, chosen))) != len(chosen)
                or not all(c in suite[key] and not isinstance(c, bool) for c in chosen)):
            raise UserError(f"{origin}: optimal.{key} must be a non-empty list of the suite's {key} "
                            f"({suite[key]!r}), each once, got {chosen!r}")
        opt[key] = [c for c in suite[key] if c in chosen]  # the suite's order: the front is on the first
    refs = opt.get("references")
    n_refs = len(suite["references"])
    if refs is not None and (not isinstance(refs, list) or not refs or len(set(map(str, refs))) != len(refs)
                             or not all(isinstance(j, int) and not isinstance(j, bool) and 0 <= j < n_refs
                                        for j in refs)):
        raise UserError(f"{origin}: optimal.references must be a non-empty list of distinct indices into the "
                        f"suite's {n_refs} listed references, got {refs!r}")
    tol = opt["tolerance"]
    if tol not in suite["baselines"] or tol == OPTIMAL:
        raise UserError(f"{origin}: optimal.tolerance must name another baseline of the suite, got {tol!r}")
    front = opt["front_rms_deg"]
    if not isinstance(front, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and 0 < v < 90 for v in front):
        raise UserError(f"{origin}: optimal.front_rms_deg must be a list of RMS errors in (0, 90) deg, got {front!r}")
    which = opt.get("front_episodes", "first")
    if which not in FRONT_EPISODES:
        raise UserError(f"{origin}: optimal.front_episodes must be one of {', '.join(FRONT_EPISODES)}, got {which!r}")
    chain = opt.get("front_chain", FRONT_CHAIN_OUTWARD)
    if chain not in FRONT_CHAINS:
        raise UserError(f"{origin}: optimal.front_chain must be one of {', '.join(FRONT_CHAINS)}, got {chain!r}")
    barriers = opt.get("barrier_mu", [])
    if not isinstance(barriers, list) or not all(is_number(v) and math.isfinite(v) and v > 0 for v in barriers) \
            or len({float(v) for v in barriers}) != len(barriers):
        raise UserError(f"{origin}: optimal.barrier_mu must be a list of distinct positive numbers (stage_ipm's "
                        f"first barrier values), got {barriers!r}")
    return OptimalSection(str(tol), tuple(float(v) for v in front),
                          tuple(opt["scenarios"]) if "scenarios" in opt else None,
                          tuple(int(v) for v in opt["seeds"]) if "seeds" in opt else None,
                          tuple(sorted(int(j) for j in refs)) if refs is not None else None, str(which), str(chain),
                          tuple(float(v) for v in barriers))


def _held_out(suite: Suite, agent) -> bool | None:
    """Whether the agent's training references all lie inside the suite's training family."""
    from ..agents import _run_config

    if suite.training_family is None:
        return None
    config, _ = _run_config(Path(str(agent.path)))
    if not config:
        return None
    return trained_within(str(agent.env_id), config.get("env_kwargs", {}),
                          ReferenceFamily.from_mapping(dict(suite.training_family)))


def methods_for(suite: Suite, extra_agents: Sequence[PathLike] = (), root: PathLike | None = None,
                algo: str | None = None, env_id: str | None = None) -> list[Method]:
    """Baselines of the suite, then its agents and any extra agent paths (`algo`, `env_id`: for extra
    agents that are bare SB3 model files without a config beside them)."""
    from ..agents import agent_lineage, load_agent

    out = [Method(name, OPTIMAL if name == OPTIMAL else "baseline", "vts_rl/VTS-v0", BASELINES[name][1])
           for name in suite.baselines]
    root = Path(root) if root is not None else Path.cwd()
    n_suite = len(suite.agents)
    for j, raw in enumerate(list(suite.agents) + list(extra_agents)):
        path = Path(raw)
        if not path.is_absolute() and not path.exists():
            path = root / path
        extra = j >= n_suite
        agent = load_agent(path, algo=algo if extra else None, env_id=env_id if extra else None)
        folder = Path(str(agent.path)).parent
        seed = None
        if (folder / "meta.json").is_file():
            seed = json.loads((folder / "meta.json").read_text()).get("seed")
        held_out = _held_out(suite, agent)
        if held_out is False and not extra:
            raise UserError(f"suite agent {raw!r} trained on references outside the suite's {SPLIT_KEY}: its test "
                            "references would not be held out")
        category, teacher = agent_lineage(folder)
        learned = category if teacher is None else f"{category}, teacher {teacher}"
        out.append(Method(agent.name, "agent", str(agent.env_id),
                          f"{str(agent.algo).upper()} agent on {agent.env_id} ({learned})",
                          str(path), seed, agent.algo if extra else None, held_out, category, teacher))
        _AGENTS[str(path)] = agent  # loaded once: Method.policy finds it here
    names = [m.name for m in out]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise UserError(f"two methods share the name {sorted(dup)[0]!r}; rename an agent folder")
    return out
