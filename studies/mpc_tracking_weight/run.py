"""The MPC's tracking weight against the gate, on validation references (never a test reference).

The shipped MPC baselines weigh the squared tracking error by 1e5 W/rad^2 and track 3-5x tighter than
protocol v3's gate asks (docs/baselines.md), paying energy for it. This runs `mpc_h0.25`'s settings with
other weights on fresh `broad_band` draws (studies/distillation's validation seed 20261221, used by no
training config or suite), nominal plant, seed 0, 10 s, beside the laws and the oracle, and prints per
weight: references passing the gate, median RMS error, and on how many references MPC beats every law and
the oracle (passes, and spends less than 0.99x the energy of each of them that passes).

Rule fixed before running: the weight to propose is the one that beats them on the most references while
passing the gate on all of them (ties: the larger weight, the safer tracking).

    python studies/mpc_tracking_weight/run.py --weights 1e5 3e4 1e4 --out studies/mpc_tracking_weight/results.json
"""

from __future__ import annotations

import argparse
import json

import numpy as np

VALIDATION_SEED = 20261221


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--weights", type=float, nargs="+", default=[1e5, 3e4, 1e4])
    ap.add_argument("--horizon-s", type=float, default=0.25)
    ap.add_argument("--references", type=int, default=12)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)

    from vts_rl.benchmark.gate import gate_deg, reference_rms_deg
    from vts_rl.benchmark.metrics import batch_metrics, method_metrics
    from vts_rl.benchmark.split import draw_iid_references
    from vts_rl.envs import SCENARIOS
    from vts_rl.methods import BASELINES, Method
    from vts_rl.mpc import MPCPolicy, MPCSettings
    from vts_rl.suite_spec import Gate, ReferenceSpec

    family = SCENARIOS["broad_band"]["reference_family"]
    refs = [ReferenceSpec(s, s["name"]) for s in draw_iid_references(family, args.references, VALIDATION_SEED)]
    gates = np.array([gate_deg(Gate(), reference_rms_deg(r.as_dict(), 1000)) for r in refs])
    env_id = "vts_rl/VTS-v0"

    def summary(results):
        rms = np.array([m["rms_error_deg"] for *_, m in results])
        energy = np.array([m["total_energy_j"] for *_, m in results])
        term = np.array([bool(m["terminated"]) for *_, m in results])
        return {"rms_error_deg": rms.tolist(), "energy_j": energy.tolist(), "terminated": term.tolist(),
                "passed": ((rms <= gates) & ~term).tolist()}

    out = {"validation_seed": VALIDATION_SEED, "references": [r.label for r in refs], "gate_deg": gates.tolist(),
           "laws": {}, "mpc": {}}
    for name in ("antiresonance", "second_mode", "stiff", "oracle"):
        out["laws"][name] = summary(method_metrics(Method(name, "baseline", env_id, BASELINES[name][1]), refs, [0],
                                                   1000, {}))
    for w in args.weights:
        settings = MPCSettings(horizon_s=args.horizon_s, tracking_weight_w_per_rad2=w)
        policies = []

        def make(env, s=settings):
            policies.append(MPCPolicy(env, s))
            return policies[-1]

        res = summary(batch_metrics(env_id, refs, [0], make, 1000, {}))
        records = policies[0].mpc.records()
        times = 1e3 * np.concatenate([rec["solve_time_s"] for rec in records.values()])
        iters = np.concatenate([rec["iterations"] for rec in records.values()])
        # wall times as measured here (beside whatever else ran: benchmarks/bench_mpc.py measures quietly)
        res["solve_time_ms"] = {"median": float(np.median(times)), "p99": float(np.percentile(times, 99)),
                                "at_iteration_limit": float(np.mean(iters >= settings.max_iter))}
        beats = []
        for j in range(len(refs)):
            rivals = [v["energy_j"][j] for v in out["laws"].values() if v["passed"][j]]
            beats.append(bool(res["passed"][j] and all(res["energy_j"][j] < 0.99 * e for e in rivals)))
        res["beats_laws_and_oracle"] = beats
        out["mpc"][f"{w:g}"] = res
        print(f"weight {w:g} W/rad^2: passes {sum(res['passed'])}/{len(refs)}, RMS median "
              f"{np.median(res['rms_error_deg']):.3f} deg, beats the laws and the oracle on {sum(beats)}; solve time "
              f"median {res['solve_time_ms']['median']:.1f} ms, p99 {res['solve_time_ms']['p99']:.0f} ms", flush=True)
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
