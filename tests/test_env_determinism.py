"""Same seed, same bytes, whatever the path: a seeded env repeats itself, the batch kernel equals
single envs (gymnasium's vector API and SB3's), the parallel kernel equals the serial one, and the
compiled reset draws exactly what its numpy definition draws."""

import copy
import math

import gymnasium as gym
import numpy as np
import pytest

from vts_rl.envs import ENV_IDS
from vts_rl.envs.kernel import INFO_FIELDS
from vts_rl.envs.vector import VTSVectorEnv, make_sb3_vec_env

IDS = list(ENV_IDS)


def _rollout(env, seed, steps=300, action_seed=0):
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, env.action_space.shape))
        out.append(np.append(obs, [reward, *[info[k] for k in INFO_FIELDS]]))
        if terminated or truncated:
            obs, _ = env.reset()
    return out


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_rollout(env_id):
    kw = {"scenario": ["noise", "mismatch", "wide_band"]}
    a = _rollout(gym.make(env_id, **kw), seed=5)
    b = _rollout(gym.make(env_id, **kw), seed=5)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    c = _rollout(gym.make(env_id, **kw), seed=6)
    assert not np.array_equal(a[0], c[0])


@pytest.mark.parametrize("scenario", [["nominal"], ["noise", "mismatch"], ["delay", "friction"], ["wide_band"],
                                      ["randomized"]])
@pytest.mark.parametrize("env_id", IDS)
def test_batch_equals_single_envs_with_the_same_seeds(env_id, scenario):
    n = 3
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", scenario=scenario,
                        max_episode_steps=120)
    assert isinstance(venv, VTSVectorEnv)
    singles = [gym.make(env_id, scenario=scenario, max_episode_steps=120) for _ in range(n)]
    obs, _ = venv.reset(seed=11)
    for i, env in enumerate(singles):
        np.testing.assert_array_equal(env.reset(seed=11 + i)[0], obs[i])
    rng = np.random.default_rng(1)
    for _ in range(300):  # crosses two time limits (same-step autoreset)
        actions = rng.uniform(-1, 1, (n,) + venv.single_action_space.shape).astype(np.float32)
        obs, rew, term, trunc, info = venv.step(actions)
        for i, env in enumerate(singles):
            o, r, te, tr, inf = env.step(actions[i])
            assert (r, te, tr) == (rew[i], term[i], trunc[i])
            assert inf["input_torque_nm"] == info["input_torque_nm"][i]
            if te or tr:
                np.testing.assert_array_equal(o, info["final_obs"][i])
                o, _ = env.reset()
            np.testing.assert_array_equal(o, obs[i])


def test_sb3_vec_env_equals_single_envs():
    venv = make_sb3_vec_env("vts_rl/VTS-v0", 2, seed=4, scenario="noise")
    single = [gym.make("vts_rl/VTS-v0", scenario="noise") for _ in range(2)]
    obs = venv.reset()
    for i, env in enumerate(single):
        np.testing.assert_array_equal(env.reset(seed=4 + i)[0], obs[i])
    for _ in range(1005):
        actions = np.zeros((2, 2), dtype=np.float32)
        obs, rew, done, infos = venv.step(actions)
        for i, env in enumerate(single):
            o, r, te, tr, _ = env.step(actions[i])
            assert r == rew[i] and done[i] == (te or tr)
            if te or tr:
                assert infos[i]["TimeLimit.truncated"] == (tr and not te)
                np.testing.assert_array_equal(o, infos[i]["terminal_observation"])
                o, _ = env.reset()
            np.testing.assert_array_equal(o, obs[i])


@pytest.mark.parametrize("env_id", IDS)
def test_parallel_and_serial_kernels_step_identically(env_id):
    # numba 0.68 loses writes made through a named tuple's arrays inside a prange body; the
    # parallel kernel works around it (kernel.step_parallel), and this keeps it honest.
    from vts_rl.envs.kernel import step_parallel, step_range

    venv = VTSVectorEnv(70, scenario=["wide_band", "noise", "mismatch", "delay"], **gym.spec(env_id).kwargs)
    venv.reset(seed=2)
    a, b = venv.batch, copy.deepcopy(venv.batch)
    rng = np.random.default_rng(0)
    for _ in range(60):
        actions = rng.uniform(-1, 1, (70, 2))
        step_parallel(actions, a.arrays, a.constants, a.refs)
        step_range(actions, b.arrays, b.constants, b.refs, 0, 70)
        for x, y in zip(a.arrays, b.arrays):
            np.testing.assert_array_equal(x, y)
        ended = np.nonzero(a.terminated)[0]
        a.reset(ended)
        b.reset(ended)
    assert a.steps.max() == 60 and a.steps.min() < 60  # some copies were reset on the way


