"""Verdicts under protocol v3: a win needs the winner to track, and the intervals cover the evaluation.

A *case* is one (scenario, reference) pair with the suite's evaluation seeds. A method *passes* a case
when none of its episodes there terminated and its RMS error, the mean over the case's evaluation
episodes, is within the tracking gate (`gate.py`: min(10 % of the reference's own RMS, 1 deg) by
default). The report shows apart how many cases pass on some evaluation seeds only. Per case:

- the *opponent* is the least-energy model-based method (kind "baseline": the laws, the stiff spring, the
  oracle, the MPC baselines where the suite lists them) that passes; where none passes the case has no
  opponent and says so;
- an agent *wins* when it passes and spends less than (1 - tie_energy) x the opponent's energy at an RMS
  error no worse than the opponent's + tie_rms_deg; it *ties* within tie_energy at no worse tracking; it
  *loses* every other case with an opponent (failing the gate included); where no model-based method
  passes, an agent that passes *tracks alone* (counted apart, never a win);
- energies are means over the case's evaluation episodes; a terminated episode is a failure, never an
  energy: a case with one has no energy (its scores are left out, it counts as failed).

Scores per (training seed, case), aggregated by IQM with 95 % intervals:

- the *normalized energy score*: (E_stiff - E) / (E_stiff - E*), the stiff actuator 0 and the optimal-control
  optimum 1 (D4RL's normalization), over the episodes the optimum was solved for, E* the least energy at the
  method's own RMS error on that episode's front through the replayed solves (`optimal.front`: log-log
  between them, the loosest one's energy beyond; a suite without a front has one solve, at the tolerance
  law's error, and the score there is an upper bound of the score at the method's own error); a method that
  tracks better than every solved point gets no score, counted as such;
- `x optimal` (E / E*, same cases) and `x opponent` (over cases where both pass) as secondary columns, with
  no floor constant (an E* of 0 J gives no ratio);
- the RMS error [deg] over every case.

Intervals: the design is crossed (every training seed runs the same evaluation seeds, which fix the plants
and starts), so each bootstrap resample draws evaluation seeds with replacement, jointly for every method
(the comparison stays paired), and training seeds with replacement within each case (rliable's stratified
bootstrap); the gate, the opponent and every score are recomputed in each resample. Optimum-based scores
resample only the evaluation seeds the optimum covers (one seed covered: intervals over training seeds).

`results_file.py` gathers the verdicts in a fixed schema with the protocol version and writes leaderboard.md
from that file alone; no sentence is written by hand. The per-case means are `cases.py`'s, the agent groups
`groups.py`'s, the crossed bootstrap's draws `bootstrap.py`'s, rliable's interval estimates `rliable_stats.py`'s.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ..optimal.front import RMS_MATCH_REL, TIGHTER, least_energy_through
from ..typing_aliases import Row
from .bootstrap import Bootstrap, interval, iqm_resamples, select
from .cases import case_passes, opponent_names, opponents
from .groups import seed_groups

if TYPE_CHECKING:
    from ..methods import Method
    from ..suite_spec import Gate, Suite


SPLITS = ("all", "iid", "ood")
OUTCOMES = ("passed", "won", "tied", "lost", "alone")


# ----- protocol v3: per-episode arrays, the crossed bootstrap, outcomes and scores -----
@dataclass
class EpisodeArrays:
    """Per-episode numbers of a run as (cases, evaluation seeds) arrays per method (NaN / False where a
    method has no episode), the cases in the run's order."""

    cases: list
    seeds: list
    splits: list            # per case: "iid", "ood" or ""
    gates: np.ndarray       # (C,) the gate [deg]
    energy: dict            # name -> (C, E) total energy [J]
    rms: dict               # name -> (C, E) RMS error [deg]
    terminated: dict        # name -> (C, E) episode terminated
    present: dict           # name -> (C, E) episode exists
    optimum: dict           # (case index, seed index) -> [(RMS error [deg], energy [J])] of the optimum's solves

    @property
    def covered(self) -> np.ndarray:
        """(C, E): episodes the optimum was solved for."""
        out = np.zeros((len(self.cases), len(self.seeds)), bool)
        for c, s in self.optimum:
            out[c, s] = True
        return out

    @classmethod
    def of(cls, rows: Sequence[Row], splits: dict[str, str], optimum_points: dict | None = None) -> EpisodeArrays:
        """:param optimum_points: {(scenario, reference, seed): [(RMS [deg], energy [J])]} of the optimum's
        replayed solves on each episode (its episode solve and its front points)"""
        cases = list(dict.fromkeys((r["scenario"], r["reference"]) for r in rows if r["kind"] != "optimal"))
        seeds = sorted({r["seed"] for r in rows if r["kind"] != "optimal"})
        ci = {c: j for j, c in enumerate(cases)}
        si = {s: j for j, s in enumerate(seeds)}
        shape = (len(cases), len(seeds))
        gates = {(r["scenario"], r["reference"]): r["gate_deg"] for r in rows}
        out = cls(cases, seeds, [splits.get(c[1], "") for c in cases], np.array([gates[c] for c in cases]),
                  {}, {}, {}, {}, {})
        for (sc, ref, seed), points in (optimum_points or {}).items():
            if (sc, ref) in ci and seed in si:
                out.optimum[(ci[(sc, ref)], si[seed])] = list(points)
        for r in rows:
            c, s = ci.get((r["scenario"], r["reference"])), si.get(r["seed"])
            if c is None or s is None or r["kind"] == "optimal":
                continue
            m = r["method"]
            if m not in out.energy:
                out.energy[m], out.rms[m] = np.full(shape, np.nan), np.full(shape, np.nan)
                out.terminated[m], out.present[m] = np.zeros(shape, bool), np.zeros(shape, bool)
            out.energy[m][c, s] = r["total_energy_j"]
            out.rms[m][c, s] = r["rms_error_deg"]
            out.terminated[m][c, s] = bool(r["terminated"])
            out.present[m][c, s] = True
        return out


