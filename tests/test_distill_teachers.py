"""The MPC teacher in the student's task (`distill.teachers`): in the residual task its residual torque
turns the env's own torque law into the MPC's torque exactly (where nothing clips), in the full task it
is the MPC baseline's policy, in the stiffness task it commands the MPC's stiffness."""

import gymnasium as gym
import numpy as np
import pytest

import vts_rl  # noqa: F401
from vts_rl.distill.teachers import mpc_teacher
from vts_rl.methods import BASELINES, MPC_METHODS, Method

REFERENCE = {"kind": "sine", "frequency_hz": 1.5, "amplitude_deg": 10.0}
WIDE = {"residual_stiffness_nm_per_rad": 300.0, "residual_torque_nm": 40.0}


def _run(env_id, make_policy, steps, **kwargs):
    env = gym.make(env_id, reference=REFERENCE, **kwargs)
    obs, _ = env.reset(seed=3)
    policy = make_policy(env)
    actions, torques, wanted, stiffness = [], [], [], []
    for _ in range(steps):
        action, _ = policy.predict(obs)
        obs, _, term, trunc, info = env.step(action)
        actions.append(action)
        torques.append(info["input_torque_nm"])
        stiffness.append(info["stiffness_nm_per_rad"])
        wanted.append(policy.controller._torque[0])
        assert not (term or trunc)
    return np.array(actions), np.array(torques), np.array(wanted), np.array(stiffness)


@pytest.mark.parametrize("kwargs", [{}, WIDE])
def test_in_the_residual_task_the_env_sends_the_mpcs_torque(kwargs):
    actions, torque, wanted, _ = _run("vts_rl/VTSResidual-v0", lambda env: mpc_teacher("mpc_h0.25_w1e4", env), 40,
                                      **kwargs)
    free = np.all(np.abs(actions) < 1.0, axis=1)
    assert free.sum() >= 10  # the default ranges clip some steps (the MPC's stiffness is far from the law's)
    # the residual is a float32 action: the env's torque matches to float32 resolution of the residual range
    tol = 1e-6 * kwargs.get("residual_torque_nm", 20.0) + 1e-9
    assert np.max(np.abs(torque[free] - wanted[free])) < tol
    if kwargs:
        assert free.all()


def test_in_the_full_task_it_is_the_mpc_baseline():
    method = Method("mpc_h0.25", "baseline", "vts_rl/VTS-v0", BASELINES["mpc_h0.25"][1])
    ours = _run("vts_rl/VTS-v0", lambda env: mpc_teacher("mpc_h0.25", env), 15)[0]
    theirs = _run("vts_rl/VTS-v0", lambda env: method.policy(env), 15)[0]
    np.testing.assert_array_equal(ours, theirs)


def test_in_the_stiffness_task_it_commands_the_mpcs_stiffness():
    from vts_rl.envs.actions import stiffness_from_action
    from vts_rl.mechanism import stiffness_from_length

    env = gym.make("vts_rl/VTSStiffness-v0", reference=REFERENCE)
    obs, _ = env.reset(seed=3)
    teacher = mpc_teacher("mpc_h0.25", env)
    p = env.unwrapped.params
    for _ in range(10):
        action, _ = teacher.predict(obs)
        assert action.shape == (1,)
        planned = stiffness_from_length(teacher.controller.plan(0).command[1], p.mechanism_vector())
        sent = stiffness_from_action(float(action[0]), p.stiffness_min_nm_per_rad, p.stiffness_max_nm_per_rad)
        assert abs(sent - np.clip(planned, p.stiffness_min_nm_per_rad, p.stiffness_max_nm_per_rad)) < 1e-4
        obs, *_ = env.step(action)


def test_a_distillation_configs_teacher_settings_reach_the_mpc(tmp_path):
    from vts_rl.distill.dagger import teacher_policy

    env = gym.make("vts_rl/VTS-v0", reference=REFERENCE)
    env.reset(seed=3)
    plain = teacher_policy("mpc_h0.25", env, "vts_rl/VTS-v0")
    rated = teacher_policy("mpc_h0.25", env, "vts_rl/VTS-v0", {"torque_rate_weight_j_per_nm2": 1e-4})
    assert plain.controller.settings.torque_rate_weight_j_per_nm2 == 0
    assert rated.controller.settings.torque_rate_weight_j_per_nm2 == 1e-4
    assert rated.controller.settings.horizon_s == MPC_METHODS["mpc_h0.25"]["horizon_s"] == 0.25
