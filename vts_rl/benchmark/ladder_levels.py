"""Where a perturbation stops being trackable, from the robustness ladders, and the target measured there.

The *trackable level* of a perturbation: per model-based method (kind "baseline"), the largest ladder
level up to which every level passes (`ladders.ladder_summary`: no terminated episode, each ladder
reference's mean RMS error within its gate); the trackable level is the largest of these, with the method
that reaches it. The report's friction section states it; the `beats_at_trackable_level` target
(`targets.py`) is measured at it: under the most friction (say) that the model-based side still tracks,
does a learned agent beat a named law?
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Sequence

from .ladders import beats_level

if TYPE_CHECKING:
    from ..methods import Method
    from ..suite_spec import Target


def passing_level(summary: dict[str, Any]) -> float | None:
    """The largest ladder level up to which every level passed (None: not even the first)."""
    best = None
    for level, ok in zip(summary["levels"], summary["passed"]):
        if not ok:
            break
        best = level
    return best


def trackable_level(lsum: dict[tuple[str, str], Any], methods: Sequence[Method], perturbation: str
                    ) -> tuple[str, float | None, dict[str, float | None]] | None:
    """(the model-based method that passes to the largest level, that level, {method: its level}) of a
    perturbation's ladder; None where no model-based method ran that ladder."""
    levels = {m.name: passing_level(lsum[(m.name, perturbation)]) for m in methods
              if m.kind == "baseline" and (m.name, perturbation) in lsum}
    if not levels:
        return None
    best = max(levels, key=lambda n: -1.0 if levels[n] is None else float(levels[n] or 0.0))
    return best, levels[best], levels


def beats_at_trackable_level(target: Target, lsum: dict[tuple[str, str], Any], methods: Sequence[Method],
                             members: Sequence[str]) -> dict[str, Any]:
    """The `beats_at_trackable_level` target for one agent group: at the trackable level of
    `target.perturbation`, each member (training seed) passes the level and each of `target.against`
    fails it or spends more mean energy at no better mean RMS error (the ladders' rule for a won level).
    Met when every member beats them there: a group's claim needs every seed, not a chosen one."""
    assert target.perturbation is not None and target.against is not None
    p = target.perturbation
    found = trackable_level(lsum, methods, p)
    if found is None or found[1] is None:
        return {"met": False, "level": None, "not_evaluable": f"no model-based method passes any {p} level"
                if found else f"the suite's ladders have no {p} ladder"}
    best, level, _ = found

    def at_level(s: dict[str, Any]) -> dict[str, Any]:
        j = s["levels"].index(level)
        return {"passed": s["passed"][j], "rms_deg": s["rms"][j], "energy_j": s["energy"][j]}

    theirs = [lsum.get((name, p)) for name in target.against]
    # a method of `against` that ran no such ladder cannot be shown beaten
    against = {name: None if s is None else at_level(s) for name, s in zip(target.against, theirs)}
    ran = [s for s in theirs if s is not None]
    per_member = []
    for m in members:
        s = lsum.get((m, p))
        if s is None:
            per_member.append({"member": m, "evaluated": False, "beats": False})
            continue
        beats = len(ran) == len(theirs) and beats_level(s, ran, s["levels"].index(level))
        per_member.append({"member": m, "evaluated": True, **at_level(s), "beats": beats})
    return {"level": level, "trackable_by": best, "against_at_level": against, "members": per_member,
            "seeds_beating": sum(r["beats"] for r in per_member),
            "met": bool(per_member) and all(r["beats"] for r in per_member)}


def beats_line(who: str, r: dict[str, Any], yes: str) -> str:
    """The report's sentence for one `beats_at_trackable_level` result."""
    names = ", ".join(r["against"])
    if r.get("level") is None:
        return f"- {who}: beats {names} at the trackable {r['perturbation']} level: not met: {r['not_evaluable']}."
    theirs = "; ".join(f"{n} " + ("-" if v is None else ("passes" if v["passed"] else "fails")
                                  + f" at {v['rms_deg']:.3g} deg, {v['energy_j']:.3g} J")
                       for n, v in r["against_at_level"].items())
    mine = ", ".join(("-" if not m["evaluated"] else ("passes" if m["passed"] else "fails")
                      + f" {m['rms_deg']:.3g} deg / {m['energy_j']:.3g} J") for m in r["members"])
    return (f"- {who}: beats {names} at the trackable {r['perturbation']} level ({r['level']:g}: the largest up to "
            f"which {r['trackable_by']} passes every ladder episode) on every training seed: {yes} (beats on "
            f"{r['seeds_beating']} of {len(r['members'])} seeds; mean RMS error / energy per seed: {mine}; {theirs}).")
