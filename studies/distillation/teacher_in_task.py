"""The MPC teacher in each student's task, before any student learns: does its advice control well there?

`vts_rl.distill.teachers` turns the MPC's torque and stiffness into the actions of the full, residual and
stiffness tasks. Run in each (the teacher executing every step, as DAgger's round 0 does), on the
validation references of evaluate.py (broad_band draws, seed 20261221, nominal plant, seed 0, 10 s),
beside the laws; residual task both with its default ranges (+-20 Nm, +-50 Nm/rad around the law) and
with ranges that cover the actuator (+-40 Nm, +-300 Nm/rad).

    cd studies/distillation && python teacher_in_task.py --teacher mpc_h0.25_w1e4 --out results_teacher_in_task.json

`--torque-rate W` adds the MPC's torque-rate term (W [J/Nm^2] per squared change of torque between periods)
to the teacher: a smoother torque for a student to learn (`mpc_label_fit.py`); `--hold-cost S` its terminal
cost on the stiffness it ends the horizon with (`mpc.MPCSettings.hold_cost_s`).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from evaluate import VALIDATION_SEED, episode_record, rated_teacher, validation_set

WIDE = {"residual_stiffness_nm_per_rad": 300.0, "residual_torque_nm": 40.0}
TASKS = (("full", "vts_rl/VTS-v0", {}), ("residual", "vts_rl/VTSResidual-v0", {}),
         ("residual, wide ranges", "vts_rl/VTSResidual-v0", WIDE), ("stiffness", "vts_rl/VTSStiffness-v0", {}))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--teacher", default="mpc_h0.25_w1e4")
    ap.add_argument("--torque-rate", type=float, default=0.0,
                    help="the teacher's torque_rate_weight_j_per_nm2 (`mpc.MPCSettings`; default: the baseline's, off)")
    ap.add_argument("--hold-cost", type=float, default=0.0,
                    help="the teacher's hold_cost_s (`mpc.MPCSettings`: the terminal stiffness priced over that many "
                         "seconds; default: off)")
    ap.add_argument("--hold-window", type=float, default=0.0,
                    help="the teacher's hold_window_s (how far the hold term previews; default: the horizon)")
    ap.add_argument("--tasks", nargs="+", default=[t[0] for t in TASKS], choices=[t[0] for t in TASKS])
    ap.add_argument("--references", type=int, default=12)
    ap.add_argument("--out", default=None, help="results JSON")
    args = ap.parse_args(argv)

    import vts_rl  # noqa: F401
    from vts_rl.benchmark.metrics import batch_metrics, method_metrics
    from vts_rl.distill.teachers import mpc_teacher
    from vts_rl.methods import BASELINES, Method

    refs, gates = validation_set(args.references)
    rows = {name: method_metrics(Method(name, "baseline", "vts_rl/VTSStiffness-v0", BASELINES[name][1]), refs, [0],
                                 1000, {}) for name in ("antiresonance", "oracle")}
    seconds = {}
    teacher, overrides = rated_teacher(args.teacher, args.torque_rate, args.hold_cost, args.hold_window)
    for task, env_id, kwargs in (t for t in TASKS if t[0] in args.tasks):
        started = time.perf_counter()
        rows[f"{teacher} in the {task} task"] = batch_metrics(
            env_id, refs, [0], lambda env: mpc_teacher(args.teacher, env, **overrides), 1000, kwargs)
        seconds[task] = time.perf_counter() - started
    oracle = np.array([m["total_energy_j"] for *_, m in rows["oracle"]])
    out = {"teacher": teacher, "validation_seed": VALIDATION_SEED, "references": [r.label for r in refs],
           "gate_deg": gates, "wall_s": seconds, "methods": {}}
    for name, result in rows.items():
        rec = episode_record(result, gates)
        ratio = float(np.exp(np.mean(np.log(np.array(rec["energy_j"]) / oracle))))
        rec["energy_over_oracle_geometric_mean"] = ratio
        out["methods"][name] = rec
        print(f"| {name} | {sum(rec['passed'])} / {len(refs)} | {sum(rec['terminated'])} | "
              f"{np.median(rec['rms_error_deg']):.3f} | {np.median(rec['energy_j']):.2f} | {ratio:.2f} |",
              file=sys.stderr)
    if args.out:
        Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
