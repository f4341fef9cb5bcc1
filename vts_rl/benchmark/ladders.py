"""Robustness ladders: each perturbation swept over levels, per method, with a robustness score.

A suite's `ladders` section names the perturbations and their levels:

    ladders:
      references: [0, 3]          # indices into the suite's references (default: all)
      friction: [0, 0.25, 0.5, 1.0, 1.5]      # drive friction, fraction of Table I (a and b)
      mismatch: [0, 0.05, 0.1, 0.2, 0.3]      # fraction by which every plant parameter is off the model
      noise: [0, 0.5, 1, 2, 4]                # sensor noise, multiples of the `noise` scenario's
      delay: [0, 1, 2, 3]                     # action delay [control periods]
      torque_limit_nm: [120, 100, 80, 60, 40] # actuator torque limit [Nm]

Each level is an env configuration on top of the nominal plant (`level_kwargs`). Every method runs every
(reference, evaluation seed) at every level through the benchmark's one episode loop. A method's score
on a ladder is the fraction of its levels that it passes as it would pass a case (protocol v3, `gate.py`):
no terminated episode and, on each ladder reference, a mean RMS error within that reference's gate (the
double-pendulum leaderboards' robustness score with the benchmark's tracking standard).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Sequence

from ..envs.scenarios import SCENARIOS
from ..errors import UserError, check_number
from ..params import DEFAULT_PARAMS
from ..suite_spec import LadderSection, ReferenceSpec, Suite
from ..typing_aliases import Row
from .gate import passes

if TYPE_CHECKING:
    from ..methods import Method


PERTURBATIONS = {
    "friction": "drive friction [x Table I]",
    "mismatch": "model mismatch [fraction]",
    "noise": "sensor noise [x the noise scenario]",
    "delay": "action delay [periods]",
    "torque_limit_nm": "torque limit [Nm]",
}
LADDER_KEYS = ("references", *PERTURBATIONS)
MIN_LEVELS = 5  # the ladders; the delay ladder has 0-3 periods, four levels, the most it names


def level_kwargs(perturbation: str, level: float) -> dict:
    """Env keyword arguments of one level of one perturbation (on the nominal plant). Level 0 of friction,
    mismatch and noise is the nominal env itself (no perturbation drawn: the same random stream)."""
    if perturbation not in PERTURBATIONS:
        raise UserError(f"unknown perturbation {perturbation!r}; known: {', '.join(PERTURBATIONS)}")
    if level == 0 and perturbation in ("friction", "mismatch", "noise"):
        return {}
    if perturbation == "friction":
        return {"friction": True, "params": {
            "coulomb_friction_nm": DEFAULT_PARAMS.coulomb_friction_nm * level,
            "viscous_friction_nm_s_per_rad": DEFAULT_PARAMS.viscous_friction_nm_s_per_rad * level}}
    if perturbation == "mismatch":
        return {"mismatch": {k: float(level) for k in SCENARIOS["mismatch"]["mismatch"]}}
    if perturbation == "noise":
        return {"sensor_noise": {k: v * level for k, v in SCENARIOS["noise"]["sensor_noise"].items()}}
    if perturbation == "delay":
        return {"action_delay_steps": int(level)}
    return {"params": {"torque_limit_nm": float(level)}}


def validate_ladders(section: Any, n_references: int, origin: str) -> LadderSection | None:
    """The suite's `ladders` section with its defaults, or None when the suite has none."""
    if section is None:
        return None
    if not isinstance(section, dict):
        raise UserError(f"{origin}: ladders must be a mapping of perturbations to levels, got {section!r}")
    for key in section:
        if key == "error_bound_deg":
            raise UserError(f"{origin}: ladders.error_bound_deg: protocol 3 scores a level by the suite's tracking "
                            "gate (the `gate` key); remove error_bound_deg")
        if key not in LADDER_KEYS:
            raise UserError(f"{origin}: ladders: unknown key {key!r}; known: {', '.join(LADDER_KEYS)}")
    out = {"references": list(range(n_references)), **section}
    refs = out["references"]
    if not isinstance(refs, list) or not refs or len(set(refs)) != len(refs):
        raise UserError(f"{origin}: ladders.references must be a list of distinct reference indices, got {refs!r}")
    for j in refs:
        check_number(j, f"{origin}: ladders.references entry", integer=True, low=0, high=n_references - 1)
    if not any(p in out for p in PERTURBATIONS):
        raise UserError(f"{origin}: ladders names no perturbation; give one of {', '.join(PERTURBATIONS)}")
    for p in PERTURBATIONS:
        if p not in out:
            continue
        levels = out[p]
        need = 4 if p == "delay" else MIN_LEVELS
        if not isinstance(levels, list) or len(levels) < need:
            raise UserError(f"{origin}: ladders.{p} must list at least {need} levels, got {levels!r}")
        for v in levels:
            check_number(v, f"{origin}: ladders.{p} entry", integer=p == "delay",
                         low=1e-3 if p == "torque_limit_nm" else 0, high=0.9 if p == "mismatch" else None)
        for v in levels:  # every level must be a valid env (e.g. a mismatch within its limit)
            from ..envs.config import EnvConfig

            try:
                EnvConfig.from_kwargs(**level_kwargs(p, v))
            except UserError as exc:
                raise UserError(f"{origin}: ladders.{p} level {v!r}: {exc}") from None
    return LadderSection(tuple(int(j) for j in refs),
                         tuple((p, tuple(out[p])) for p in PERTURBATIONS if p in out))


