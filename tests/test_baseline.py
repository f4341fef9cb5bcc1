import math

import gymnasium as gym
import numpy as np
import pytest

import vts_rl  # noqa: F401
from vts_rl import analysis
from vts_rl.baselines import (
    AntiresonanceLaw,
    ConstantStiffness,
    DominantSineStiffness,
    FeedbackLinearizationPolicy,
    PolynomialSchedule,
    SecondModeLaw,
    make_stiffness_policy,
)
from vts_rl.controller import FRICTION_MODES, compensate_friction, fl_torque
from vts_rl.evaluation import run_episode
from vts_rl.experiments import period_mean, stiffness_transition_run
from vts_rl.mechanism import length_of, stiffness_of
from vts_rl.params import DEFAULT_PARAMS as P
from vts_rl.references import Sine, make_reference
from vts_rl.sim import control_step

SINE_2HZ = {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}
K_A = float(analysis.antiresonance_stiffness(2.0))
K_02 = float(analysis.second_mode_stiffness(2.0))


def episode(stiffness, control_hz=100.0, k0=None, duration_s=10.0, **env_kwargs):
    policy_kwargs = env_kwargs.pop("policy_kwargs", {})
    env = gym.make("vts_rl/VTS-v0", reference=env_kwargs.pop("reference", SINE_2HZ), control_hz=control_hz,
                   initial_stiffness_nm_per_rad=k0, max_episode_steps=int(round(duration_s * control_hz)),
                   **env_kwargs)
    policy = FeedbackLinearizationPolicy(env, stiffness=stiffness, **policy_kwargs)
    return run_episode(env, policy, seed=0)


def rms_deg(ep, t_from=2.0):
    m = ep.window(t_from)
    return math.degrees(float(np.sqrt(np.mean(ep.info["tracking_error_rad"][m] ** 2))))


def energy_j(ep, t_from=2.0):
    m = ep.window(t_from)
    return sum(float(ep.info[k][m].sum()) for k in ("motion_energy_j", "setting_energy_j", "stiffness_work_j"))


def test_tracking_error_below_tenth_of_degree_and_first_order_in_the_period():
    errors = {hz: rms_deg(episode(K_A, control_hz=hz, k0=K_A)) for hz in (100.0, 200.0, 400.0)}
    assert errors[100.0] < 0.1
    # zero-order hold is the only error source: halving the period halves the error
    assert errors[200.0] / errors[100.0] == pytest.approx(0.5, abs=0.05)
    assert errors[400.0] / errors[100.0] == pytest.approx(0.25, abs=0.05)


def test_steady_state_energy_at_the_laws_below_five_percent_of_160():
    e_160 = energy_j(episode(160.0, k0=160.0))
    for law, k0 in (("antiresonance", K_A), ("second_mode", K_02)):
        assert energy_j(episode(law, k0=k0)) < 0.05 * e_160, law
    # The oracle (best constant stiffness for this reference by inverse dynamics) sits in the
    # antiresonance valley at 2 Hz, 0.18 Nm/rad above k_a (the pendulum's sin nonlinearity moves the
    # valley's floor), and in closed loop spends less than the law (0.10 vs 0.18 J after 2 s).
    oracle = energy_j(episode("oracle", k0=K_A))
    assert oracle < 0.05 * e_160
    assert oracle < 0.75 * energy_j(episode("antiresonance", k0=K_A))


def test_stiffness_transition_error_grows_then_decays_and_power_dips_at_the_laws():
    ep, schedule = stiffness_transition_run()
    err = np.abs(ep.info["tracking_error_rad"])
    t = ep.time_s
    before = err[(t > 1.0) & (t < 3.0)].max()
    during = err[(t > 3.0) & (t < 7.0)].max()
    after = err[t > 8.5].max()
    assert during > 1.5 * before and after < 0.5 * during
    power = period_mean(ep.info["motion_energy_j"] / ep.period_s, 50)
    k = ep.info["stiffness_nm_per_rad"]

    def at(value):
        return power[np.argmin(np.abs(k - value))]

    assert at(K_A) < 0.5 * min(at(145.0), at(100.0))
    assert at(K_02) < min(at(87.0), at(63.0))


def test_dk_terms_reduce_the_transition_error():
    kw = dict(k0=160.0, initial_perturbation_rad=0.0)
    sched = PolynomialSchedule(160.0, 60.0, 3.0, 4.0)
    plain = episode(sched, policy_kwargs={"include_dk_terms": False}, **kw)
    exact = episode(sched, policy_kwargs={"include_dk_terms": True}, **kw)
    assert np.abs(exact.info["tracking_error_rad"]).max() < 0.7 * np.abs(plain.info["tracking_error_rad"]).max()


