"""The report's optimal-control sections: the optimum's points that methods are placed against (protocol
v3, `verdicts.py`), the optimizer's own checks (convergence, replay agreement, solve times) and its
energy-vs-error fronts."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ..optimal.front import RMS_MATCH_REL
from ..typing_aliases import Row
from .markdown import fmt, table

if TYPE_CHECKING:
    pass

RELATIVE_FLOOR_J = 1e-3  # replay agreement of optima below this is stated in J, not relative


def optimal_checks(records: Sequence[dict[str, Any]]) -> list[str]:
    """Lines on the optimal method's own solves: convergence, replay agreement, solve times."""
    if not records:
        return []
    conv = [r for r in records if r["converged"]]
    # the agreement is the converged solves' (a stopped iterate may violate the dynamics: its replay is what the
    # env runs and what the report uses, not a check of the optimizer)
    diff = [abs(r["replay_energy_j"] - r["optimizer_energy_j"]) for r in conv]
    # a relative difference means nothing where the optimum is ~0 J (a free resonance): those get an absolute one
    rel = [d / r["optimizer_energy_j"] for d, r in zip(diff, conv) if r["optimizer_energy_j"] >= RELATIVE_FLOOR_J]
    tiny = [d for d, r in zip(diff, conv) if r["optimizer_energy_j"] < RELATIVE_FLOOR_J]
    parts = [f"within {100 * max(rel):.2g} % (largest relative difference)"] if rel else []
    if tiny:
        parts.append(f"{len(tiny)} optim{'um' if len(tiny) == 1 else 'a'} below {RELATIVE_FLOOR_J * 1e3:g} mJ "
                     f"within {max(tiny):.2g} J")
    agreement = "; ".join(parts) or "(no converged solve)"
    times = [r["solve_time_s"] for r in records]
    # a problem whose replay terminates (the plant cannot follow the reference at all) has no point to converge
    # to; the convergence rate of the points that can be on a front is counted without them, and said so
    running = [r for r in records if not r["replay_terminated"]]
    running_conv = sum(bool(r["converged"]) for r in running)
    lines = [f"{len(conv)} of {len(records)} solves converged (the solver's `Solve_Succeeded` / `Converged` or "
             "acceptable level from at least one start); of the "
             f"{len(running)} whose replay runs its episode to the end, {running_conv} "
             f"({100 * running_conv / max(1, len(running)):.1f} %). The rest are listed below and their rows are "
             "the last iterate's replay (a trajectory the env runs: an upper bound at the error it reaches, unless "
             "it terminated).",
             f"Replayed open loop in the env, the converged solves' energy agrees with the optimizer's {agreement}; "
             f"RMS error at most {fmt(max(r['replay_rms_error_deg'] for r in records))} deg over all solves; "
             f"{sum(bool(r['replay_terminated']) for r in records)} replays terminated early (no point of a front).",
             f"Solve time per case (all starts): median {np.median(times):.0f} s, 99th percentile "
             f"{np.percentile(times, 99):.0f} s, max {max(times):.0f} s."]
    for r in records:
        if not r["converged"]:
            lines.append(f"not converged: {r['purpose']} {r['scenario']} / {r['reference']} / seed {r['seed']}: "
                         f"{r['solver_status']}")
    for r in records:
        energy, _, _, tighter = reported_point(r)
        if tighter is not None:
            lines.append(f"a tighter bound's solve found less energy: {r['purpose']} {r['scenario']} / {r['reference']}"
                         f" / seed {r['seed']} at RMS <= {r['tolerance_rms_deg']:g} deg: own solve "
                         f"{fmt(r['replay_energy_j'])} J, the RMS <= {tighter:g} deg solve {fmt(energy)} J (reported)")
    return lines


