"""Solve time per control step of the MPC baselines, on a quiet machine and with one busy core.

    python benchmarks/bench_mpc.py                      # mpc_h0.25, mpc_h0.5, mpc_h1; quiet, then one busy core
    python benchmarks/bench_mpc.py --methods mpc_h0.25 --steps 300 --no-busy

Per method: one live episode (the 2 Hz, 10 deg sine of the main suite, nominal plant, seed 0, the first
`--steps` steps) in one process with one thread each for numba and BLAS; the wall time of each
control step's solve (`MPCController.records`: median, 99th percentile, max), FATROP's iterations,
and the steps not converged. The reference in the same run is the feedback-linearization baseline's
whole control step (law and torque, `ControllerPolicy.predict`) on the same episode: the printout gives
the ratio of medians beside the absolute numbers. "One busy core": a second process spins on the other
core for the whole measurement (what a user's training or IPOPT run beside it does). The generated C of
each horizon is built before timing (once per machine, cached). Writes the rows to benchmarks/results/bench_mpc.json
(or --json PATH).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import time

for _key in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_key, "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import vts_rl  # noqa: E402,F401
from vts_rl.baselines import FeedbackLinearizationPolicy  # noqa: E402
from vts_rl.evaluation import run_episode  # noqa: E402
from vts_rl.methods import MPC_METHODS  # noqa: E402
from vts_rl.mpc import MPCPolicy, MPCSettings  # noqa: E402
from vts_rl.mpc.controller import CONVERGED  # noqa: E402

REFERENCE = {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}


def _spin(stop) -> None:
    x = 0.0
    while not stop.is_set():
        for _ in range(100000):
            x = x * 1.0000001 + 1.0


def under_loads(no_busy: bool):
    """Yield "quiet", then (unless `no_busy`) "one busy core" with a spinning process on the other core,
    stopped before the next yield returns (also on an error in the caller's measurement)."""
    yield "quiet"
    if no_busy:
        return
    stop = multiprocessing.Event()
    spinner = multiprocessing.Process(target=_spin, args=(stop,), daemon=True)
    spinner.start()
    try:
        yield "one busy core"
    finally:
        stop.set()
        spinner.join()


class _TimedPolicy:
    def __init__(self, policy) -> None:
        self.policy, self.times = policy, []

    def predict(self, *args, **kwargs):
        t0 = time.perf_counter()
        out = self.policy.predict(*args, **kwargs)
        self.times.append(time.perf_counter() - t0)
        return out


def measure(method: str, steps: int) -> dict:
    env = gym.make("vts_rl/VTS-v0", reference=REFERENCE)
    law = _TimedPolicy(FeedbackLinearizationPolicy(env, stiffness="antiresonance"))
    run_episode(env, law, seed=0, max_steps=steps)
    policy = MPCPolicy(env, MPCSettings(**MPC_METHODS[method]))  # builds (or loads) its generated C first
    run_episode(env, policy, seed=0, max_steps=steps)
    rec = policy.mpc.records()[0]
    t = 1e3 * rec["solve_time_s"]
    law_ms = 1e3 * float(np.median(law.times))
    return {"method": method, "steps": steps, "median_ms": float(np.median(t)), "p99_ms": float(np.percentile(t, 99)),
            "max_ms": float(t.max()), "iterations_median": float(np.median(rec["iterations"])),
            "not_converged_steps": int(np.sum(rec["outcome"] != CONVERGED)), "law_step_median_ms": law_ms,
            "ratio_to_law": float(np.median(t)) / law_ms}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", default=",".join(MPC_METHODS))
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--no-busy", action="store_true", help="only the quiet measurement")
    parser.add_argument("--json", default="benchmarks/results/bench_mpc.json")
    args = parser.parse_args()
    rows = []
    for load in under_loads(args.no_busy):
        for method in args.methods.split(","):
            row = {"load": load, **measure(method, args.steps)}
            rows.append(row)
            print(f"{load:14} {method:10} median {row['median_ms']:6.2f} ms  p99 {row['p99_ms']:6.1f} ms  "
                  f"max {row['max_ms']:6.1f} ms  iterations {row['iterations_median']:.0f}  "
                  f"not converged {row['not_converged_steps']}/{row['steps']}  "
                  f"(law step {row['law_step_median_ms']:.3f} ms: {row['ratio_to_law']:.0f}x)", flush=True)
    with open(args.json, "w") as fh:
        json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
