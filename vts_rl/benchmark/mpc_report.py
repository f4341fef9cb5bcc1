"""The report's MPC section: solve time per control step, solver failures, and the cases MPC wins.

Numbers come from the MPC rows (`metrics.method_metrics` adds the solver summary of each episode,
measured when the episode was computed: `mpc.episodes`). "Beats the laws and the oracle" is counted per
case like protocol v3's verdicts: MPC passes the gate and spends less than (1 - tie_energy) x the energy
of every other non-MPC baseline that passes (a case where none of them passes and MPC does counts as
beaten; one where MPC fails does not).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ..methods import Method, is_mpc
from ..suite_spec import Suite
from ..typing_aliases import Row
from .cases import case_means, case_passes
from .markdown import fmt, table


def mpc_wins(rows: Sequence[Row], methods: Sequence[Method], suite: Suite) -> dict[str, dict[str, Any]]:
    """{MPC method: {scenario: (cases beaten, cases, cases passed)}} against the other baselines that are
    not MPC (the laws, the stiff spring, the oracle)."""
    others = [m.name for m in methods if m.kind == "baseline" and not is_mpc(m.name)]
    tie = suite.gate.tie_energy
    theirs = [(case_means(rows, b), case_passes(rows, b)) for b in others]
    out: dict[str, dict[str, Any]] = {}
    for m in (m for m in methods if is_mpc(m.name)):
        mine, my_pass = case_means(rows, m.name), case_passes(rows, m.name)
        per: dict[str, list[int]] = {}
        for case in mine:
            count = per.setdefault(case[0], [0, 0, 0])
            count[1] += 1
            if not my_pass.get(case):
                continue
            count[2] += 1
            rivals = [means[case][0] for means, passed in theirs if passed.get(case)]
            count[0] += all(mine[case][0] < (1.0 - tie) * e for e in rivals)
        out[m.name] = {sc: tuple(c) for sc, c in per.items()}
    return out


def md_mpc(rows: Sequence[Row], methods: Sequence[Method], suite: Suite) -> list[str]:
    """## MPC: per method and scenario, the solve time per control step and the cases it beats."""
    names = [m.name for m in methods if is_mpc(m.name)]
    if not names:
        return []
    wins = mpc_wins(rows, methods, suite)
    body = []
    for name in names:
        for sc in suite.scenarios:
            sel = [r for r in rows if r["method"] == name and r["scenario"] == sc]
            if not sel:
                continue
            beaten, cases, passed = wins[name].get(sc, (0, 0, 0))
            body.append([name, sc, len(sel), fmt(float(np.median([r["solve_time_median_ms"] for r in sel]))),
                         fmt(max(r["solve_time_p99_ms"] for r in sel)), fmt(max(r["solve_time_max_ms"] for r in sel)),
                         f"{np.median([r['solver_iterations_median'] for r in sel]):.0f}",
                         sum(r["solver_not_converged_steps"] for r in sel),
                         sum(r["solver_fallback_steps"] for r in sel),
                         f"{passed} / {cases}", f"{beaten} / {cases}"])
    header = ["method", "scenario", "episodes", "solve time per step, median [ms]",
              "99th percentile [ms] (worst episode)", "max [ms]", "iterations (median)", "steps not converged",
              "fallback steps", "cases passed", "beats the laws and the oracle"]
    return ["", "## MPC", "",
            "Receding-horizon MPC (`vts_rl/mpc`, docs/baselines.md): solve time per control step as measured when "
            "each episode was computed (wall clock, one process; the median is the median over episodes of each "
            "episode's median, the 99th percentile the worst episode's), FATROP's iterations, steps where the "
            "solver did not converge (its iterate applied) or failed (the previous plan applied). A case is "
            "beaten when MPC passes the gate and spends less than (1 - tie_energy) x every law's and the "
            "oracle's energy that pass.", "", table(header, body)]