def _weighted(values, present, weights):
    """(C, R) weighted means over episodes of (C, E) values, weights (R, E); NaN where no weight falls on
    a present episode."""
    w = weights.T[None, :, :] * present[:, :, None]  # (C, E, R)
    total = w.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, (np.nan_to_num(values)[:, :, None] * w).sum(axis=1) / total, np.nan)


def _any_weighted(flags, weights):
    """(C, R): whether any episode with weight > 0 has the flag."""
    return (flags.astype(float) @ (weights.T > 0).astype(float)) > 0


@dataclass
class CaseStats:
    """One method's case-level numbers in each resample: (C, R) arrays."""

    energy: np.ndarray      # mean energy [J]; NaN where an episode terminated
    rms: np.ndarray         # mean RMS error [deg]
    passed: np.ndarray      # no episode terminated, mean RMS error within the gate


def case_stats(ep: EpisodeArrays, name: str, weights: np.ndarray) -> CaseStats:
    present = ep.present[name]
    term = _any_weighted(ep.terminated[name] | ~present, weights)
    energy = _weighted(ep.energy[name], present, weights)
    rms = _weighted(ep.rms[name], present, weights)
    with np.errstate(invalid="ignore"):
        passed = ~term & (rms <= ep.gates[:, None])
    return CaseStats(np.where(term, np.nan, energy), rms, passed)


def _opponent_stats(ep, baselines, weights):
    """(energy, rms, exists) of each case's opponent in each resample: (C, R) arrays."""
    shape = (len(ep.cases), weights.shape[0])
    best_e, best_r = np.full(shape, np.inf), np.full(shape, np.nan)
    for b in baselines:
        st = case_stats(ep, b, weights)
        better = st.passed & (st.energy < best_e)
        best_e = np.where(better, st.energy, best_e)
        best_r = np.where(better, st.rms, best_r)
    exists = np.isfinite(best_e)
    return np.where(exists, best_e, np.nan), best_r, exists


def outcomes(agent: CaseStats, opp: tuple[np.ndarray, np.ndarray, np.ndarray], gate: Gate) -> dict[str, np.ndarray]:
    """{outcome: (C, R) bool} of one agent against the opponents (module docstring)."""
    opp_e, opp_r, exists = opp
    with np.errstate(invalid="ignore"):
        no_worse = agent.rms <= opp_r + gate.tie_rms_deg
        won = exists & agent.passed & (agent.energy < (1.0 - gate.tie_energy) * opp_e) & no_worse
        tied = exists & agent.passed & ~won & (np.abs(agent.energy - opp_e) <= gate.tie_energy * opp_e) & no_worse
    return {"passed": agent.passed, "won": won, "tied": tied, "lost": exists & ~won & ~tied,
            "alone": ~exists & agent.passed}


@dataclass
class OptimumScores:
    """Per case and resample: the normalized energy score, x optimal and whether the method tracks better
    than the solved optimum (no score)."""

    score: np.ndarray
    x_optimal: np.ndarray
    better_than_optimum: np.ndarray