def test_friction_compensation_lowers_tracking_error():
    kw = dict(k0=K_A, friction=True)
    none = rms_deg(episode("antiresonance", baseline_friction_compensation="none", **kw))
    sampled = rms_deg(episode("antiresonance", **kw))  # auto -> sampled with plant friction
    measured = rms_deg(episode("antiresonance", baseline_friction_compensation="measured", **kw))
    assert sampled < 0.5 * none
    assert sampled < measured


@pytest.mark.parametrize("freq_hz", [0.3, 0.6, 4.0, 5.0])
def test_unreachable_stiffness_and_saturation_degrade_gracefully(freq_hz):
    ref = {"kind": "sine", "frequency_hz": freq_hz, "amplitude_deg": 10.0}
    for stiffness in ("antiresonance", "second_mode", "oracle"):
        ep = episode(stiffness, reference=ref, duration_s=3.0)
        assert np.all(np.isfinite(ep.info["input_torque_nm"])) and np.all(np.isfinite(ep.reward))
        assert np.all(np.abs(ep.info["input_torque_nm"]) <= P.torque_limit_nm + 1e-9)
    weak = episode("antiresonance", reference=ref, duration_s=3.0, params={"torque_limit_nm": 5.0})
    assert np.all(np.isfinite(weak.reward))
    assert np.abs(weak.info["input_torque_nm"]).max() <= 5.0 + 1e-9


def test_peak_torque_on_10_degree_references_stays_below_the_limit():
    for f in (1.0, 2.0, 3.0, 3.5):
        k0 = float(analysis.clamp_stiffness(analysis.antiresonance_stiffness(f)))
        ep = episode("antiresonance", reference={"kind": "sine", "frequency_hz": f, "amplitude_deg": 10.0}, k0=k0,
                     duration_s=4.0)
        assert np.abs(ep.info["input_torque_nm"]).max() < 0.8 * P.torque_limit_nm, f


def _direct_simulation(k, control_hz, steps, friction=False, mode="none"):
    """Independent loop over the pure functions: no env, no policy object."""
    plant, nominal, fr = P.plant_vector(friction), P.plant_vector(False), P.plant_vector(True)
    mech = P.mechanism_vector()
    period = 1.0 / control_hz
    ref = Sine(math.radians(10.0), 2.0).sample(np.arange(steps + 1) * period)
    x = float(length_of(k))
    r0 = ref[0]
    lt = P.I_rp * r0[2] + P.mgla * math.sin(r0[0])
    dlt = P.I_rp * r0[3] + P.mgla * math.cos(r0[0]) * r0[1]
    s = np.array([r0[0], r0[1], r0[0] + lt / k, r0[1] + dlt / k])
    q_o = []
    for n in range(steps):
        r = ref[n]
        kk = float(stiffness_of(x))
        u = fl_torque(s[0], s[1], s[2], s[3], kk, r[0], r[1], r[2], r[3], r[4], nominal, *P.control_gains, 0.0, 0.0)
        u = compensate_friction(u, s[0], s[2], s[3], kk, fr, FRICTION_MODES.index(mode), period)
        tau = min(max(u, -P.torque_limit_nm), P.torque_limit_nm)
        s, x, _ = control_step(s, x, tau, x, plant, mech, period / 10, 10)
        q_o.append(s[0])
    return np.array(q_o)


@pytest.mark.parametrize("friction", [False, True])
def test_baseline_through_env_matches_direct_simulation(friction):
    ep = episode(K_A, k0=K_A, initial_perturbation_rad=0.0, duration_s=5.0, friction=friction)
    direct = _direct_simulation(K_A, 100.0, 500, friction, "sampled" if friction else "none")
    # the env path carries the torque as a float32 action (relative rounding 6e-8 of the limit)
    np.testing.assert_allclose(ep.link_angle_rad, direct, atol=1e-7)


def test_stiffness_task_env_equals_policy_in_full_env():
    """VTSStiffness-v0's internal baseline torque equals the policy's torque in VTS-v0."""
    kw = dict(reference=SINE_2HZ, initial_stiffness_nm_per_rad=100.0)
    full = gym.make("vts_rl/VTS-v0", **kw)
    stiff = gym.make("vts_rl/VTSStiffness-v0", **kw)
    policy = FeedbackLinearizationPolicy(full, stiffness="antiresonance")
    obs, _ = full.reset(seed=3)
    obs_s, _ = stiff.reset(seed=3)
    for _ in range(300):
        action, _ = policy.predict(obs)
        obs, r, *_ = full.step(action)
        obs_s, r_s, *_ = stiff.step(action[1:])
        # VTS-v0 receives the torque through a float32 action, the stiffness task computes it in float64
        assert r == pytest.approx(r_s, rel=1e-4, abs=1e-7)
    np.testing.assert_allclose(obs, obs_s, atol=1e-4)


