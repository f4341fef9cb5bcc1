"""The stiffness schedule of the shipped optimal-control solutions of one reference (benchmark v2, nominal
plant, seed 0): each solution replayed in the env, its energy split [J] and its stiffness [Nm/rad] every
0.5 s, to read what the optimum does with the stiffness (and so what a stiffness-only agent under the
feedback-linearization torque could copy of it); then, for the episode's own solution (at the antiresonance
law's error), where in time the optimum and the antiresonance law (full task, the same episode) spend their
energy: per 0.5 s, the energy [J] and the largest tracking error [deg].

    cd studies/distillation && python optimum_schedule.py "steps 2.5338"    # a reference label's start
"""

from __future__ import annotations

import argparse

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reference", help="the start of a reference label (`suite_spec.reference_label`)")
    ap.add_argument("--suite", default="configs/benchmark_v2.yaml")
    args = ap.parse_args(argv)

    from vts_rl.baselines import FeedbackLinearizationPolicy
    from vts_rl.benchmark import load_suite
    from vts_rl.benchmark.run import optimal_problems
    from vts_rl.evaluation_batch import run_batch
    from vts_rl.optimal import cache
    from vts_rl.optimal.batch import case_label
    from vts_rl.optimal.replay import replay
    from vts_rl.shipped import resolve_project_file

    own = None
    for purpose, prob in optimal_problems(load_suite(resolve_project_file(args.suite, "suite"))):
        label = case_label(prob)
        if not label.startswith(f"nominal | {args.reference}") or "| seed 0 |" not in label:
            continue
        sol = cache.lookup(cache.problem_key(prob))
        if sol is None:
            continue
        episode, m = replay(sol)
        own = own or (episode if purpose == "episode" else None)
        k = episode.info["stiffness_nm_per_rad"]
        print(f"{label}: {m['total_energy_j']:.3f} J at {m['rms_error_deg']:.3f} deg "
              f"(motion {m['motion_energy_j']:.3f}, setting {m['setting_energy_j']:.3f}, "
              f"stiffness work {m['stiffness_work_j']:.3f}); stiffness every "
              "0.5 s: " + " ".join(f"{x:.0f}" for x in k[::50]))
        reference = prob["reference"]
    if own is not None:
        law = run_batch("vts_rl/VTS-v0", [reference], [0],
                        lambda env: FeedbackLinearizationPolicy(env, stiffness="antiresonance"), own.steps, {})[0]
        for name, episode in (("optimum", own), ("antiresonance law", law)):
            info = episode.info
            energy = info["motion_energy_j"] + info["setting_energy_j"] + info["stiffness_work_j"]
            error = np.degrees(np.abs(info["tracking_error_rad"]))
            blocks = len(energy) // 50
            print(f"{name}, per 0.5 s: energy [J] " + " ".join(f"{x:.2f}" for x in energy[:blocks * 50].reshape(
                blocks, 50).sum(1)) + "; largest error [deg] " + " ".join(
                f"{x:.2f}" for x in error[:blocks * 50].reshape(blocks, 50).max(1)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
