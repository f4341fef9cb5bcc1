"""A suite's stated targets, measured from the rows: met or not, with the numbers.

A suite may list `targets`, each naming the agent groups it applies to (a group
is the training seeds of one config, `groups.seed_groups`, named after its
first member's folder) and the scenario it is measured in. Every statistic is
an IQM over the group's training seeds (rliable, stratified-bootstrap 95 %
interval); per case the episodes are averaged over the evaluation seeds and the
opponent is the verdicts' one (protocol v3): the least-energy model-based method
that passes the tracking gate; a case without one cannot count for a target
measured against an opponent. With a train/test split the targets are measured
on the suite's listed (OOD) references, the set they were stated for, not on
its IID draws (the kinds with a `split` name theirs). Seven kinds:

- `energy_per_reference`: on every reference of the scenario, IQM energy at most
  (1 + `single_sine_within`) x the opponent's on a single sine and below the
  opponent's (x < 1) on every other reference (multi-component: multi-sines,
  chirps, steps, gait curves), at an IQM RMS error no larger than the opponent's
  and without a terminated episode.
- `rms_at_most`: IQM over (seeds x the scenario's references) of the RMS error
  at most `rms_deg` [deg], without a terminated episode.
- `beats_opponent`: IQM over (seeds x the scenario's references) of the energy
  as a multiple of the opponent's below 1 and of the RMS error as a multiple of
  the opponent's below 1, without a terminated episode.
- `wins_share`: on the cases of `split` ("iid", "ood" or "all"), the share of cases the agent wins against
  the least-energy method among `against` that passes the gate there (a win as the verdicts count it:
  passing, below (1 - tie_energy) x its energy at an RMS error no worse than its + tie_rms_deg; where none
  of them passes, the case cannot be won), IQM over training seeds at least `share`, and every (seed,
  case) of the split passing the gate.
- `passes_every_case`: every (seed, case) of the scenario, every split, passes the gate.
- `beats_at_trackable_level`: on the `perturbation` ladder, at the largest level up to which some
  model-based method passes every ladder episode, every training seed passes and beats each of `against`
  (which fails it or spends more mean energy at no better mean RMS error; `ladder_levels.py`).
- `score_at_least`: on `split`, the group's IQM normalized energy score (the verdicts': stiff 0, optimum
  1) at least `ratio` x that of the one method of `against` (e.g. 0.9 x an MPC's; 1 x the oracle's for
  "above it"), both over the same cases: those of the split where each side has a score
  (`verdicts.paired_scores`), whose count the sentence gives.

A target is met or not from these numbers alone; nothing here is written by hand.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ..errors import UserError, check_number
from ..suite_spec import Suite, Target
from ..typing_aliases import Row
from .cases import Case, case_means, case_passes, opponents, score_matrix
from .groups import group_name
from .ladder_levels import beats_at_trackable_level, beats_line
from .markdown import table
from .rliable_stats import iqm_interval

if TYPE_CHECKING:
    from ..methods import Method

TARGET_KEYS = {"energy_per_reference": ("single_sine_within",), "rms_at_most": ("rms_deg",), "beats_opponent": (),
               "wins_share": ("split", "against", "share"), "passes_every_case": (),
               "beats_at_trackable_level": ("perturbation", "against"), "score_at_least": ("split", "against", "ratio")}
COMMON_KEYS = ("kind", "agents", "scenario")
TARGET_SPLITS = ("iid", "ood", "all")


def _validate_split_name(split: Any, where: str) -> None:
    if split not in TARGET_SPLITS:
        raise UserError(f"{where}.split must be one of {', '.join(TARGET_SPLITS)}, got {split!r}")


def _validate_split_present(split: str, splits: Sequence[str], where: str) -> None:
    if split != "all" and split not in splits:
        # measured anyway it would count 0 cases and read "not met", as if the agents had lost
        raise UserError(f"{where}.split: the suite has no {split} references (the OOD split needs "
                        f"training_family, the IID split iid_references); got {split!r}")


def _validate_wins_share(t: dict, baselines: Sequence[str], splits: Sequence[str], where: str) -> None:
    _validate_split_name(t["split"], where)  # the name first; whether the suite has that split last
    _validate_against(t["against"], baselines, where)
    check_number(t["share"], f"{where}.share", low=0.0, high=1.0)
    _validate_split_present(t["split"], splits, where)


def _validate_against(against: Any, baselines: Sequence[str], where: str) -> None:
    if not isinstance(against, list) or not against or not all(isinstance(a, str) for a in against):
        raise UserError(f"{where}.against must be a non-empty list of the suite's baselines, got {against!r}")
    for a in against:
        if a not in baselines or a == "optimal":
            raise UserError(f"{where}.against: {a!r} is no model-based method of the suite; its baselines: "
                            f"{', '.join(b for b in baselines if b != 'optimal')}")


def _validate_kind_keys(t: dict, baselines: Sequence[str], splits: Sequence[str], ladders: Sequence[str],
                        where: str) -> None:
    """The values of a target's own keys (those of TARGET_KEYS[kind])."""
    if t["kind"] == "energy_per_reference":
        check_number(t["single_sine_within"], f"{where}.single_sine_within", low=0.0)
    if t["kind"] == "rms_at_most":
        check_number(t["rms_deg"], f"{where}.rms_deg", low=0.0)
    if t["kind"] == "wins_share":
        _validate_wins_share(t, baselines, splits, where)
    if t["kind"] == "beats_at_trackable_level":
        if t["perturbation"] not in ladders:
            raise UserError(f"{where}.perturbation: the suite's ladders sweep {', '.join(ladders) or 'nothing'}, "
                            f"got {t['perturbation']!r}")
        _validate_against(t["against"], baselines, where)
    if t["kind"] == "score_at_least":
        _validate_against(t["against"], baselines, where)
        if len(t["against"]) != 1:
            raise UserError(f"{where}.against: score_at_least compares with one method, got {t['against']!r}")
        _validate_split_name(t["split"], where)
        _validate_split_present(t["split"], splits, where)
        check_number(t["ratio"], f"{where}.ratio", low=0.0)


