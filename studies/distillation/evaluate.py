"""A distilled agent against its teacher and the laws on validation references (never a test reference).

Validation references: fresh draws from the `broad_band` training family (the seed of
studies/preview_horizon, used by no training config or suite), nominal plant, seed 0, 10 s episodes.
Per method: RMS tracking error [deg], total energy [J], terminated episodes, and whether the method
passes each episode's tracking gate (protocol v3: RMS within min(10 % of the reference's RMS, 1 deg)).

    python studies/distillation/evaluate.py runs/bc_vts_mpc --teacher mpc_h0.25 [--references 12]

`--torque-rate W`: the teacher is the MPC baseline with its torque-rate weight set to W [J/Nm^2] (a
distillation config's `teacher_settings: {torque_rate_weight_j_per_nm2: W}`), run in the full task.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import yaml

VALIDATION_SEED = 20261221


def validation_set(n: int) -> tuple[list, list[float]]:
    """The first n validation references (broad_band draws of VALIDATION_SEED) and each one's tracking
    gate [deg] over 10 s."""
    from vts_rl.benchmark.gate import gate_deg, reference_rms_deg
    from vts_rl.benchmark.split import draw_iid_references
    from vts_rl.envs import SCENARIOS
    from vts_rl.suite_spec import Gate, ReferenceSpec

    family = SCENARIOS["broad_band"]["reference_family"]
    refs = [ReferenceSpec(s, s["name"]) for s in draw_iid_references(family, n, VALIDATION_SEED)]
    return refs, [gate_deg(Gate(), reference_rms_deg(r.as_dict(), 1000)) for r in refs]


def rate_overrides(torque_rate: float, hold_cost: float = 0.0, hold_window: float = 0.0) -> dict:
    """The `MPCSettings` overrides of a study's `--torque-rate W` [J/Nm^2], `--hold-cost S` [s] and
    `--hold-window S` [s] (none at 0: the baseline's own)."""
    return {**({"torque_rate_weight_j_per_nm2": torque_rate} if torque_rate else {}),
            **({"hold_cost_s": hold_cost} if hold_cost else {}),
            **({"hold_window_s": hold_window} if hold_window else {})}


def rated_teacher(name: str, torque_rate: float, hold_cost: float = 0.0, hold_window: float = 0.0) -> tuple[str, dict]:
    """An MPC teacher's label and its `rate_overrides`."""
    label = name + (f" + torque rate {torque_rate:g} J/Nm^2" if torque_rate else "") + (
        f" + hold cost {hold_cost:g} s" if hold_cost else "") + (f" over {hold_window:g} s" if hold_window else "")
    return label, rate_overrides(torque_rate, hold_cost, hold_window)


def episode_record(result: list, gates: list[float]) -> dict:
    """Per validation episode of `batch_metrics`' result: RMS error [deg], energy [J], terminated, and
    whether it passes its gate (within it, not terminated)."""
    rms = [m["rms_error_deg"] for *_, m in result]
    term = [m["terminated"] for *_, m in result]
    return {"rms_error_deg": rms, "energy_j": [m["total_energy_j"] for *_, m in result], "terminated": term,
            "passed": [not t and r <= g for r, g, t in zip(rms, gates, term)]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("agents", nargs="+")
    ap.add_argument("--teacher", required=True)
    ap.add_argument("--torque-rate", type=float, default=0.0,
                    help="the MPC teacher's torque_rate_weight_j_per_nm2 (default: the baseline's)")
    ap.add_argument("--references", type=int, default=12)
    ap.add_argument("--out", default=None, help="results JSON")
    args = ap.parse_args(argv)

    import vts_rl  # noqa: F401
    from vts_rl.agents import load_agent
    from vts_rl.benchmark.metrics import batch_metrics, method_metrics
    from vts_rl.methods import BASELINES, Method, is_mpc

    refs, gates = validation_set(args.references)
    env_id = "vts_rl/VTS-v0" if is_mpc(args.teacher) else "vts_rl/VTSStiffness-v0"
    rows = {}
    teacher, overrides = rated_teacher(args.teacher, args.torque_rate)
    if overrides:  # not a baseline by name: the MPC with those settings, in the full task
        from vts_rl.distill.teachers import mpc_teacher

        rows[teacher] = batch_metrics(env_id, refs, [0], lambda env: mpc_teacher(args.teacher, env, **overrides),
                                      1000, {})
    for name in dict.fromkeys(([] if overrides else [args.teacher]) + ["antiresonance", "oracle"]):
        method = Method(name, "baseline", env_id, BASELINES[name][1])
        rows[name] = method_metrics(method, refs, [0], 1000, {})
    for path in args.agents:
        agent = load_agent(path)
        config = yaml.safe_load((Path(path) / "config.yaml").read_text())
        # the agent's own observation and action interface: its preview and residual-range arguments (the
        # plant and the references are the validation's)
        preview = {k: v for k, v in config.get("env_kwargs", {}).items() if k.startswith(("preview_", "residual_"))}
        rows[Path(path).name] = batch_metrics(agent.env_id, refs, [0], lambda env, a=agent: a.batch_policy(), 1000,
                                              preview)
    out = {"teacher": teacher, "validation_seed": VALIDATION_SEED, "references": [r.label for r in refs],
           "gate_deg": gates, "methods": {}}
    for name, result in rows.items():
        out["methods"][name] = rec = episode_record(result, gates)
        print(f"{name:24} passes {sum(rec['passed']):2d}/{len(refs)}, terminated {sum(rec['terminated'])}, RMS median "
              f"{np.median(rec['rms_error_deg']):.3f} deg, energy median {np.median(rec['energy_j']):.2f} J",
              file=sys.stderr)
    if args.out:
        Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
