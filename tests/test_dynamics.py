import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vts_rl.dynamics import DQ_I, Q_I, Q_O, STATE_DIM, integrate, mechanical_energy_j, rhs, rk4_step, rk4_step_batch
from vts_rl.params import DEFAULT_PARAMS as P
from vts_rl.sim import control_step, control_step_batch


def test_rhs_matches_the_equations_of_physics_notes():
    plant = P.plant_vector()
    state = np.array([0.3, -0.4, -0.1, 0.7])
    k, tau = 120.0, 7.0
    d = rhs(state, tau, k, plant)
    assert d[0] == state[1] and d[2] == state[3]
    # I_rp q_o'' + mgla sin q_o + k (q_o - q_i) = 0 ; I_rm q_i'' - k (q_o - q_i) = tau
    assert P.I_rp * d[1] + P.mgla * np.sin(0.3) + k * 0.4 == pytest.approx(0.0, abs=1e-12)
    assert P.I_rm * d[3] - k * 0.4 == pytest.approx(tau)


def test_drive_friction_opposes_drive_velocity():
    plant = P.plant_vector(friction=True)
    state = np.array([0.0, 0.0, 0.0, 0.5])
    d = rhs(state, 0.0, 100.0, plant)
    expected = -(P.coulomb_friction_nm * np.tanh(0.5 / P.friction_velocity_scale_rad_per_s)
                 + P.viscous_friction_nm_s_per_rad * 0.5) / P.I_rm
    assert d[3] == pytest.approx(expected)


@pytest.mark.parametrize("friction", [False, True])
@pytest.mark.parametrize("stiffness", [50.0, 350.0])
def test_rk4_matches_solve_ivp_over_10_s(friction, stiffness):
    plant = P.plant_vector(friction=friction)
    x0 = np.array([0.3, 0.0, -0.2, 1.0])
    tau = 5.0
    traj = integrate(x0, tau, stiffness, plant, 1e-3, 10_000)
    ref = solve_ivp(lambda t, y: rhs(y, tau, stiffness, plant), (0.0, 10.0), x0, method="DOP853",
                    rtol=1e-10, atol=1e-12, t_eval=np.linspace(0.0, 10.0, 10_001))
    err = np.abs(ref.y.T - traj)[:, [Q_O, Q_I]].max()
    assert err < 1e-6


def test_unforced_frictionless_model_conserves_energy():
    plant = P.plant_vector(friction=False)
    traj = integrate(np.array([0.5, 0.0, -0.3, 2.0]), 0.0, 350.0, plant, 1e-3, 10_000)
    energy = mechanical_energy_j(traj, 350.0, plant)
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-6


def test_friction_dissipates_energy():
    plant = P.plant_vector(friction=True)
    traj = integrate(np.array([0.5, 0.0, -0.3, 2.0]), 0.0, 200.0, plant, 1e-3, 2000)
    energy = mechanical_energy_j(traj, 200.0, plant)
    assert np.all(np.diff(energy) <= 1e-9)
    assert energy[-1] < 0.5 * energy[0]


def test_batch_step_equals_single_steps():
    rng = np.random.default_rng(0)
    n = 7
    states = rng.normal(size=(n, STATE_DIM))
    tau = rng.normal(size=n) * 20
    k = rng.uniform(50, 350, size=n)
    plants = np.stack([P.plant_vector(friction=bool(i % 2)) for i in range(n)])
    batch = rk4_step_batch(states, tau, k, plants, 1e-3)
    for i in range(n):
        np.testing.assert_array_equal(batch[i], rk4_step(states[i], tau[i], k[i], plants[i], 1e-3))


