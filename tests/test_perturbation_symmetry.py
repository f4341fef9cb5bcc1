"""Protocol v3: every perturbation reaches every method alike.

One controller (feedback linearization with the antiresonance law) runs as a `VTS-v0` policy, whose
torque travels through the action, and as the stiffness action of `VTSStiffness-v0` / `VTSResidual-v0`,
where the env computes the same torque itself. The two must give the same episode at every delay,
noise, friction and mismatch level: delay acts on what reaches the actuators (the in-env torque
included), noise on what both measure, friction and mismatch on the plant only (both controllers use
the nominal model). The only difference allowed is the float32 rounding of the torque action in
VTS-v0 (6e-8 of the limit), which the closed loop keeps small.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from vts_rl.baselines import FeedbackLinearizationPolicy

REFERENCE = {"kind": "sine", "frequency_hz": 1.5, "amplitude_deg": 10.0}
STEPS = 300


def _episode(env_id, policy_env, kwargs, seed=4):
    """Link angles [rad] and per-step energies [J] of the antiresonance controller in `env_id`, its
    actions computed by a VTS-v0-style policy on that same env."""
    env = gym.make(env_id, reference=REFERENCE, **kwargs)
    policy = FeedbackLinearizationPolicy(env, stiffness="antiresonance")
    obs, _ = env.reset(seed=seed)
    q, e = [], []
    for _ in range(STEPS):
        action, _ = policy.predict(obs)
        obs, _, terminated, _, info = env.step(action)
        q.append(env.unwrapped.batch.states[0, 0])
        e.append(info["motion_energy_j"] + info["setting_energy_j"] + info["stiffness_work_j"])
        assert not terminated
    return np.array(q), np.array(e)


LEVELS = [{"action_delay_steps": d} for d in (0, 1, 2, 3)] + [
    {"scenario": ["noise"]}, {"scenario": ["friction"]}, {"scenario": ["mismatch"]},
    {"scenario": ["noise", "friction", "mismatch"], "action_delay_steps": 2}]


@pytest.mark.parametrize("task", ["vts_rl/VTSStiffness-v0", "vts_rl/VTSResidual-v0"])
@pytest.mark.parametrize("kwargs", LEVELS, ids=lambda k: "-".join(f"{a}={b}" for a, b in k.items()))
def test_one_controller_gives_one_episode_in_every_task(task, kwargs):
    q_full, e_full = _episode("vts_rl/VTS-v0", None, kwargs)
    q_task, e_task = _episode(task, None, kwargs)
    np.testing.assert_allclose(q_task, q_full, rtol=0, atol=1e-5)  # [rad]
    np.testing.assert_allclose(e_task.sum(), e_full.sum(), rtol=1e-4)


def test_the_delay_reaches_the_in_env_torque_law():
    """At delay 3 the stiffness task is not the undelayed episode (v0 before protocol v3 was: its
    in-env torque acted on the current measurement undelayed)."""
    q0, _ = _episode("vts_rl/VTSStiffness-v0", None, {"action_delay_steps": 0})
    q3, _ = _episode("vts_rl/VTSStiffness-v0", None, {"action_delay_steps": 3})
    assert np.max(np.abs(q3 - q0)) > 1e-3