def test_policy_predicts_batches_through_the_vector_env():
    venv = gym.make_vec("vts_rl/VTS-v0", num_envs=3, vectorization_mode="vector_entry_point")
    obs, _ = venv.reset(seed=0)
    policy = FeedbackLinearizationPolicy(venv, stiffness="second_mode")
    actions, state = policy.predict(obs)
    assert actions.shape == (3, 2) and actions.dtype == np.float32 and state is None
    for i in range(3):
        single = gym.make("vts_rl/VTS-v0")
        o, _ = single.reset(seed=i)
        a, _ = FeedbackLinearizationPolicy(single, stiffness="second_mode").predict(o)
        np.testing.assert_array_equal(a, actions[i])
    with pytest.raises(ValueError, match="does not match"):
        policy.predict(obs[:2])


def test_stiffness_policies_respect_the_admissible_range():
    f = np.array([0.3, 0.7, 1.0, 2.0, 3.0, 4.0, 6.0])
    t = np.zeros_like(f)
    for pol in (AntiresonanceLaw(), SecondModeLaw(), DominantSineStiffness(), ConstantStiffness(1000.0),
                PolynomialSchedule(400.0, 10.0, 0.0, 1.0)):
        k = pol(t, f, P)
        assert np.all((k >= P.stiffness_min_nm_per_rad) & (k <= P.stiffness_max_nm_per_rad)), pol
    sched = PolynomialSchedule(160.0, 60.0, 1.0, 2.0)
    np.testing.assert_allclose(sched(np.array([0.0, 1.0, 2.0, 3.0, 5.0]), f[:5], P), [160, 160, 110, 60, 60])


@pytest.mark.parametrize("spec, fragment", [("soft", "stiffness must be one of"), (-3.0, "positive number"),
                                            (True, "policy name")])
def test_bad_stiffness_specs_are_named(spec, fragment):
    with pytest.raises(ValueError, match=fragment):
        make_stiffness_policy(spec)


def test_policy_needs_a_vts_env():
    with pytest.raises(ValueError, match="needs a vts_rl environment"):
        FeedbackLinearizationPolicy(gym.make("Pendulum-v1"))


def test_the_oracle_knows_the_whole_reference_and_beats_the_dominant_sine_on_a_multisine():
    multisine = {"kind": "multisine", "amplitudes_deg": [7.0, 3.0], "frequencies_hz": [1.5, 2.7],
                 "phases_rad": [0.0, 0.0]}
    oracle = episode("oracle", reference=multisine)
    dominant = episode("dominant_sine", reference=multisine)
    k_best, _ = analysis.best_constant_stiffness(make_reference(multisine))
    assert oracle.info["stiffness_nm_per_rad"][-1] == pytest.approx(k_best, abs=0.5)
    assert energy_j(oracle) < 0.25 * energy_j(dominant)


def test_a_controller_in_physical_units_runs_through_the_one_adapter():
    from vts_rl.baselines import Controller, ControllerPolicy, FeedbackLinearizationController

    class HoldStiffnessPD(Controller):
        """A PD on the link error at a held stiffness: reads only ControllerInputs."""

        def stiffness_command(self, inputs):
            return np.full(len(inputs.time_s), 150.0)

        def torque(self, inputs, stiffness_command_nm_per_rad):
            err = inputs.reference[:, 0] - inputs.measured_state[:, 0]
            return 40.0 * err - 1.0 * inputs.measured_state[:, 3]

    env = gym.make("vts_rl/VTS-v0", reference={"kind": "sine", "frequency_hz": 1.0, "amplitude_deg": 5.0},
                   max_episode_steps=200)
    ep = run_episode(env, ControllerPolicy(env, HoldStiffnessPD()), seed=0)
    assert ep.steps == 200
    assert np.all(np.abs(ep.info["stiffness_nm_per_rad"][-50:] - 150.0) < 1e-3)  # the bearing reached it
    inputs = env.unwrapped.controller_inputs()
    b = env.unwrapped.batch
    np.testing.assert_array_equal(inputs.measured_state, b.meas)
    np.testing.assert_array_equal(inputs.reference, b.reference_now())
    assert inputs.horizon_s == pytest.approx(10.0)  # the registry's 1000 steps (the env itself has no limit)
    # the feedback-linearization controller through the adapter is the baseline policy
    a = gym.make("vts_rl/VTS-v0", max_episode_steps=100)
    c = gym.make("vts_rl/VTS-v0", max_episode_steps=100)
    pa = FeedbackLinearizationPolicy(a)
    pc = ControllerPolicy(c, FeedbackLinearizationController(c.unwrapped.params, 0.01, "antiresonance", "none"))
    oa, _ = a.reset(seed=3)
    oc, _ = c.reset(seed=3)
    for _ in range(100):
        xa, _ = pa.predict(oa)
        xc, _ = pc.predict(oc)
        np.testing.assert_array_equal(xa, xc)
        oa, *_ = a.step(xa)
        oc, *_ = c.step(xc)