def validate_targets(targets: Any, agents: Sequence[str], scenarios: Sequence[str], origin: str,
                     baselines: Sequence[str] = (), splits: Sequence[str] = (),
                     ladders: Sequence[str] = ()) -> tuple[Target, ...]:
    """The suite's `targets` list, checked against its scenarios, agent paths, baselines, the splits its
    references fall in ("iid", "ood") and the perturbations its ladders sweep."""
    if not isinstance(targets, list) or not targets:
        raise UserError(f"{origin}: targets must be a non-empty list of targets, got {targets!r}")
    groups = {group_name(a) for a in agents}
    out = []
    for j, t in enumerate(targets):
        where = f"{origin}: targets[{j}]"
        if not isinstance(t, dict) or t.get("kind") not in TARGET_KEYS:
            raise UserError(f"{where}: a target is a mapping whose kind is one of {', '.join(TARGET_KEYS)}, got {t!r}")
        for key in t:
            if key not in COMMON_KEYS + TARGET_KEYS[t["kind"]]:
                raise UserError(f"{where}: unknown key {key!r} for kind {t['kind']}; known: "
                                f"{', '.join(COMMON_KEYS + TARGET_KEYS[t['kind']])}")
        for key in COMMON_KEYS + TARGET_KEYS[t["kind"]]:
            if key not in t:
                raise UserError(f"{where}: needs {key}")
        named = t["agents"]
        if not isinstance(named, list) or not named or not all(isinstance(a, str) for a in named):
            raise UserError(f"{where}.agents must be a non-empty list of agent group names, got {named!r}")
        for a in named:
            if a not in groups:
                raise UserError(f"{where}.agents: {a!r} is no agent group of the suite; its groups: "
                                f"{', '.join(sorted(groups)) or 'none'}")
        if t["scenario"] not in scenarios:
            raise UserError(f"{where}.scenario: {t['scenario']!r} is not one of the suite's scenarios "
                            f"{list(scenarios)}")
        _validate_kind_keys(t, baselines, splits, ladders, where)
        out.append(Target(t["kind"], tuple(named), t["scenario"],
                          float(t["single_sine_within"]) if "single_sine_within" in t else None,
                          float(t["rms_deg"]) if "rms_deg" in t else None, t.get("split"),
                          tuple(t["against"]) if "against" in t else None,
                          float(t["share"]) if "share" in t else None, t.get("perturbation"),
                          float(t["ratio"]) if "ratio" in t else None))
    return tuple(out)