def least_energy_at(ep: EpisodeArrays, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(E* (C, E) [J], tracks_better (C, E)): per episode the optimum's front (`optimal.front.Front`
    through the solves' points) at `name`'s own RMS error there (within RMS_MATCH_REL): interpolated in
    log-log between the points around it, the loosest point's energy beyond them; NaN where `name` tracks
    better than every solved point (flagged), never a looser optimum."""
    shape = (len(ep.cases), len(ep.seeds))
    e_star, better = np.full(shape, np.nan), np.zeros(shape, bool)
    rms = ep.rms[name]
    for (c, s), points in ep.optimum.items():
        if not np.isfinite(rms[c, s]):
            continue
        # the front through the solved points (each at the error it reached), monotone; between two points
        # log-log interpolation, beyond the loosest its energy (an upper bound on E* there)
        energy, position = least_energy_through(points, rms[c, s] * (1.0 + RMS_MATCH_REL))
        if position == TIGHTER:
            better[c, s] = True
        else:
            e_star[c, s] = energy
    return e_star, better


def optimum_scores(ep: EpisodeArrays, name: str, stiff: str | None, weights_cov: np.ndarray) -> OptimumScores | None:
    """Scores of `name` against the optimum at its own error, over the evaluation seeds the optimum covers
    (weights_cov: (R, E), zero on the uncovered seeds); None without an optimum or a stiff baseline."""
    if not ep.optimum or stiff is None or stiff not in ep.present:
        return None
    e_star, better = least_energy_at(ep, name)
    cov = ep.covered & ep.present[name] & ep.present[stiff]
    e_opt = _weighted(e_star, cov & ~better, weights_cov)
    e_me = _weighted(ep.energy[name], cov & ~better, weights_cov)
    e_stiff = _weighted(ep.energy[stiff], cov & ~better, weights_cov)
    term = _any_weighted(cov & (ep.terminated[name] | ep.terminated[stiff]), weights_cov)
    tighter = _any_weighted(cov & better, weights_cov)
    usable = np.isfinite(e_opt) & ~term & ~tighter
    with np.errstate(invalid="ignore", divide="ignore"):
        span = e_stiff - e_opt
        score = np.where(usable & (span > 0), (e_stiff - e_me) / span, np.nan)
        x_opt = np.where(usable & (e_opt > 0), e_me / e_opt, np.nan)
    return OptimumScores(score, x_opt, tighter & ~term)


@dataclass
class _GroupArrays:
    """One group's per-member numbers on every case, at the point estimate ((members, C)) and in each
    resample ((members, C, R)), computed once per group and sliced by each split."""

    outcomes_point: dict
    outcomes_boot: dict
    rms: tuple
    x_opponent: tuple
    optimum: dict           # "score" / "x_optimal" -> (point, boot); empty without an optimum
    better_than_optimum: np.ndarray | None

    @classmethod
    def of(cls, ep, members, boot, opp_point, opp_boot, gate, stiff) -> _GroupArrays:
        pt = [case_stats(ep, m, boot.point) for m in members]
        bs = [case_stats(ep, m, boot.weights) for m in members]
        o_pt = [outcomes(s, opp_point, gate) for s in pt]
        o_bs = [outcomes(s, opp_boot, gate) for s in bs]
        with np.errstate(invalid="ignore", divide="ignore"):
            xo_pt = np.stack([np.where(s.passed[:, 0] & opp_point[2][:, 0], s.energy[:, 0] / opp_point[0][:, 0],
                                       np.nan) for s in pt])
            xo_bs = np.stack([np.where(s.passed & opp_boot[2], s.energy / opp_boot[0], np.nan) for s in bs])
        # None for every member alike (no optimum or no stiff baseline in the run)
        sc_pt = [s for s in (optimum_scores(ep, m, stiff, boot.point_cov) for m in members) if s is not None]
        optimum: dict = {}
        better = None
        if sc_pt:
            sc_bs = [optimum_scores(ep, m, stiff, boot.weights_cov) for m in members]
            for key in ("score", "x_optimal"):
                optimum[key] = (np.stack([getattr(s, key)[:, 0] for s in sc_pt]),
                                np.stack([getattr(s, key) for s in sc_bs]))
            better = np.stack([s.better_than_optimum[:, 0] for s in sc_pt])
        return cls({k: np.stack([o[k][:, 0] for o in o_pt]) for k in OUTCOMES},
                   {k: np.stack([o[k] for o in o_bs]).astype(float) for k in OUTCOMES},
                   (np.stack([s.rms[:, 0] for s in pt]), np.stack([s.rms for s in bs])), (xo_pt, xo_bs), optimum,
                   better)


def _split_masks(ep: EpisodeArrays) -> dict[str, np.ndarray]:
    """The verdicts' splits present in a run, in their order: "all", and "iid" / "ood" where the run has both."""
    splits = np.array(ep.splits)
    out = {"all": np.ones(len(ep.cases), bool)}
    for split in SPLITS[1:]:
        mask = splits == split
        if mask.any() and not mask.all():
            out[split] = mask
    return out


def _split_draws(boot: Bootstrap, n_members: int, masks: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """A group's training-seed draws (R, members, cases of the split) for each split, in the verdicts' order
    (from a fresh `Bootstrap`, as every group's verdict starts one), so that a subset of a split's cases is
    resampled as the verdict resamples them."""
    return {split: boot.members(n_members, int(mask.sum())) for split, mask in masks.items() if mask.any()}


def _group_numbers(g: _GroupArrays, case_mask: np.ndarray, labels: list, idx: np.ndarray | None) -> dict:
    """The outcome counts and scores of one group over the cases in case_mask, its training seeds resampled
    by idx (R, members, those cases; None where there is no case)."""
    cases = np.flatnonzero(case_mask)
    res: dict[str, Any] = {"cases": int(len(cases))}
    if not len(cases):
        return res
    assert idx is not None and idx.shape[2] == len(cases)

    def iqm(point, resampled):
        return interval(iqm_resamples(point[:, cases][None])[0], iqm_resamples(select(resampled, idx, cases)))

    for key in OUTCOMES:
        per_seed = [int(v) for v in g.outcomes_point[key][:, cases].sum(axis=1)]
        counts = select(g.outcomes_boot[key], idx, cases).mean(axis=1).sum(axis=1)
        res[key] = interval(float(np.mean(per_seed)), counts)
        res[f"{key}_per_seed"] = per_seed
    # RMS over every case; x opponent over the cases where the opponent and the member pass
    res["iqm_rms_error_deg"] = iqm(*g.rms)
    res["iqm_energy_x_opponent"] = iqm(*g.x_opponent)
    res["x_opponent_cases"] = int(np.isfinite(g.x_opponent[0][:, cases]).any(axis=0).sum())
    for key, (point, resampled) in g.optimum.items():
        res[f"iqm_{'normalized_score' if key == 'score' else key}"] = iqm(point, resampled)
        res[f"{key}_cases"] = int(np.isfinite(point[:, cases]).any(axis=0).sum())
    if g.better_than_optimum is not None:
        better = g.better_than_optimum[:, cases].mean(axis=0)
        res["tracks_better_than_optimum"] = [labels[c] for c, b in zip(cases, better) if b > 0.5]
    return res


def _case_name(ep, c) -> dict:
    return {"scenario": ep.cases[c][0], "reference": ep.cases[c][1]}


def group_verdict(ep: EpisodeArrays, methods: Sequence[Method], name: str, members: Sequence[str], gate: Gate,
                  seed: int = 0, opponents_stats: tuple | None = None) -> dict[str, Any]:
    """The verdict of one group (agent training seeds, or one model-based method) on every split.

    :param opponents_stats: (point, resampled) `_opponent_stats` under this seed's `Bootstrap`, where the
        caller computed them once for all groups (they do not depend on the group)"""
    stiff = "stiff" if "stiff" in ep.present else None
    boot = Bootstrap(ep, seed)
    opp_point, opp_boot = opponents_stats or _opponents_both(ep, methods, boot)
    g = _GroupArrays.of(ep, members, boot, opp_point, opp_boot, gate, stiff)
    labels = [f"{c[1]} [{c[0]}]" for c in ep.cases]
    first = next(m for m in methods if m.name == members[0])
    out: dict[str, Any] = {"group": name, "kind": first.kind, "members": list(members), "seeds": len(members)}
    if first.category:  # an agent group: how it learned (the leaderboard's kind column)
        out["category"], out["teacher"] = first.category, first.teacher
    masks = _split_masks(ep)
    draws = _split_draws(boot, len(members), masks)
    for split, mask in masks.items():
        out[split] = _group_numbers(g, mask, labels, draws.get(split))
    for key in ("won", "lost", "alone"):
        share = g.outcomes_point[key].mean(axis=0)
        out[f"{key}_cases"] = [_case_name(ep, c) for c in np.flatnonzero(share > 0.5)]
    return out


def _opponents_both(ep, methods, boot) -> tuple:
    baselines = opponent_names(methods)
    return _opponent_stats(ep, baselines, boot.point), _opponent_stats(ep, baselines, boot.weights)


def verdicts(rows: Sequence[Row], methods: Sequence[Method], suite: Suite,
             optimum: dict | None = None) -> list[dict[str, Any]]:
    """One verdict per agent group and per model-based method (their own row in the leaderboard).

    :param optimum: {(scenario, reference, seed): [(RMS [deg], energy [J])]} of the optimal method's
        replayed solves (`optimal_report.optimum_points`: its episode rows and its front points)"""
    splits = {r.label: r.split for r in suite.references}
    ep = EpisodeArrays.of(rows, splits, optimum)
    groups = [(m.name, [m.name]) for m in methods if m.kind == "baseline"]
    groups += list(seed_groups(methods).items())
    opp = _opponents_both(ep, methods, Bootstrap(ep))  # every group's Bootstrap(ep) draws the same weights
    return [group_verdict(ep, methods, name, members, suite.gate, opponents_stats=opp) for name, members in groups]


def paired_scores(rows: Sequence[Row], methods: Sequence[Method], suite: Suite, optimum: dict | None,
                  groups: dict[str, list[str]], pairs: Sequence[tuple[str, str, str]]) -> dict[tuple, dict]:
    """Two methods' IQM normalized energy scores over the same cases: for each (group, other, split) of
    `pairs`, the cases of the split where both have a score (some training seed of a group), each side's
    IQM with its interval over those cases only, by the verdicts' crossed bootstrap (the evaluation-seed
    draws shared by both sides, each side's training seeds drawn as in its own verdict). A paired comparison:
    a side's score over its own scored cases (the verdicts') may cover cases the other has none on.

    :param optimum: as `verdicts`'s
    :param groups: {agent group name: member method names}; any other name is one method (a baseline)
    :param pairs: (group or method, other group or method, split: "all", "iid" or "ood")
    :returns: {(group, other, split): {"cases": n, "score": [point, lo, hi] or None, "other_score": ...}}
    """
    if not pairs:
        return {}
    ep = EpisodeArrays.of(rows, {r.label: r.split for r in suite.references}, optimum)
    stiff = "stiff" if "stiff" in ep.present else None
    opp_point, opp_boot = _opponents_both(ep, methods, Bootstrap(ep))
    labels = [f"{c[1]} [{c[0]}]" for c in ep.cases]
    masks = _split_masks(ep)
    sides: dict[str, tuple[_GroupArrays, dict[str, np.ndarray]]] = {}
    for name in {n for pair in pairs for n in pair[:2]}:
        members = groups.get(name, [name])
        boot = Bootstrap(ep)  # each side's draws as its verdict's
        sides[name] = (_GroupArrays.of(ep, members, boot, opp_point, opp_boot, suite.gate, stiff),
                       _split_draws(boot, len(members), masks))
    out: dict[tuple, dict] = {}
    for mine, other, split in pairs:
        common = masks[split].copy()
        for g, _ in (sides[mine], sides[other]):
            common &= np.isfinite(g.optimum["score"][0]).any(axis=0) if g.optimum else False
        # the split's draws at the common cases' columns
        columns = np.flatnonzero(common[masks[split]])
        numbers = [_group_numbers(g, common, labels, draws[split][:, :, columns])
                   for g, draws in (sides[mine], sides[other])]
        out[(mine, other, split)] = {"cases": int(common.sum()), "score": numbers[0].get("iqm_normalized_score"),
                                     "other_score": numbers[1].get("iqm_normalized_score")}
    return out


def case_table(rows: Sequence[Row], methods: Sequence[Method]) -> list[dict[str, Any]]:
    """Per case: its gate, which methods pass (the optimum included where solved), the opponent."""
    opp = opponents(rows, methods)
    passes = {m.name: case_passes(rows, m.name) for m in methods}
    gate: dict[tuple[str, str], tuple[float, float]] = {}
    for r in rows:
        gate.setdefault((r["scenario"], r["reference"]), (r["reference_rms_deg"], r["gate_deg"]))
    out = []
    for case, (ref_rms, g) in gate.items():
        passing = [m.name for m in methods if passes[m.name].get(case)]
        out.append({"scenario": case[0], "reference": case[1], "reference_rms_deg": ref_rms, "gate_deg": g,
                    "passing": passing, "opponent": opp.get(case, (None,))[0],
                    "optimum": ("passes" if any(m.kind == "optimal" and m.name in passing for m in methods) else
                                "fails" if any(m.kind == "optimal" and case in passes[m.name] for m in methods)
                                else "not solved")})
    return out