def test_control_step_batch_equals_single_and_books_energy():
    rng = np.random.default_rng(1)
    n = 5
    states = rng.normal(size=(n, STATE_DIM)) * 0.2
    x = rng.uniform(P.active_length_min_m, P.active_length_max_m, size=n)
    x_cmd = rng.uniform(0.0, 0.12, size=n)
    tau = rng.normal(size=n) * 30
    plants = np.stack([P.plant_vector()] * n)
    mechs = np.stack([P.mechanism_vector()] * n)
    singles = [control_step(states[i], x[i], tau[i], x_cmd[i], plants[i], mechs[i], 1e-3, 10) for i in range(n)]
    energies = np.zeros((n, 3))
    control_step_batch(states, x, tau, x_cmd, plants, mechs, 1e-3, 10, energies)
    for i, (s, xi, e) in enumerate(singles):
        np.testing.assert_array_equal(states[i], s)
        assert x[i] == xi
        np.testing.assert_array_equal(energies[i], e)
        assert np.all(e >= 0)
        assert P.active_length_min_m <= xi <= P.active_length_max_m
        # the bearing moved at most its speed times the period
        assert abs(xi - x[i]) <= P.bearing_speed_max_m_per_s * 0.01 + 1e-15


def test_stiffness_change_books_spring_energy_change():
    """With the plant frozen (huge inertia), the work term equals the spring energy change."""
    p = P.replace(pendulum_inertia_kg_m2=1e9, motor_inertia_kg_m2=1e9)
    state = np.array([0.05, 0.0, -0.05, 0.0])
    mech = p.mechanism_vector()
    x0 = p.active_length_max_m
    new, x1, e = control_step(state, x0, 0.0, p.active_length_min_m, p.plant_vector(), mech, 1e-3, 10)
    k0, k1 = mech[0] / (x0 + mech[1]), mech[0] / (x1 + mech[1])
    assert e[2] == pytest.approx(0.5 * (k1 - k0) * 0.1 ** 2, rel=1e-6)
    expected_setting = p.bearing_friction_coeff / p.bearing_radius_m * abs(x1 - x0) * 0.1
    assert k0 * 0.999 * expected_setting <= e[1] <= k1 * expected_setting
    assert np.allclose(new[[Q_O, Q_I]], state[[Q_O, Q_I]], atol=1e-9)


def test_motion_energy_is_integral_of_abs_power():
    plant = P.plant_vector()
    state = np.array([0.0, 0.0, 0.0, 0.0])
    mech = P.mechanism_vector()
    x = 0.03
    total, fine_total = 0.0, 0.0
    s = state.copy()
    for _ in range(50):
        s_new, x, e = control_step(s, x, 10.0, x, plant, mech, 1e-3, 10)
        total += e[0]
        s = s_new
    # reference: |tau| * |q_i| travel computed by a 0.01 ms integration
    traj = integrate(state, 10.0, float(mech[0] / (x + mech[1])), plant, 1e-5, 50_000)
    fine_total = np.sum(np.abs(10.0 * traj[:-1, DQ_I])) * 1e-5
    assert total == pytest.approx(fine_total, rel=1e-3)


def test_link_torque_derivatives_are_the_time_derivatives_of_the_link_torque():
    """The one link-torque formula (`dynamics.link_torque_core`, over arrays by its ufuncs): its 2nd and 3rd
    outputs are the time derivatives of the first along a smooth motion (central differences)."""
    from vts_rl.dynamics import link_torque_ufuncs
    from vts_rl.params import DEFAULT_PARAMS as P
    from vts_rl.references import make_reference

    ref = make_reference({"kind": "multisine", "amplitudes_rad": [0.2, 0.09], "frequencies_hz": [1.3, 2.9],
                          "phases_rad": [0.0, 1.0]})
    h = 1e-4
    t = np.linspace(0.1, 2.0, 40)
    rows = [ref.sample(t + d) for d in (-h, 0.0, h)]
    out = [link_torque_ufuncs(*(r[:, j] for j in range(5)), P.I_rp, P.mgla) for r in rows]
    tau_minus, tau_0, tau_plus = (o[0] for o in out)
    for derivative, difference in ((out[1][1], (tau_plus - tau_minus) / (2 * h)),
                                   (out[1][2], (out[2][1] - out[0][1]) / (2 * h))):
        # central differences are good to h^2 f''' / 6, about 1e-6 of the signal here
        np.testing.assert_allclose(derivative, difference, rtol=0, atol=1e-5 * np.abs(derivative).max())
    np.testing.assert_allclose(tau_0, P.I_rp * rows[1][:, 2] + P.mgla * np.sin(rows[1][:, 0]), rtol=1e-15)
