"""The report's protocol-v3 sections computed from the episode rows: per case who passes the gate, the
friction scenario as a question, the spread over evaluation episodes, the evaluation plants, the split
and each agent's training plants against the test scenarios."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ..envs.registry import registered_spec
from ..suite_spec import Suite
from ..typing_aliases import Row
from .groups import seed_groups
from .ladder_levels import trackable_level
from .markdown import fmt, table

if TYPE_CHECKING:
    from ..methods import Method

FRICTION = "friction"


def md_cases(cases: Sequence[dict[str, Any]], methods: Sequence[Method], suite: Suite) -> list[str]:
    """Per case of `cases` (`verdicts.case_table`): the reference's own RMS, the gate, the model-based methods
    that pass, the opponent, the optimum, and how many agents (training seeds counted one by one) pass."""
    kinds = {m.name: m.kind for m in methods}
    splits = {r.label: r.split for r in suite.references}
    n_agents = sum(k == "agent" for k in kinds.values())
    body = []
    for c in cases:
        model = [n for n in c["passing"] if kinds[n] == "baseline"]
        agents = sum(kinds[n] == "agent" for n in c["passing"])
        body.append([c["scenario"], c["reference"], splits.get(c["reference"]) or "-", fmt(c["reference_rms_deg"]),
                     fmt(c["gate_deg"]), ", ".join(model) or "none", c["opponent"] or "none (no model-based "
                     "method passes)", c["optimum"], f"{agents}/{n_agents}" if n_agents else "-"])
    none = sum(1 for row in body if row[6].startswith("none"))
    return ["", "## Cases: who tracks", "",
            f"{len(body)} cases; in {none} of them no model-based method passes the gate. 'optimum': whether the "
            "optimal-control solution (replayed) passes, where it was solved.", "",
            table(["scenario", "reference", "split", "reference RMS [deg]", "gate [deg]", "model-based methods that "
                   "pass", "opponent", "optimum", "agents that pass"], body)]


def md_friction(cases: Sequence[dict[str, Any]], methods: Sequence[Method], suite: Suite,
                ladder_summary: dict[tuple[str, str], Any]) -> list[str]:
    """Under Table I friction: does anything track, per reference; and the friction level up to which the
    best model-based method still passes, from the friction ladder."""
    if FRICTION not in suite.scenarios:
        return []
    cases = [c for c in cases if c["scenario"] == FRICTION]
    kinds = {m.name: m.kind for m in methods}
    body = [[c["reference"], ", ".join(n for n in c["passing"] if kinds[n] == "baseline") or "none",
             str(sum(kinds[n] == "agent" for n in c["passing"])), c["optimum"]] for c in cases]
    tracked = sum(1 for c in cases if c["passing"])
    unsolved = sum(c["optimum"] == "not solved" for c in cases)
    md = ["", "## Friction: can anything track under Table I friction?", "",
          f"In {tracked} of {len(cases)} references some method passes the gate with Table I drive friction"
          + (f"; the optimum was not solved under friction for {'any' if unsolved == len(cases) else unsolved} "
             f"of them" if unsolved else "")
          + " ('optimum': whether its replayed solution, at the antiresonance law's error, passes).", "",
          table(["reference", "model-based methods that pass", "agents that pass", "optimum"], body)]
    found = trackable_level(ladder_summary, methods, FRICTION)
    if found:
        best, lv, levels = found
        assert suite.ladders is not None  # a friction ladder summary exists
        labels = ", ".join(suite.references[j].label for j in suite.ladders.references)
        md += ["", f"From the friction ladder ({labels}; every evaluation seed): the best model-based method, "
               f"{best}, passes the gate at every friction level up to "
               + (f"{lv:g} x Table I" if lv is not None else "none (not even without friction)")
               + ". Chosen as: per model-based method, the largest level up to which every level passes on every "
               "ladder episode; the best is the method with the largest. Per method: "
               + ", ".join(f"{n} {'-' if v is None else f'{v:g}'}" for n, v in levels.items()) + "."]
    return md


def md_spread(rows: Sequence[Row], methods: Sequence[Method]) -> list[str]:
    """How much a method's energy varies over the evaluation episodes of a case (max / min over the
    seeds, episodes that did not terminate), and in how many cases its gate passes on some seeds only:
    a chaotic closed loop shows here."""
    per: dict = {}
    for r in rows:
        if r["kind"] == "optimal":
            continue
        per.setdefault((r["method"], r["scenario"], r["reference"]), []).append(r)
    groups = [(m.name, [m.name]) for m in methods if m.kind == "baseline"] + list(seed_groups(methods).items())
    body = []
    for name, members in groups:
        ratios, mixed, worst = [], 0, ("-", 0.0)
        for (m, sc, ref), rs in per.items():
            if m not in members:
                continue
            energies = [r["total_energy_j"] for r in rs if not r["terminated"]]
            if len(energies) > 1 and min(energies) > 0:
                ratio = max(energies) / min(energies)
                ratios.append(ratio)
                if ratio > worst[1]:
                    worst = (f"{ref} [{sc}]", ratio)
            mixed += len({bool(r["passed"]) for r in rs}) > 1
        if ratios:
            body.append([name, fmt(float(np.median(ratios))), f"{fmt(worst[1])} ({worst[0]})", str(mixed)])
    return ["", "## Spread over evaluation episodes", "",
            "Per method group, over its (training seed, case) pairs: the energy's max / min over the evaluation "
            "seeds (median, and the largest with its case), and the pairs whose episodes pass the gate on some "
            "seeds only (an episode passes: not terminated, its RMS error within the gate).", "",
            table(["method", "median max/min energy", "largest", "pairs passing on some seeds only"], body)]


def mismatch_draws(seeds: Sequence[int]) -> list[dict[str, float]]:
    """The plant of the `mismatch` scenario on a fixed reference, per evaluation seed: each parameter's
    factor against the nominal model [-] (a fixed reference draws nothing, so these are every
    reference's plants)."""
    import gymnasium as gym

    from ..layout import M_GIT, P_IRM, P_IRP, P_MGLA

    out = []
    for seed in seeds:
        env = gym.make(registered_spec("vts_rl/VTS-v0"), scenario=["mismatch"],
                       reference={"kind": "sine", "frequency_hz": 1.0, "amplitude_deg": 10.0})
        env.reset(seed=int(seed))
        unwrapped: Any = env.unwrapped
        b = unwrapped.batch
        nominal = unwrapped.config.params.plant_vector(friction=False)
        out.append({"seed": int(seed), "spring": b.mechs[0, M_GIT] / b.nominal_mech[M_GIT],
                    "link_inertia": b.plants[0, P_IRP] / nominal[P_IRP],
                    "gravity_torque": b.plants[0, P_MGLA] / nominal[P_MGLA],
                    "drive_inertia": b.plants[0, P_IRM] / nominal[P_IRM]})
        env.close()
    return out


def md_plants(suite: Suite) -> list[str]:
    """The evaluation plants of the mismatch scenario, per seed."""
    if "mismatch" not in suite.scenarios:
        return []
    draws = mismatch_draws(suite.seeds)
    keys = ("spring", "link_inertia", "gravity_torque", "drive_inertia")
    body = [[str(d["seed"])] + [f"{100 * (d[k] - 1):+.1f} %" for k in keys] for d in draws]
    lo = min(d["spring"] for d in draws) - 1
    hi = max(d["spring"] for d in draws) - 1
    return ["", "## Evaluation plants (scenario `mismatch`)", "",
            f"Each evaluation seed draws its plant (the same for every reference and method): the spring's factor "
            f"spans {100 * lo:+.1f} % to {100 * hi:+.1f} %.", "",
            table(["seed", "spring stiffness", "link inertia", "gravity torque", "drive inertia"], body)]


def md_split(suite: Suite) -> list[str]:
    """The train/test split: the family, the IID draws, each OOD reference's distance from the family."""
    from .split import distance_from_family

    fam = dict(suite.training_family or {})
    iid = [r for r in suite.references if r.split == "iid"]
    ood = [r for r in suite.references if r.split == "ood"]
    md = ["", "## Train/test split", "",
          f"Training family (what agents may train on): kinds {', '.join(fam.get('kinds', ['sine']))}, frequencies "
          f"{fam.get('frequency_hz', [1.0, 3.0])} Hz, amplitudes {fam.get('amplitude_deg', [10.0, 10.0])} deg."]
    if iid and suite.iid is not None:
        md += ["", f"IID split: {len(iid)} references drawn from the family (`iid_references`: seed {suite.iid.seed}, "
               "a numpy Generator no training run uses), never trained on: "
               + "; ".join(r.label.split(": ", 1)[1] for r in iid) + "."]
    if ood:
        period = 0.01
        body = []
        for r in ood:
            d = distance_from_family(r.spec, fam, suite.episode_steps * period, period)
            body.append([r.label, "yes" if d["kind_in_family"] else "no", f"{100 * d['power_outside']:.0f} %",
                         f"{d['octaves_outside']:.2f}", f"{d['amplitude_octaves']:.2f}", fmt(d["offset_deg"])])
        md += ["", f"OOD split: {len(ood)} references, each outside the family in kind, a frequency or its amplitude "
               "(checked when the suite loads). How far outside, computed from the reference's samples over the "
               "episode (`split.distance_from_family`): the share of its (mean-free) spectral power outside the "
               "trained band, the power-weighted distance of its spectrum from the band in octaves, its amplitude's "
               "distance from the trained range in octaves, and its mean.", "",
               table(["reference", "kind in family", "power outside band", "octaves outside band",
                      "amplitude octaves outside", "mean [deg]"], body)]
    return md


def _training_kwargs(method: Method) -> dict[str, Any] | None:
    from ..agents import _model_file, _run_config

    if method.agent_path is None:
        return None
    path = Path(method.agent_path)
    config, _ = _run_config(path if path.is_file() else _model_file(path))
    return dict(config.get("env_kwargs", {})) if config else None


def md_training_plants(suite: Suite, methods: Sequence[Method]) -> list[str]:
    """Per agent group: were the plants of each test scenario inside what it trained on (`split.plant_inside`)."""
    from .split import plant_inside

    by_name = {m.name: m for m in methods}
    body = []
    for name, members in seed_groups(methods).items():
        m = by_name[members[0]]
        kwargs = _training_kwargs(m)
        if kwargs is None:
            body.append([name] + ["unknown (no config)"] * len(suite.scenarios))
            continue
        registered = registered_spec(m.env_id).kwargs
        train = {**registered, **kwargs}
        body.append([name] + ["inside" if plant_inside(train, {**registered, "scenario": [sc]})
                              else "outside" for sc in suite.scenarios])
    if not body:
        return []
    return ["", "### Training plants against the test scenarios", "",
            "Whether each test scenario's plants (friction, mismatch ranges, sensor noise, delay, torque limit) lie "
            "inside what the group trained on, computed from its training config.", "",
            table(["agent group"] + list(suite.scenarios), body)]