def _energy_per_reference(target, labels, kinds, opp, means) -> dict[str, Any]:
    assert target.single_sine_within is not None
    within = float(target.single_sine_within)
    per_ref = []
    for label in labels:
        case = (target.scenario, label)
        if case not in opp or not all(case in m for m in means):
            per_ref.append({"reference": label, "evaluated": False, "single_sine": kinds[label] == "sine",
                            "met": False})
            continue
        name, opp_e, opp_rms = opp[case]
        ratio = score_matrix(means, [case], opp, "energy")
        rms = score_matrix(means, [case], opp, "rms")
        terminated = sum(bool(m[case][2]) for m in means)
        single = kinds[label] == "sine"
        bound = 1.0 + within if single else 1.0
        e = iqm_interval(ratio)
        r = iqm_interval(rms)
        energy_ok = e[0] <= bound if single else e[0] < bound
        per_ref.append({"reference": label, "evaluated": True, "single_sine": single, "opponent": name,
                        "opponent_energy_j": opp_e, "opponent_rms_deg": opp_rms, "energy_bound_x": bound,
                        "iqm_energy_x_opponent": e, "iqm_rms_error_deg": r, "seeds_terminated": terminated,
                        "met": bool(energy_ok and r[0] <= opp_rms and terminated == 0)})
    return {"references": per_ref, "met_count": sum(p["met"] for p in per_ref), "met": all(p["met"] for p in per_ref)}


def _scenario_cases(target, labels, opp, means) -> list:
    """The target's scenario's cases that have an opponent and an episode of every member."""
    cases = [(target.scenario, label) for label in labels]
    return [c for c in cases if c in opp and all(c in m for m in means)]


def _terminated(means, cases) -> int:
    """(seed, case) pairs with a terminated episode."""
    return sum(bool(m[c][2]) for m in means for c in cases)


def _rms_x_opponent(means, cases, opp) -> np.ndarray:
    """(seeds, cases) of the RMS error as a multiple of the opponent's."""
    return np.array([[m[c][1] / max(opp[c][2], 1e-12) for c in cases] for m in means])


def _member_passes(rows: Sequence[Row], members: Sequence[str], cases: Sequence[Case]) -> np.ndarray:
    """(seeds, cases): whether each member passes each case (False where it has no episode there)."""
    per = [case_passes(rows, m) for m in members]
    return np.array([[bool(p.get(c, False)) for c in cases] for p in per], dtype=bool).reshape(len(members),
                                                                                                len(cases))


def _wins_share(target: Target, suite: Suite, rows: Sequence[Row], methods: Sequence[Method],
                members: Sequence[str], member_means: Sequence[dict]) -> dict[str, Any]:
    """`member_means`: each member's `case_means`, in `members`' order."""
    split = target.split
    labels = [r.label for r in suite.references if split == "all" or r.split == split]
    cases = [(target.scenario, label) for label in labels]
    in_split = set(cases)
    opp = {c: o for c, o in opponents(rows, methods, among=target.against).items() if c in in_split}
    passed = _member_passes(rows, members, cases)
    gate = suite.gate
    won = np.array([[bool(passed[i, j] and c in opp and mm[c][0] < (1.0 - gate.tie_energy) * opp[c][1]
                          and mm[c][1] <= opp[c][2] + gate.tie_rms_deg) for j, c in enumerate(cases)]
                    for i, mm in enumerate(member_means)], dtype=bool).reshape(len(members), len(cases))
    share = iqm_interval(won.mean(axis=1, keepdims=True)) if cases else (0.0, 0.0, 0.0)
    failed = int((~passed).sum())
    # how far from winning: energy over the opponent's on the cases every seed passes and an opponent does too
    common = [c for j, c in enumerate(cases) if c in opp and passed[:, j].all()]
    ratio = (iqm_interval(np.array([[mm[c][0] / opp[c][1] for c in common] for mm in member_means]))
             if common else None)
    return {"cases": len(cases), "cases_with_opponent": len(opp), "iqm_win_share": share,
            "won_per_seed": won.sum(axis=1).tolist(), "pairs_failing_gate": failed,
            "iqm_energy_x_opponent": ratio, "energy_cases": len(common),
            "met": bool(cases) and bool(share[0] >= float(target.share or 0.0) and failed == 0)}