def ladder_tasks(suite: Suite, methods: Sequence[Method]) -> list[tuple[Method, str, float, list, list]]:
    """(method, perturbation, level, reference specs, seeds) of every ladder level: one batch each."""
    lad = suite.ladders
    if lad is None:
        return []
    refs = [suite.references[j] for j in lad.references]
    return [(m, p, level, refs, list(suite.seeds)) for m in methods if m.kind != "optimal"
            for p, levels in lad.levels for level in levels]


def ladder_batch(method: Method, perturbation: str, level: float, refs: Sequence[ReferenceSpec],
                 seeds: Sequence[int], episode_steps: int) -> list[Row]:
    """Every (reference, seed) episode of one ladder level as copies of one batch: their rows (the
    benchmark's metrics plus the perturbation and level), reference-major."""
    from .metrics import method_metrics

    episodes = method_metrics(method, refs, seeds, episode_steps, level_kwargs(perturbation, level))
    return [{"method": method.name, "perturbation": perturbation, "level": level, "reference": ref.label,
             "seed": seed, "rms_error_deg": metrics["rms_error_deg"], "total_energy_j": metrics["total_energy_j"],
             "terminated": metrics["terminated"]} for ref, seed, _, metrics in episodes]


def ladder_summary(rows: Sequence[Row]) -> dict[tuple[str, str], Any]:
    """{(method, perturbation): {"levels": [...], "rms": [...], "energy": [...], "terminations": [...],
    "passed": [the level passed: no termination, each reference's mean RMS within its gate],
    "score": fraction of levels passed}}
    (rows carry `passed`: `gate.annotate`, protocol v3's tracking gate of each reference)."""
    out: dict = {}
    for r in rows:
        key = (r["method"], r["perturbation"])
        out.setdefault(key, {}).setdefault(r["level"], []).append(r)
    summary = {}
    for key, by_level in out.items():
        levels = list(by_level)
        # a level passes like a case (gate.passes) on each of its references
        ok = [all(passes(rs) for rs in _by_reference(by_level[v]).values()) for v in levels]
        summary[key] = {"levels": levels,
                        "rms": [sum(r["rms_error_deg"] for r in by_level[v]) / len(by_level[v]) for v in levels],
                        "energy": [sum(r["total_energy_j"] for r in by_level[v]) / len(by_level[v]) for v in levels],
                        "terminations": [sum(r["terminated"] for r in by_level[v]) for v in levels],
                        "passed": ok, "score": sum(ok) / len(ok)}
    return summary


def _by_reference(rows: Sequence[Row]) -> dict[str, list[Row]]:
    out: dict[str, list[Row]] = {}
    for r in rows:
        out.setdefault(r["reference"], []).append(r)
    return out


def beats_level(mine: dict[str, Any], theirs: Sequence[dict[str, Any]], j: int) -> bool:
    """Whether the ladder summary `mine` (`ladder_summary`'s) wins its level j against each of `theirs`: it
    passes the level, and each of them fails it or spends more mean energy at no better mean RMS error."""
    return bool(mine["passed"][j]) and all(not d["passed"][j] or (mine["energy"][j] < d["energy"][j]
                                                                 and mine["rms"][j] <= d["rms"][j]) for d in theirs)


def ladder_wins(lsum: dict[tuple[str, str], Any], methods: Sequence[Method]) -> dict[tuple[str, str], list[float]]:
    """{(agent, perturbation): the levels at which the agent beats every model-based method}: it passes the
    gate at that level, and each baseline (kind "baseline") either fails it or spends more mean energy at
    no better mean RMS error. Computed from `ladder_summary`; agents or baselines without that ladder are
    skipped."""
    baselines = [m.name for m in methods if m.kind == "baseline"]
    out: dict[tuple[str, str], list[float]] = {}
    for m in methods:
        if m.kind != "agent":
            continue
        for p in PERTURBATIONS:
            mine = lsum.get((m.name, p))
            theirs = [lsum[(b, p)] for b in baselines if (b, p) in lsum]
            if mine is None or not theirs:
                continue
            out[(m.name, p)] = [level for j, level in enumerate(mine["levels"]) if beats_level(mine, theirs, j)]
    return out
