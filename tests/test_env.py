import math
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from hypothesis import given, settings
from hypothesis import strategies as st
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import vts_rl
from vts_rl.envs import ENV_IDS, SCENARIOS, registered_spec
from vts_rl.envs.kernel import INFO_FIELDS
from vts_rl.envs.vector import make_sb3_vec_env

IDS = list(ENV_IDS)


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_and_sb3_checkers_pass_with_warnings_as_errors(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # through the spec: gym.make of a v0 id by name warns that v1 exists (test_v0_ids_say_v1_exists)
        gym_check_env(gym.make(registered_spec(env_id)).unwrapped)
        sb3_check_env(gym.make(registered_spec(env_id)).unwrapped, warn=True)


def test_v0_ids_say_v1_exists_and_keep_their_observation():
    """Gymnasium's way for an old version: it still works, and making it by name says a newer one exists."""
    for task in ("VTS", "VTSStiffness", "VTSResidual"):
        with pytest.warns(DeprecationWarning, match="upgrading to version `v1`"):
            warnings.simplefilter("always")
            old = gym.make(f"vts_rl/{task}-v0")
        new = gym.make(f"vts_rl/{task}-v1")
        assert old.observation_space.shape == (17,) and new.observation_space.shape == (22,)
        assert old.unwrapped.config.preview_span_s == pytest.approx(0.1)
        assert new.unwrapped.config.preview_span_s == pytest.approx(0.5)
        assert old.action_space == new.action_space
        same = gym.make(registered_spec(f"vts_rl/{task}-v0"), preview_steps=10, preview_horizon_s=0.5)
        a, b = new.reset(seed=7)[0], same.reset(seed=7)[0]
        for _ in range(5):
            action = new.action_space.sample()
            np.testing.assert_array_equal(a, b)
            a, b = new.step(action)[0], same.step(action)[0]
        assert registered_spec(f"vts_rl/{task}-v1").kwargs == {"mode": ENV_IDS[f"vts_rl/{task}-v1"],
                                                              "preview_steps": 10, "preview_horizon_s": 0.5}


def test_registration_without_prior_import():
    code = "import gymnasium as gym; e = gym.make('vts_rl:vts_rl/VTS-v0'); print(e.spec.max_episode_steps)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "1000"
    for env_id in IDS:
        assert gym.spec(env_id).vector_entry_point == "vts_rl.envs.vector:VTSVectorEnv"


ALL_SCENARIOS = sorted(SCENARIOS)


@settings(max_examples=25, deadline=None)
@given(env_index=st.integers(0, len(IDS) - 1), scenario=st.sampled_from(ALL_SCENARIOS),
       seed=st.integers(0, 2 ** 16), extreme=st.booleans(), action_seed=st.integers(0, 1000))
def test_random_and_extreme_actions_never_produce_nan_or_leave_the_space(env_index, scenario, seed, extreme,
                                                                         action_seed):
    env = gym.make(IDS[env_index], scenario=scenario, max_episode_steps=150)
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    for _ in range(150):
        if extreme:
            action = rng.choice([-1.0, 1.0, -50.0, 50.0], size=env.action_space.shape)
        else:
            action = rng.uniform(-1, 1, env.action_space.shape)
        obs, reward, terminated, truncated, info = env.step(action.astype(np.float32))
        assert env.observation_space.contains(obs)
        assert math.isfinite(reward)
        assert all(math.isfinite(info[k]) for k in INFO_FIELDS)
        assert abs(info["input_torque_nm"]) <= env.unwrapped.params.torque_limit_nm + 1e-9
        if terminated or truncated:
            obs, _ = env.reset()


@pytest.mark.parametrize("bad", [[np.nan, 0.0], [0.0, np.inf]])
def test_non_finite_actions_raise_a_clear_error(bad):
    env = gym.make("vts_rl/VTS-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be finite"):
        env.unwrapped.step(np.array(bad, dtype=np.float32))
    venv = gym.make_vec("vts_rl/VTS-v0", num_envs=2, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="copy 1"):
        venv.step(np.array([[0.0, 0.0], bad], dtype=np.float32))


@pytest.mark.parametrize("kwargs, fragment", [
    ({"frobnicate": 1}, "unknown argument 'frobnicate'"),
    ({"scenario": "windy"}, "unknown scenario 'windy'"),
    ({"params": {"torque_limit": 3}}, "no parameter 'torque_limit'"),
    ({"params": {"torque_limit_nm": -3.0}}, "torque_limit_nm must be > 0"),
    ({"reference": {"kind": "sine", "frequency_hz": "fast"}}, "frequency_hz must be a finite number"),
    ({"mismatch": {"pendulum_mass": 2.0}}, "mismatch.pendulum_mass"),
    ({"sensor_noise": {"torque": 0.1}}, "sensor_noise has no key 'torque'"),
    ({"control_hz": 0}, "control_hz must be a finite number > 0"),
    ({"reference_family": {"frequency_hz": [3.0, 1.0]}}, "reference_family.frequency_hz"),
    ({"initial_stiffness_nm_per_rad": 1000.0}, "initial_stiffness_nm_per_rad"),
    ({"reward_shape": "cubic"}, "reward_shape must be one of"),
    ({"friction_scale_range": [0.0, 1.5]}, "friction_scale_range .* needs friction: true"),
    ({"friction": True, "friction_scale_range": [1.5, 0.5]}, "friction_scale_range must be .low, high. with low <="),
    ({"friction": True, "friction_scale_range": [-1.0, 1.0]}, "friction_scale_range entry must be"),
    ({"friction": True, "friction_scale_range": 1.0}, "friction_scale_range must be None or .low, high."),
])
def test_bad_arguments_are_one_line_errors_naming_the_key(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment) as exc:
        gym.make("vts_rl/VTS-v0", **kwargs)
    assert "\n" not in str(exc.value)


def test_info_fields_and_fixed_reference():
    env = gym.make("vts_rl/VTS-v0", reference={"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0})
    obs, _ = env.reset(seed=0)
    assert obs.shape == (17,) and obs.dtype == np.float32
    assert obs[16] == pytest.approx(0.0)  # (2 Hz - 2) / 2
    _, _, _, _, info = env.step(np.array([0.1, 0.0], dtype=np.float32))
    assert set(INFO_FIELDS) <= set(info)
    assert info["input_torque_nm"] == pytest.approx(0.1 * vts_rl.DEFAULT_PARAMS.torque_limit_nm, rel=1e-6)
    assert 50.0 <= info["stiffness_nm_per_rad"] <= 350.0


def test_log_reward_shape_is_log1p_of_the_quadratic_cost():
    """Same dynamics and info, reward -log(1 + c) where the default gives -c."""
    ref = {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}
    envs = [gym.make("vts_rl/VTS-v0", reference=ref, reward_shape=shape) for shape in ("quadratic", "log")]
    for env in envs:
        env.reset(seed=3)
    rng = np.random.default_rng(0)
    costs = []
    for _ in range(50):
        action = rng.uniform(-1, 1, 2).astype(np.float32)
        (oq, rq, tq, _, iq), (ol, rl, tl, _, il) = (env.step(action) for env in envs)
        assert np.array_equal(oq, ol) and tq == tl and iq == il
        assert rl == pytest.approx(-math.log1p(-rq), rel=1e-12)
        costs.append(-rq)
    assert max(costs) > 1.0  # the check covered costs where log1p and identity differ


def test_time_limit_and_long_runs_without_it():
    env = gym.make("vts_rl/VTS-v0", reference={"kind": "sine", "frequency_hz": 1.0, "amplitude_deg": 1.0})
    env.reset(seed=0)
    steps, truncated = 0, False
    while not truncated:
        *_, terminated, truncated, _ = env.step(np.array([0.0, 0.0], dtype=np.float32))
        steps += 1
        assert not terminated
    assert steps == 1000
    raw = gym.make("vts_rl/VTS-v0", max_episode_steps=None).unwrapped  # tables slide past 1000 steps
    raw.reset(seed=0)
    from vts_rl.baselines import FeedbackLinearizationPolicy

    policy = FeedbackLinearizationPolicy(raw)
    obs = raw.batch.obs[0]
    for _ in range(2500):
        obs, _, terminated, _, _ = raw.step(policy.predict(obs)[0])
        assert not terminated
    assert raw.batch.steps[0] == 2500


def test_termination_penalty_when_the_link_leaves_its_bounds():
    env = gym.make("vts_rl/VTS-v0", initial_state="rest", termination_penalty=100.0)
    env.reset(seed=0)
    for _ in range(1000):
        _, reward, terminated, _, _ = env.step(np.array([1.0, 1.0], dtype=np.float32))
        if terminated:
            break
    assert terminated and reward <= -100.0


def test_scenarios_change_the_plant():
    base = gym.make("vts_rl/VTS-v0").unwrapped
    mm = gym.make("vts_rl/VTS-v0", scenario="mismatch").unwrapped
    base.reset(seed=0)
    mm.reset(seed=0)
    assert not np.allclose(base.batch.plants[0], mm.batch.plants[0])
    fr = gym.make("vts_rl/VTS-v0", scenario="friction").unwrapped
    fr.reset(seed=0)
    assert fr.batch.plants[0][3] == pytest.approx(5.9)
    scales = set()
    for seed in range(20):  # the randomized scenario draws each episode's friction in 0-150 % of Table I
        env = gym.make("vts_rl/VTSResidual-v0", scenario="randomized").unwrapped
        env.reset(seed=seed)
        a, b = env.batch.plants[0][3:5]
        assert 0.0 <= a / 5.9 <= 1.5 and b / 357.1 == pytest.approx(a / 5.9)
        np.testing.assert_array_equal(env.batch.constants.friction_plant[3:5], [5.9, 357.1])  # the baseline's
        scales.add(round(a / 5.9, 6))
    assert len(scales) == 20 and min(scales) < 0.3 and max(scales) > 1.2
    weak = gym.make("vts_rl/VTS-v0", scenario=["weak_motor", "slow_bearing"]).unwrapped
    assert weak.params.torque_limit_nm == 60.0 and weak.params.bearing_speed_max_m_per_s == 0.02


def test_action_delay_shifts_the_torque():
    env = gym.make("vts_rl/VTS-v0", action_delay_steps=2)
    env.reset(seed=0)
    torques = [env.step(np.array([0.5 if t == 0 else 0.0, 0.0], dtype=np.float32))[4]["input_torque_nm"]
               for t in range(4)]
    assert torques[0] == 0.0 and torques[1] == 0.0 and torques[2] == pytest.approx(60.0)


def test_render_rgb_array():
    env = gym.make("vts_rl/VTS-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (400, 400, 3) and frame.dtype == np.uint8 and frame.std() > 5


def test_sb3_learns_on_the_native_vec_env():
    from stable_baselines3 import PPO

    venv = make_sb3_vec_env("vts_rl/VTSStiffness-v0", 4, seed=0)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    action, _ = model.predict(venv.reset(), deterministic=True)
    assert action.shape == (4, 1)


def test_record_video_wrapper_writes_a_video(tmp_path):
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(gym.make("vts_rl/VTS-v0", render_mode="rgb_array", max_episode_steps=30),
                      str(tmp_path / "videos"),
                      episode_trigger=lambda e: True, disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        *_, terminated, truncated, _ = env.step(np.zeros(2, dtype=np.float32))
        done = terminated or truncated
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000


@pytest.mark.parametrize("env_id", ["vts_rl/VTSStiffness-v0", "vts_rl/VTSResidual-v0"])
def test_the_torque_limit_binds_the_internal_baseline(env_id):
    env = gym.make(env_id, params={"torque_limit_nm": 5.0}, max_episode_steps=100)
    env.reset(seed=0)
    torques = []
    for _ in range(100):
        *_, terminated, truncated, info = env.step(np.ones(env.action_space.shape, dtype=np.float32))
        torques.append(abs(info["input_torque_nm"]))
        if terminated or truncated:
            break
    assert max(torques) == pytest.approx(5.0)  # the baseline asks for more and is clipped


def test_the_docstring_lists_every_argument_with_its_type():
    import dataclasses

    from vts_rl.envs.config import EnvConfig
    from vts_rl.envs.vts_env import VTSEnv

    doc = VTSEnv.__doc__
    table = doc[doc.index("## Arguments"):doc.index("## Version History")]
    rows = [line.strip() for line in table.splitlines() if line.strip().startswith("| `")]
    named = {row.split("|")[1].strip().strip("`") for row in rows}
    assert named == {f.name for f in dataclasses.fields(EnvConfig)}
    assert all(len([c for c in row.split("|") if c.strip()]) == 4 for row in rows)  # argument, type, default, meaning


@pytest.mark.parametrize("control_hz", [50.0, 100.0, 200.0])
def test_render_fps_is_the_control_rate(control_hz):
    env = gym.make("vts_rl/VTS-v0", control_hz=control_hz, render_mode="rgb_array")
    assert env.metadata["render_fps"] == control_hz
    assert env.unwrapped.metadata["render_fps"] == control_hz


def test_a_preview_given_in_seconds_is_the_stride_it_names_and_shows_the_reference_ahead():
    ref = {"kind": "multisine", "amplitudes_deg": [7.0, 3.0], "frequencies_hz": [0.7, 2.1], "phases_rad": [0.0, 1.0]}
    seconds = gym.make("vts_rl/VTSStiffness-v0", reference=ref, preview_steps=10, preview_horizon_s=0.5)
    stride = gym.make("vts_rl/VTSStiffness-v0", reference=ref, preview_steps=10, preview_stride=5)
    assert seconds.observation_space.shape == (22,)
    assert seconds.unwrapped.config.preview_span_s == pytest.approx(0.5)
    o1, _ = seconds.reset(seed=3)
    o0, _ = stride.reset(seed=3)
    np.testing.assert_array_equal(o1, o0)
    for _ in range(50):
        a = np.array([0.3], dtype=np.float32)
        o1, *_ = seconds.step(a)
        o0, *_ = stride.step(a)
    np.testing.assert_array_equal(o1, o0)
    cfg = seconds.unwrapped.config
    t = (50 + 5 * np.arange(1, 11)) * cfg.period_s
    expected = np.clip(seconds.unwrapped.batch.references[0].sample(t)[:, 0] / 0.5, -10, 10).astype(np.float32)
    np.testing.assert_array_equal(o1[11:21], expected)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"preview_horizon_s": 0.33}, "preview_horizon_s must be a whole number"),
    ({"preview_horizon_s": -1.0}, "preview_horizon_s"),
    ({"preview_horizon_s": 0.5, "preview_stride": 3}, "preview_stride and preview_horizon_s both given"),
])
def test_bad_preview_arguments_are_one_line_errors(kwargs, fragment):
    from vts_rl.errors import UserError

    with pytest.raises(UserError, match=fragment) as info:
        gym.make("vts_rl/VTSStiffness-v0", **kwargs)
    assert "\n" not in str(info.value)
