"""How far ahead must a policy see? The preview default of the v1 env ids, chosen by measurement.

For each preview (horizon [s], samples) a stiffness-task student is distilled (behaviour cloning +
DAgger, `vts_rl.distill`) from the oracle teacher (best constant stiffness for the episode's whole
reference, by inverse dynamics), on the `broad_band` training family. The oracle's stiffness depends
on the whole reference; what a student can infer of it from the observation grows with what it sees
ahead. Each student is then run on validation references: fresh draws from the same family (a seed no
training or suite uses; never a benchmark test reference), and its energy is compared with the
teacher's on the same episodes. The rule, fixed before running: the default is the shortest preview
whose median energy ratio to the teacher is within 1 % of the best preview's.

    python studies/preview_horizon/run.py [--steps-per-round 100000] [--out studies/preview_horizon/results.json]

Runs go to studies/preview_horizon/runs/ (not shipped); the results JSON is.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

HERE = Path(__file__).resolve().parent
VALIDATION_SEED = 20261221  # draws of the validation references (no training config or suite uses it)
PREVIEWS = [(0.1, 5), (0.25, 5), (0.5, 10), (1.0, 10), (2.0, 20)]  # (horizon [s], samples); (0.1, 5) is v0's
FAMILY_SCENARIO = "broad_band"


def student_config(horizon_s: float, samples: int) -> dict:
    return {"env_id": "vts_rl/VTSStiffness-v0",
            "env_kwargs": {"scenario": FAMILY_SCENARIO, "reward_shape": "log", "preview_steps": samples,
                           "preview_horizon_s": horizon_s},
            "algo": "ppo", "n_envs": 16, "total_timesteps": 1_000_000, "seed": 0,
            "normalize": {"norm_obs": True, "norm_reward": True}, "torch_threads": 1,
            "model_kwargs": {"policy": "MlpPolicy", "learning_rate": 0.0003, "n_steps": 256, "batch_size": 512,
                             "policy_kwargs": {"net_arch": [128, 128], "activation_fn": "tanh",
                                               "log_std_init": -2.0},
                             "temporal_smoothness": 1.0}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps-per-round", type=int, default=40_000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--validation", type=int, default=40, help="validation references")
    ap.add_argument("--out", default=str(HERE / "results.json"))
    ap.add_argument("--runs", default=str(HERE / "runs"))
    args = ap.parse_args(argv)

    import vts_rl  # noqa: F401
    from vts_rl.agents import load_agent
    from vts_rl.benchmark.metrics import batch_metrics
    from vts_rl.benchmark.split import draw_iid_references
    from vts_rl.distill import distill, load_distill_config
    from vts_rl.envs import SCENARIOS
    from vts_rl.methods import Method, BASELINES
    from vts_rl.suite_spec import ReferenceSpec

    family = SCENARIOS[FAMILY_SCENARIO]["reference_family"]
    refs = [ReferenceSpec(s, s["name"]) for s in draw_iid_references(family, args.validation, VALIDATION_SEED)]
    seeds = [0]
    steps = 1000
    teacher = Method("oracle", "baseline", "vts_rl/VTSStiffness-v0", BASELINES["oracle"][1])
    base = {m: batch_metrics("vts_rl/VTSStiffness-v0", refs, seeds, Method(m, "baseline", "vts_rl/VTSStiffness-v0",
                                                                          BASELINES[m][1]).batch_policy, steps, {})
            for m in ("oracle", "antiresonance", "stiff")}
    teacher_energy = np.array([m["total_energy_j"] for *_, m in base["oracle"]])
    out = {"validation_seed": VALIDATION_SEED, "validation_references": [r.label for r in refs],
           "family": family, "teacher": "oracle", "rounds": args.rounds, "steps_per_round": args.steps_per_round,
           "baselines": {m: {"energy_j": [m_["total_energy_j"] for *_, m_ in rows],
                             "rms_error_deg": [m_["rms_error_deg"] for *_, m_ in rows]}
                         for m, rows in base.items()},
           "previews": []}
    runs = Path(args.runs)
    runs.mkdir(parents=True, exist_ok=True)
    for horizon, samples in PREVIEWS:
        name = f"h{horizon:g}_n{samples}"
        run = runs / name
        if not run.exists():
            with tempfile.TemporaryDirectory() as tmp:
                (Path(tmp) / "student.yaml").write_text(yaml.safe_dump(student_config(horizon, samples)))
                # teacher only, then halving, the last two rounds the student alone
                beta = [1.0] + [0.5 ** r for r in range(1, args.rounds - 2)] + [0.0, 0.0][:max(0, args.rounds - 1)]
                beta = beta[:args.rounds]
                (Path(tmp) / "distill.yaml").write_text(yaml.safe_dump({
                    "student": "student.yaml", "teacher": "oracle", "rounds": args.rounds,
                    "steps_per_round": args.steps_per_round, "beta": beta,
                    "fit": {"epochs": 10, "batch_size": 1024, "learning_rate": 0.001}, "seed": 0}))
                distill(load_distill_config(Path(tmp) / "distill.yaml"), run,
                        command=["python", "studies/preview_horizon/run.py", *sys.argv[1:]])
        agent = load_agent(run, name=name)
        kwargs = student_config(horizon, samples)["env_kwargs"]
        env_kwargs = {"preview_steps": kwargs["preview_steps"], "preview_horizon_s": kwargs["preview_horizon_s"]}
        rows = batch_metrics("vts_rl/VTSStiffness-v0", refs, seeds, lambda env: agent.batch_policy(), steps, env_kwargs)
        energy = np.array([m["total_energy_j"] for *_, m in rows])
        ratio = energy / teacher_energy
        rounds = json.loads((run / "distill.json").read_text())["rounds"]
        entry = {"horizon_s": horizon, "samples": samples, "energy_j": energy.tolist(),
                 "rms_error_deg": [m["rms_error_deg"] for *_, m in rows],
                 "terminated": int(sum(m["terminated"] for *_, m in rows)),
                 # how much the student's stiffness moves after the first 2 s (the teacher's is constant)
                 "stiffness_std_nm_per_rad_median": float(np.median([np.std(ep.info["stiffness_nm_per_rad"][200:])
                                                                     for _, _, ep, _ in rows])),
                 "ratio_to_teacher_median": float(np.median(ratio)),
                 "ratio_to_teacher_geomean": float(np.exp(np.mean(np.log(ratio)))),
                 "ratio_to_teacher_p90": float(np.percentile(ratio, 90)),
                 "distill_rounds": rounds}
        out["previews"].append(entry)
        print(f"{name}: energy / teacher median {entry['ratio_to_teacher_median']:.3f}, geomean "
              f"{entry['ratio_to_teacher_geomean']:.3f}, p90 {entry['ratio_to_teacher_p90']:.3f}, terminated "
              f"{entry['terminated']}, stiffness std {entry['stiffness_std_nm_per_rad_median']:.1f} Nm/rad",
              flush=True)
    best = min(p["ratio_to_teacher_median"] for p in out["previews"])
    chosen = next(p for p in sorted(out["previews"], key=lambda p: p["horizon_s"])
                  if p["ratio_to_teacher_median"] <= best * 1.01)
    out["rule"] = "shortest preview whose median energy ratio to the teacher is within 1 % of the best"
    out["chosen"] = {"horizon_s": chosen["horizon_s"], "samples": chosen["samples"]}
    tmp_out = Path(args.out).with_suffix(".json.tmp")
    tmp_out.write_text(json.dumps(out, indent=1) + "\n")
    tmp_out.replace(args.out)
    print(f"chosen: {chosen['horizon_s']} s, {chosen['samples']} samples")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