def _python_reset(config, seed):
    """The reset as numpy computes it (the definition the compiled reset must meet to the bit)."""
    from gymnasium.utils import seeding

    from vts_rl.references import Chirp, FrequencySteps, MultiSine, Sine

    rng = seeding.np_random(seed)[0]
    p = config.params
    fam = config.reference_family
    kinds = fam.get("kinds", ["sine"])
    f_lo, f_hi = fam.get("frequency_hz", [1.0, 3.0])
    a_lo, a_hi = fam.get("amplitude_deg", [10.0, 10.0])
    kind = kinds[int(rng.integers(len(kinds)))]
    amp = math.radians(rng.uniform(a_lo, a_hi))
    f = rng.uniform(f_lo, f_hi)
    if kind == "sine":
        ref = Sine(amp, f, rng.uniform(0.0, 2 * math.pi))
    elif kind == "chirp":
        ref = Chirp(amp, f, rng.uniform(f_lo, f_hi), 10.0)
    elif kind == "steps":
        ref = FrequencySteps(amp, tuple(rng.uniform(f_lo, f_hi, size=3)), 3.0, 0.5)
    else:
        f2 = rng.uniform(f_lo, f_hi)
        ref = MultiSine((0.7 * amp, 0.3 * amp), (f, f2), tuple(rng.uniform(0.0, 2 * math.pi, size=2)))
    mm = config.mismatch
    plant = p.plant_vector(friction=config.friction)
    git = p.mechanism_vector()[0]
    if mm:
        factor = {key: rng.uniform(1.0 - mm.get(key, 0.0), 1.0 + mm.get(key, 0.0))
                  for key in ("pendulum_mass", "pendulum_inertia", "spring_stiffness", "drive_inertia")}
        true = p.replace(pendulum_mass_kg=p.pendulum_mass_kg * factor["pendulum_mass"],
                         pendulum_inertia_kg_m2=p.pendulum_inertia_kg_m2 * factor["pendulum_inertia"])
        plant[0], plant[2] = true.I_rp, true.mgla
        plant[1] = p.I_rm * factor["drive_inertia"]
        git = git * factor["spring_stiffness"]
    k0 = rng.uniform(p.stiffness_min_nm_per_rad, p.stiffness_max_nm_per_rad)
    if config.friction_scale_range is not None:  # domain randomization: drawn after the initial stiffness
        scale = rng.uniform(*config.friction_scale_range)
        plant[3], plant[4] = p.coulomb_friction_nm * scale, p.viscous_friction_nm_s_per_rad * scale
    mech = p.mechanism_vector()
    x = mech[0] / k0 - mech[1]
    std = np.array([config.sensor_noise.get("angle_rad", 0.0), config.sensor_noise.get("velocity_rad_per_s", 0.0)] * 2)
    noise = np.zeros((1, 4))
    if std.any():  # the table is drawn only when there is noise
        noise = rng.normal(size=(1000 + (config.preview_steps + 1) * config.preview_stride + 2, 4)) * std
    r = ref.sample(np.array([0.0]))[0]
    k_true = git / (x + mech[1])
    link = plant[0] * r[2] + plant[2] * math.sin(r[0])
    d_link = plant[0] * r[3] + plant[2] * math.cos(r[0]) * r[1]
    state = np.array([r[0], r[1], r[0] + link / k_true, r[1] + d_link / k_true])
    state[[0, 2]] += rng.uniform(-config.initial_perturbation_rad, config.initial_perturbation_rad, size=2)
    return ref, plant, git, x, state, state + noise[0]


@pytest.mark.parametrize("scenario", [["nominal"], ["wide_band", "mismatch", "noise"], ["wide_band", "friction"],
                                      ["wide_band", "randomized"]])
def test_the_compiled_reset_draws_what_the_numpy_definition_draws(scenario):
    for seed in range(12):
        env = gym.make("vts_rl/VTS-v0", scenario=scenario).unwrapped
        env.reset(seed=seed)
        b = env.batch
        ref, plant, git, x, state, meas = _python_reset(b.config, seed)
        assert b.references[0] == ref
        np.testing.assert_array_equal(b.plants[0], plant)
        assert b.mechs[0][0] == git and b.xs[0] == x
        np.testing.assert_array_equal(b.states[0], state)
        np.testing.assert_array_equal(b.meas[0], meas)
        np.testing.assert_array_equal(b.reference_now()[0], ref.sample(np.array([0.0]))[0])