def reported_point(record: dict[str, Any]) -> tuple[float, float, bool, float | None]:
    """(energy [J], RMS error [deg], converged, bound [deg] of the tighter solve it came from or None) of
    what the report shows for an optimal record: its own solve's replay, or a tighter bound's solve on
    the same episode where that found less energy (`optimal.batch.least_energy_found`)."""
    better = record.get("reported")
    if better is None:
        return record["replay_energy_j"], record["replay_rms_error_deg"], record["converged"], None
    return better["replay_energy_j"], better["replay_rms_error_deg"], better["converged"], better["from_rms_deg"]


def reported_terminated(record: dict[str, Any]) -> bool:
    """Whether the replay of what the report shows for an optimal record (its own solve or the tighter one
    `reported_point` names) terminated: such a trajectory is no point of a front."""
    return bool(record.get("reported", record).get("replay_terminated", record.get("replay_terminated")))


def optimum_points(rows: Sequence[Row], fronts: Sequence[dict[str, Any]] = ()) -> dict:
    """{(scenario, reference, seed): [(RMS [deg], energy [J])]}: the optimal method's episode rows and its
    front solves (as the report shows them: `reported_point`), replayed in the env without terminating;
    what `verdicts.verdicts` places each method against at its own error."""
    out: dict = {}
    for r in rows:
        if r["kind"] == "optimal" and not r["terminated"]:
            out.setdefault((r["scenario"], r["reference"], r["seed"]), []).append(
                (r["rms_error_deg"], r["total_energy_j"]))
    for f in fronts:
        energy, rms, _, _ = reported_point(f)
        if not reported_terminated(f):
            out.setdefault((f["scenario"], f["reference"], f["seed"]), []).append((rms, energy))
    return out


def front_records(fronts: Sequence[dict[str, Any]], episodes: Sequence[dict[str, Any]], scenario: str,
                  seed: int) -> list[dict[str, Any]]:
    """The front's points: the front solves and the episode solve of the same scenario and seed (a point
    at the tolerance baseline's own error)."""
    return [*fronts, *(e for e in episodes if e["scenario"] == scenario and e["seed"] == seed
                       and e["reference"] in {f["reference"] for f in fronts})]


def _front_cell(record: dict[str, Any]) -> str:
    energy, rms, converged, tighter = reported_point(record)
    notes = [] if converged else ["not converged"]
    if rms > record["tolerance_rms_deg"] * (1 + RMS_MATCH_REL):  # a stopped iterate that misses its bound: where it is
        notes.append(f"at {fmt(rms)} deg")
    if reported_terminated(record):
        notes.append("replay terminated: no point of the front")
    if tighter is not None:
        notes.append(f"the RMS <= {tighter:g} deg solve")
    return fmt(energy) + (f" ({'; '.join(notes)})" if notes else "")


def md_fronts(fronts: Sequence[dict[str, Any]], episodes: Sequence[dict[str, Any]], scenario: str,
              seed: int) -> list[str]:
    """The optimizer's least energy at each RMS-error bound, per reference, beside the episode's own
    solve at the tolerance baseline's error."""
    if not fronts:
        return []
    md = ["", f"## The optimizer's energy-vs-error front (scenario `{scenario}`, seed {seed}, "
          "episode start): least energy [J] found at each RMS-error bound, replayed in the env", "",
          "A trajectory that meets a bound meets every looser one: each cell is the least energy of the solves "
          "of that episode at that bound or a tighter one (named where a tighter solve gave it).", ""]
    bounds = sorted({f["tolerance_rms_deg"] for f in fronts})
    body = []
    for ref in dict.fromkeys(f["reference"] for f in fronts):
        own = [e for e in episodes if e["reference"] == ref and e["scenario"] == scenario and e["seed"] == seed]
        cells = [ref, f"{_front_cell(own[0])} at RMS <= {own[0]['tolerance_rms_deg']:g} deg" if own else "-"]
        for b in bounds:
            f = [x for x in fronts if x["reference"] == ref and x["tolerance_rms_deg"] == b][0]
            cells.append(_front_cell(f))
        body.append(cells)
    md.append(table(["reference", "the episode (the tolerance baseline's error)"]
                    + [f"RMS <= {b:g} deg" for b in bounds], body))
    return md
