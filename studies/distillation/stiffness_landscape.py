"""What a stiffness is worth to the MPC teacher: its energy and error with the stiffness held in a narrow band.

The MPC (full task) runs one validation reference (evaluate.py's draws, nominal plant, seed 0, 10 s) on
plants whose admissible stiffness range is [k - 1, k + 1] Nm/rad (`VTSParams` overrides; the rest Table
I), for k on a grid: the energy [J] each held stiffness costs it, against the same teacher free to choose.
How much a teacher that restores the stiffness to a good value could save a student that drifts.

    cd studies/distillation && python stiffness_landscape.py --reference 0 --torque-rate 1e-4
"""

from __future__ import annotations

import argparse

import numpy as np


def _episode(env, teacher) -> tuple[float, float, bool]:
    """(total energy [J], RMS error [deg], terminated) of one episode driven by the teacher."""
    obs, _ = env.reset(seed=0)
    energy, sq, steps, term = 0.0, 0.0, 0, False
    for _ in range(1000):
        obs, _, term, trunc, info = env.step(teacher.predict(obs)[0])
        energy += info["motion_energy_j"] + info["setting_energy_j"] + info["stiffness_work_j"]
        sq += info["tracking_error_rad"] ** 2
        steps += 1
        if term or trunc:
            break
    return energy, float(np.degrees(np.sqrt(sq / steps))), bool(term)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reference", type=int, default=0, help="index among evaluate.py's validation references")
    ap.add_argument("--teacher", default="mpc_h0.25")
    ap.add_argument("--torque-rate", type=float, default=0.0, help="the teacher's torque_rate_weight_j_per_nm2")
    ap.add_argument("--stiffness", type=float, nargs="+", default=[60, 100, 140, 170, 200, 240, 290, 340])
    args = ap.parse_args(argv)

    import gymnasium as gym
    from evaluate import rate_overrides, validation_set

    import vts_rl  # noqa: F401
    from vts_rl.distill.teachers import mpc_teacher

    refs, gates = validation_set(args.reference + 1)
    ref = refs[args.reference]
    overrides = rate_overrides(args.torque_rate)
    print(f"reference {ref.label}, gate {gates[args.reference]:.3f} deg; teacher {args.teacher} {overrides}")
    cases = [(None, "free (50-350)")] + [(k, f"{k:g} +- 1") for k in args.stiffness]
    for k, label in cases:
        params = {} if k is None else {"params": {"stiffness_min_nm_per_rad": k - 1.0,
                                                  "stiffness_max_nm_per_rad": k + 1.0}}
        env = gym.make("vts_rl/VTS-v0", reference=ref.as_dict(), **params)
        energy, rms, term = _episode(env, mpc_teacher(args.teacher, env, **overrides))
        print(f"stiffness {label:>14} Nm/rad: energy {energy:8.2f} J, RMS {rms:.3f} deg"
              + (", terminated" if term else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
