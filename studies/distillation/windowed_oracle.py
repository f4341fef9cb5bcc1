"""What a causal stiffness law reaches against the oracle when it knows a window of the reference: the best
constant stiffness for [t - past, t + ahead] (least motion energy of exact tracking, as the oracle computes
for the whole episode: `analysis.reference_motion_energy`'s integrand on a 0.25 Nm/rad grid), commanded
at every step under the feedback-linearization torque (vts_rl/VTSStiffness-v0), on evaluate.py's
validation references (broad_band draws, nominal plant, seed 0, 10 s).

Also the antiresonance law of the frequency the reference will have `ahead` seconds later (the bearing's
rate limit makes a stiffness change take time: does starting it early help under that torque?).

Why: the stiffness task's oracle is not causal (it knows the whole episode), and the oracle-teacher pilot
found its label half determined by what a 0.1 s preview shows. This asks how much of the reference a law
must know to match it, and whether the 0.5 s preview of the v1 observation would be enough.

    cd studies/distillation && python windowed_oracle.py --out results_windowed_oracle.json
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from evaluate import episode_record, validation_set

AHEAD_S = (0.1, 0.25, 0.5)  # the antiresonance law's look-ahead [s]
WINDOWS = ((0.5, 0.0), (0.5, 0.5), (1.0, 1.0), (2.0, 2.0), (0.5, 2.0), (0.5, 10.0))  # (ahead, past) [s]
PERIOD_S, DT_S, DURATION_S = 0.01, 1e-3, 10.0


def schedule(reference, ahead_s: float, past_s: float, params, grid: np.ndarray) -> np.ndarray:
    """(steps + 1,) stiffness [Nm/rad]: at each control step the grid value of least exact-tracking motion
    energy over the window (cumulative energies per grid value, so each window is one subtraction)."""
    from vts_rl import analysis

    n = int(round((DURATION_S + ahead_s) / DT_S))
    cum = np.zeros((len(grid), n + 1))
    for i in range(0, len(grid), 100):
        power = analysis.reference_motion_power(reference, grid[i:i + 100], DURATION_S + ahead_s, params, dt_s=DT_S)
        cum[i:i + 100, 1:] = np.cumsum(power, axis=1) * ((DURATION_S + ahead_s) / n)
    steps = int(round(DURATION_S / PERIOD_S))
    out = np.empty(steps + 1)
    for j in range(steps + 1):
        t = j * PERIOD_S
        a, b = int(round(max(t - past_s, 0.0) / DT_S)), int(round((t + ahead_s) / DT_S))
        out[j] = grid[int(np.argmin(cum[:, b] - cum[:, a]))]
    return out


class WindowedOracle:
    """A stiffness policy (`baselines.command_stiffness`'s needs_reference kind) commanding `schedule`."""

    needs_reference = True

    def __init__(self, ahead_s: float, past_s: float, params, grid: np.ndarray) -> None:
        self.ahead_s, self.past_s, self.params, self.grid = ahead_s, past_s, params, grid
        self._schedules: dict = {}

    def __call__(self, time_s, freq_hz, params, references=(), duration_s=DURATION_S, friction=False):
        out = []
        for t, ref in zip(np.ravel(time_s), references):
            if ref not in self._schedules:
                self._schedules[ref] = schedule(ref, self.ahead_s, self.past_s, self.params, self.grid)
            ks = self._schedules[ref]
            out.append(ks[min(int(round(t / PERIOD_S)), len(ks) - 1)])
        return np.asarray(out).reshape(np.shape(time_s))


class AntiresonanceAhead:
    """The antiresonance law (eq. 14) at the reference's dominant frequency `ahead_s` later."""

    needs_reference = True

    def __init__(self, ahead_s: float) -> None:
        self.ahead_s = ahead_s

    def __call__(self, time_s, freq_hz, params, references=(), duration_s=DURATION_S, friction=False):
        from vts_rl import analysis
        from vts_rl.reference_packing import R_FREQ

        f = np.array([ref.sample(np.array([t + self.ahead_s]))[0, R_FREQ]
                      for t, ref in zip(np.ravel(time_s), references)])
        return analysis.clamp_stiffness(analysis.antiresonance_stiffness(f, params), params).reshape(np.shape(time_s))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--references", type=int, default=12)
    ap.add_argument("--out", default=None, help="results JSON")
    args = ap.parse_args(argv)

    from vts_rl.baselines import FeedbackLinearizationPolicy
    from vts_rl.benchmark.metrics import batch_metrics
    from vts_rl.params import VTSParams

    params = VTSParams()
    grid = np.linspace(params.stiffness_min_nm_per_rad, params.stiffness_max_nm_per_rad, 1201)
    refs, gates = validation_set(args.references)
    laws = {"antiresonance": "antiresonance", "oracle": "oracle"}
    laws.update({f"ahead {a:g} s, past {p:g} s": WindowedOracle(a, p, params, grid) for a, p in WINDOWS})
    laws.update({f"antiresonance of the frequency {a:g} s ahead": AntiresonanceAhead(a) for a in AHEAD_S})
    records = {}
    for name, law in laws.items():
        result = batch_metrics("vts_rl/VTSStiffness-v0", refs, [0],
                               lambda env, s=law: FeedbackLinearizationPolicy(env, stiffness=s), 1000, {})
        records[name] = episode_record(result, gates)
    oracle = np.array(records["oracle"]["energy_j"])
    out = {"references": [r.label for r in refs], "gate_deg": gates, "methods": records}
    print("| law | passes the gate | energy, median [J] | energy / oracle's, geometric mean | lower than the oracle "
          "and passing | energy per reference [J] |", file=sys.stderr)
    for name, rec in records.items():
        energy = np.array(rec["energy_j"])
        rec["energy_over_oracle_geometric_mean"] = ratio = float(np.exp(np.mean(np.log(energy / oracle))))
        wins = int(np.sum((energy < oracle * (1 - 1e-3)) & np.array(rec["passed"])))
        print(f"| {name} | {sum(rec['passed'])} / {len(refs)} | {np.median(energy):.2f} | {ratio:.3f} | {wins} | "
              + ", ".join(f"{e:.1f}" for e in energy) + " |", file=sys.stderr)
    if args.out:
        Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