def _passes_every_case(target: Target, suite: Suite, rows: Sequence[Row], members: Sequence[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for split in ("iid", "ood", ""):
        labels = [r.label for r in suite.references if r.split == split]
        if not labels:
            continue
        passed = _member_passes(rows, members, [(target.scenario, label) for label in labels])
        out[split or "listed"] = {"cases": len(labels), "passed_per_seed": passed.sum(axis=1).tolist(),
                                  "pairs_failing_gate": int((~passed).sum())}
    return {"splits": out, "met": all(v["pairs_failing_gate"] == 0 for v in out.values())}


def score_pairs(suite: Suite, groups: dict[str, list[str]]) -> list[tuple[str, str, str]]:
    """The (group, method, split) comparisons the suite's `score_at_least` targets need
    (`verdicts.paired_scores`), for the groups present in the run."""
    return [(name, t.against[0], t.split) for t in suite.targets if t.kind == "score_at_least"
            and t.against and t.split for name in t.agents if name in groups]


def _score_at_least(target: Target, name: str, paired: dict[tuple, dict]) -> dict[str, Any]:
    """The `score_at_least` target for group `name`, from the paired scores (`verdicts.paired_scores`)."""
    assert target.split is not None and target.against is not None and target.ratio is not None
    both = paired.get((name, target.against[0], target.split), {})
    out = {"cases": both.get("cases", 0), "score": both.get("score"), "against_score": both.get("other_score")}
    if not out["score"] or not out["against_score"]:
        return {**out, "met": False, "not_evaluable": "no case of the split where both have a normalized score "
                                                      "(a score needs an optimum solved at the method's error or "
                                                      "tighter, below the stiff law's energy, and neither episode "
                                                      "terminated)"}
    return {**out, "met": bool(out["score"][0] >= target.ratio * out["against_score"][0])}


def evaluate_targets(suite: Suite, rows: Sequence[Row], methods: Sequence[Method],
                     groups: dict[str, list[str]], ladders: dict[tuple[str, str], Any] | None = None,
                     paired: dict[tuple, dict] | None = None) -> list[dict[str, Any]]:
    """One result per (target, agent group) of the suite's `targets` (module docstring).

    :param groups: {group name: member method names}, as `groups.seed_groups` forms them; groups absent
        from this run (say with --no-shipped-agents) are left out
    :param ladders: the ladders' `ladders.ladder_summary` (the beats_at_trackable_level targets)
    :param paired: `verdicts.paired_scores` of `score_pairs(suite, groups)` (the score_at_least targets)
    """
    # a suite with a train/test split states its targets on its listed test references (the OOD split),
    # as they were defined; the IID draws are not part of them
    labels = [r.label for r in suite.references if r.split != "iid"]
    kinds = {r.label: r.kind for r in suite.references}
    opp = opponents(rows, methods)
    out = []
    for target in suite.targets:
        for name in target.agents:
            if name not in groups:
                continue
            means = [case_means(rows, m) for m in groups[name]]
            res: dict[str, Any] = {**{k: v for k, v in target.as_dict().items() if k != "agents"}, "agent": name,
                                   "seeds": len(groups[name])}
            # the kinds measured on their own cases, opponents, ladders or paired scores
            apart = {"energy_per_reference": lambda: _energy_per_reference(target, labels, kinds, opp, means),
                     "score_at_least": lambda: _score_at_least(target, name, paired or {}),
                     "beats_at_trackable_level": lambda: beats_at_trackable_level(target, ladders or {}, methods,
                                                                                  groups[name]),
                     "wins_share": lambda: _wins_share(target, suite, rows, methods, groups[name], means),
                     "passes_every_case": lambda: _passes_every_case(target, suite, rows, groups[name])}
            if target.kind in apart:
                res.update(apart[target.kind]())
                out.append(res)
                continue
            if target.kind == "rms_at_most":  # needs no opponent: every case of the scenario
                cases = [(target.scenario, label) for label in labels if all((target.scenario, label) in m
                                                                              for m in means)]
            else:
                cases = _scenario_cases(target, labels, opp, means)
            term = _terminated(means, cases)
            res["cases"] = len(cases)
            if not cases:  # protocol v3: no case where a model-based method passes the gate
                res.update({"met": False, "not_evaluable": "no case of the scenario has an opponent that passes "
                            "the tracking gate"})
            elif target.kind == "rms_at_most":
                r = iqm_interval(score_matrix(means, cases, opp, "rms"))
                res.update({"iqm_rms_error_deg": r, "episodes_terminated": term,
                            "met": bool(r[0] <= float(target.rms_deg or 0.0) and term == 0)})
            else:
                e = iqm_interval(score_matrix(means, cases, opp, "energy"))
                r = iqm_interval(_rms_x_opponent(means, cases, opp))
                res.update({"iqm_energy_x_opponent": e, "iqm_rms_x_opponent": r, "episodes_terminated": term,
                            "met": bool(e[0] < 1.0 and r[0] < 1.0 and term == 0)})
            out.append(res)
    return out


def _ci(v) -> str:
    return f"{v[0]:.3g} [{v[1]:.3g}, {v[2]:.3g}]"


def _yes(met: bool) -> str:
    return "**met**" if met else "not met"


def _score_line(who: str, r: dict[str, Any]) -> str:
    """The report's sentence for one `score_at_least` result."""
    return (f"- {who}, split `{r['split']}`: normalized energy score at least {r['ratio']:g}x {r['against'][0]}'s: "
            f"{_yes(r['met'])} ("
            + (r["not_evaluable"] if "not_evaluable" in r else
               f"IQM {_ci(r['score'])} against {r['against'][0]}'s {_ci(r['against_score'])}, over the "
               f"{r['cases']} cases where both have one") + ").")


def target_lines(results: Sequence[dict[str, Any]]) -> list[str]:
    """The report's "Targets" section: one generated sentence per result, and the per-reference tables."""
    if not results:
        return []
    md = ["", "## Targets", "",
          "The suite's stated targets, measured on its references (IQM over training seeds with rliable's "
          "95 % intervals; the opponent per case is the least-energy model-based method that passes the tracking gate; "
          "`vts_rl/benchmark/targets.py`):", ""]
    tables = []
    for r in results:
        who = f"**{r['agent']}** ({r['seeds']} seed{'s' if r['seeds'] > 1 else ''}), scenario `{r['scenario']}`"
        if r["kind"] == "energy_per_reference":
            n = len(r["references"])
            md.append(f"- {who}: energy at most {1 + r['single_sine_within']:g}x the opponent's on every single "
                      f"sine and below it on every other reference, at no worse RMS error: {_yes(r['met'])} "
                      f"(met on {r['met_count']} of {n} references).")
            rows = [[p["reference"], "single sine" if p.get("single_sine") else "multi-component",
                     p.get("opponent", "-"),
                     f"{p['opponent_energy_j']:.3g} / {p['opponent_rms_deg']:.3g}" if p["evaluated"] else "-",
                     f"{p['energy_bound_x']:g}" if p["evaluated"] else "-",
                     _ci(p["iqm_energy_x_opponent"]) if p["evaluated"] else "-",
                     _ci(p["iqm_rms_error_deg"]) if p["evaluated"] else "-",
                     p.get("seeds_terminated", "-"), "yes" if p["met"] else "no"] for p in r["references"]]
            tables += ["", f"{r['agent']}, `{r['scenario']}`, per reference:", "",
                       table(["reference", "class", "opponent", "opponent energy [J] / RMS [deg]",
                              "energy bound [x]", "IQM energy x opponent [CI]", "IQM RMS error [deg] [CI]",
                              "seeds terminated", "met"], rows)]
        elif r["kind"] == "wins_share":
            md.append(f"- {who}, split `{r['split']}`: wins at least {r['share']:.0%} of its cases against the "
                      f"least-energy of {', '.join(r['against'])} that passes, passing the gate on every case: "
                      f"{_yes(r['met'])} (IQM share won {_ci(r['iqm_win_share'])} of {r['cases']} cases, "
                      f"{r['cases_with_opponent']} with an opponent that passes; cases won per seed "
                      f"{', '.join(map(str, r['won_per_seed']))}; (seed, case) pairs failing the gate: "
                      f"{r['pairs_failing_gate']}; IQM energy "
                      + (f"{_ci(r['iqm_energy_x_opponent'])}x the opponent's over the {r['energy_cases']} cases "
                         "every seed and an opponent pass" if r["iqm_energy_x_opponent"] else
                         "against the opponent: no case that every seed and an opponent pass") + ").")
        elif r["kind"] == "passes_every_case":
            parts = "; ".join(f"{split}: {v['cases']} cases, passed per seed "
                              f"{', '.join(map(str, v['passed_per_seed']))}, failing (seed, case) pairs "
                              f"{v['pairs_failing_gate']}" for split, v in r["splits"].items())
            md.append(f"- {who}: passes the tracking gate on every case: {_yes(r['met'])} ({parts}).")
        elif r["kind"] == "score_at_least":
            md.append(_score_line(who, r))
        elif r["kind"] == "beats_at_trackable_level":
            md.append(beats_line(who, r, _yes(r["met"])))
        elif "not_evaluable" in r:
            md.append(f"- {who}, {r['kind']}: not met: {r['not_evaluable']} ({r['cases']} cases).")
        elif r["kind"] == "rms_at_most":
            md.append(f"- {who}: RMS error at most {r['rms_deg']:g} deg: {_yes(r['met'])} (IQM "
                      f"{_ci(r['iqm_rms_error_deg'])} deg; terminated (seed, reference) pairs: "
                      f"{r['episodes_terminated']}).")
        else:
            md.append(f"- {who}: below the opponent on energy and on RMS error: {_yes(r['met'])} (IQM energy "
                      f"{_ci(r['iqm_energy_x_opponent'])}x, RMS error {_ci(r['iqm_rms_x_opponent'])}x the "
                      f"opponent's; terminated (seed, reference) pairs: {r['episodes_terminated']}).")
    return md + tables
