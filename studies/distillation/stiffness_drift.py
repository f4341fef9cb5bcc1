"""Where a full-task student's extra energy goes: its stiffness against its MPC teacher's, on one validation
reference (evaluate.py's draws, nominal plant, seed 0, 10 s).

Prints, for the student and for the teacher each driving the episode: the energy split [J] (motion,
setting, stiffness work), the torque's RMS and step-to-step change [Nm] and the stiffness [Nm/rad] at a
few times; then, along the student's own episode, the stiffness each teacher asks for at those times, and
what it asks when that step's solve starts cold (no warm start from its previous plan): whether a held
stiffness is the horizon's cost or the warm start's locality.

    cd studies/distillation && python stiffness_drift.py ../../runs/bc_full_mpc_h025_rate --reference 0 \\
        --teachers mpc_h0.25 mpc_h0.5 mpc_h1 --torque-rate 1e-4
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import yaml

TIMES = (0, 10, 50, 100, 200, 400, 800, 999)  # control steps (10 ms each)


def _run(env, act) -> dict:
    """One episode driven by act(obs) -> action; its energy split, torque and stiffness history."""
    obs, _ = env.reset(seed=0)
    energy = {"motion_energy_j": 0.0, "setting_energy_j": 0.0, "stiffness_work_j": 0.0}
    torque, stiffness, observations = [], [], []
    for _ in range(1000):
        observations.append(obs)
        obs, _, term, trunc, info = env.step(act(obs))
        for key in energy:
            energy[key] += info[key]
        torque.append(info["input_torque_nm"])
        stiffness.append(info["stiffness_nm_per_rad"])
        if term or trunc:
            break
    return {"energy": energy, "torque": np.array(torque), "stiffness": np.array(stiffness),
            "observations": observations}


def _summary(name: str, run: dict) -> str:
    e, tau, k = run["energy"], run["torque"], run["stiffness"]
    at = ", ".join(f"{k[t]:.0f}" for t in TIMES if t < len(k))
    return (f"{name}: energy motion {e['motion_energy_j']:.2f} + setting {e['setting_energy_j']:.2f} + stiffness "
            f"work {e['stiffness_work_j']:.2f} J; torque RMS {np.sqrt(np.mean(tau ** 2)):.1f} Nm, step-to-step "
            f"change RMS {np.sqrt(np.mean(np.diff(tau) ** 2)):.2f} Nm; stiffness at steps {TIMES}: {at} Nm/rad")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("agent")
    ap.add_argument("--reference", type=int, default=0, help="index among evaluate.py's validation references")
    ap.add_argument("--teachers", nargs="+", default=["mpc_h0.25"], help="MPC baselines (`methods.MPC_METHODS`)")
    ap.add_argument("--torque-rate", type=float, default=0.0, help="the teachers' torque_rate_weight_j_per_nm2")
    args = ap.parse_args(argv)

    import gymnasium as gym
    from evaluate import rate_overrides, validation_set

    import vts_rl  # noqa: F401
    from vts_rl.agents import load_agent
    from vts_rl.distill.teachers import mpc_teacher
    from vts_rl.envs.actions import stiffness_from_action

    refs, _ = validation_set(args.reference + 1)
    agent = load_agent(args.agent)
    config = yaml.safe_load((Path(args.agent) / "config.yaml").read_text())
    preview = {k: v for k, v in config.get("env_kwargs", {}).items() if k.startswith("preview_")}
    overrides = rate_overrides(args.torque_rate)

    def env():
        return gym.make(agent.env_id, reference=refs[args.reference].as_dict(), **preview)

    student = _run(env(), lambda obs: agent.predict(obs[None], deterministic=True)[0][0])
    print(f"reference {refs[args.reference].label}")
    print(_summary("student", student))
    for name in args.teachers:
        e = env()
        teacher = mpc_teacher(name, e, **overrides)
        print(_summary(f"{name} driving", _run(e, lambda obs, t=teacher: t.predict(obs)[0])))
        # the teacher's advice along the student's own episode: replay the student's actions, ask at each step
        e = env()
        teacher = mpc_teacher(name, e, **overrides)
        p = e.unwrapped.params
        obs, _ = e.reset(seed=0)
        asked, cold = [], {}

        def stiffness(label):
            return stiffness_from_action(float(label[1]), p.stiffness_min_nm_per_rad, p.stiffness_max_nm_per_rad)

        for t in range(len(student["stiffness"])):
            plan = teacher.controller.plan(0)
            if t in TIMES and t > 0:  # solve this step cold first, then as the teacher does (warm), from
                warm, command = plan.warm, plan.command  # the same last torque and warm start as without it
                plan.warm = None
                cold[t] = stiffness(teacher.predict(obs)[0])
                plan.warm, plan.command, plan.last_time_s = warm, command, -1.0
            asked.append(stiffness(teacher.predict(obs)[0]))
            obs, *_ = e.step(agent.predict(obs[None], deterministic=True)[0][0])
        pairs = ", ".join(f"{student['stiffness'][t - 1] if t else np.nan:.0f} -> {asked[t]:.0f}"
                          + (f" (cold {cold[t]:.0f})" if t in cold else "") for t in TIMES if t < len(asked))
        print(f"  {name} along the student's episode, stiffness now -> asked at steps {TIMES}: {pairs}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
