"""The MPC baselines: settings, a short episode that tracks and is deterministic, the cached replay equal
to the live run, the controller interface on a gym env, the benchmark's cache path and win count."""

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import vts_rl  # noqa: F401  (registers the env ids)
from vts_rl.benchmark.metrics import method_metrics
from vts_rl.benchmark.mpc_report import mpc_wins
from vts_rl.evaluation import run_episode
from vts_rl.evaluation_batch import run_batch
from vts_rl.methods import BASELINES, MPC_METHODS, Method
from vts_rl.mpc import MPCPolicy, MPCSettings
from vts_rl.mpc import episodes as mpc_episodes
from vts_rl.mpc.controller import CONVERGED
from vts_rl.suite_spec import ReferenceSpec

STEPS = 80
SINE = {"kind": "sine", "frequency_hz": 1.5, "amplitude_deg": 10.0}


@pytest.fixture(autouse=True)
def interpreted(monkeypatch, tmp_path):
    """The interpreter, not the generated C (the C takes ~35 s of gcc once per machine), and a private
    episode cache."""
    monkeypatch.setenv("VTS_RL_MPC_COMPILE", "0")
    monkeypatch.setenv(mpc_episodes.USER_CACHE_ENV, str(tmp_path / "mpc"))


def _short(method="mpc_h0.25", seed=0, steps=STEPS):
    return mpc_episodes.problem_of(method, "vts_rl/VTS-v0", {"scenario": "nominal"}, SINE, seed, steps)


@pytest.mark.parametrize("key, value", [("horizon_s", 0.0), ("substeps", 0), ("solver", "qrqp"),
                                        ("tracking_weight_w_per_rad2", float("nan")), ("max_iter", 1.5),
                                        ("torque_rate_weight_j_per_nm2", -1e-4), ("hold_cost_s", -1.0),
                                        ("hold_cost_s", float("inf"))])
def test_settings_refuse_bad_values(key, value):
    with pytest.raises(ValueError, match=key):
        MPCSettings(**{key: value})


def test_names_are_baselines():
    assert set(MPC_METHODS) <= set(BASELINES)
    assert MPCSettings(**MPC_METHODS["mpc_h0.5"]).periods(0.01) == 50
    # the methods table states what differs from the defaults: the preview, and a tracking weight set by name
    assert mpc_episodes.settings_of("mpc_h0.25_w1e4").tracking_weight_w_per_rad2 == 1e4
    assert "tracking weight 10000 W/rad^2" in BASELINES["mpc_h0.25_w1e4"][1]
    assert "0.25 s reference preview" in BASELINES["mpc_h0.25_w1e4"][1]
    assert "tracking weight" not in BASELINES["mpc_h0.25"][1]
    assert mpc_episodes.settings_of("mpc_h0.25_w1e4_r1e-4").torque_rate_weight_j_per_nm2 == 1e-4
    assert "torque-rate cost (0.0001 J/Nm^2)" in BASELINES["mpc_h0.25_w1e4_r1e-4"][1]
    assert "torque-rate" not in BASELINES["mpc_h0.25_w1e4"][1]


def test_torque_rate_term_is_absent_by_default_and_smooths_the_torque():
    from vts_rl.mpc.ocp import _nlp
    from vts_rl.optimal.model import N_MODEL

    off, on = MPCSettings(horizon_s=0.1), MPCSettings(horizon_s=0.1, torque_rate_weight_j_per_nm2=1e-3)
    # off: the problem and the settings' record are what they were before the term existed
    assert "torque_rate_weight_j_per_nm2" not in off.as_dict()
    assert on.as_dict()["torque_rate_weight_j_per_nm2"] == 1e-3
    assert _nlp(off, 0.01, 10)["p"].numel() == 5 + 10 + N_MODEL
    assert _nlp(on, 0.01, 10)["p"].numel() == 5 + 10 + N_MODEL + 1

    def torque_change_rms(settings):
        env = gym.make("vts_rl/VTS-v0", reference=SINE)
        ep = run_episode(env, MPCPolicy(env, settings), seed=0, max_steps=60)
        return float(np.sqrt(np.mean(np.diff(ep.info["input_torque_nm"][10:]) ** 2)))

    # a weight that costs 0.1 J per 10 Nm of change halves (at least) how much the torque moves per step
    assert torque_change_rms(on) < 0.5 * torque_change_rms(off)


def test_hold_term_prices_the_terminal_stiffness_as_exact_tracking_would_cost_it():
    """The hold term is `analysis.reference_motion_energy`'s integrand at the horizon's terminal stiffness,
    averaged over the previewed instants (one source for the formula: compared with it, not restated)."""
    import casadi as ca

    from vts_rl import analysis
    from vts_rl.layout import M_GIT, M_X0
    from vts_rl.mpc.ocp import HOLD_ROWS, _hold_power, _nlp, hold_terms
    from vts_rl.optimal.model import N_MODEL, model_vector
    from vts_rl.params import VTSParams
    from vts_rl.references import make_reference

    off, on = MPCSettings(horizon_s=0.1), MPCSettings(horizon_s=0.1, hold_cost_s=2.0)
    assert "hold_cost_s" not in off.as_dict() and on.as_dict()["hold_cost_s"] == 2.0  # old episode keys stay
    assert _nlp(on, 0.01, 10)["p"].numel() == 5 + 10 + N_MODEL + HOLD_ROWS * 10
    p = VTSParams()
    mech = p.mechanism_vector()
    model = model_vector(p.plant_vector(friction=False), mech)
    ref = make_reference(SINE)
    dt, n = 1e-3, 250  # 0.25 s of preview at the midpoints `reference_motion_energy` integrates at
    t = (np.arange(n) + 0.5) * dt
    window = hold_terms(ref.sample(t), p.I_rp, p.mgla)
    x, w, m = ca.SX.sym("x"), ca.SX.sym("w", HOLD_ROWS, n), ca.SX.sym("m", N_MODEL)
    power = ca.Function("power", [x, w, m], [_hold_power(x, w, m, 1e-12)])
    for k in (80.0, 160.0, 300.0):
        x_m = mech[M_GIT] / k - mech[M_X0]
        expected = analysis.reference_motion_energy(ref, k, duration_s=n * dt, params=p, dt_s=dt) / (n * dt)
        assert float(power(x_m, window, model)) == pytest.approx(float(expected), rel=1e-6)


def test_short_episode_tracks_is_deterministic_and_replays_exactly():
    live = mpc_episodes.run_live([_short(seed=0), _short(seed=1)])
    again = mpc_episodes.run_live([_short(seed=1)])
    np.testing.assert_array_equal(live[1].actions, again[0].actions)  # same seed, same actions (batch of 2 vs 1)
    for ep in live:
        assert ep.actions.shape == (STEPS, 2) and ep.actions.dtype == np.float32
        assert np.mean(ep.outcome == CONVERGED) > 0.8
        assert np.all(ep.solve_time_s > 0) and np.all(ep.iterations >= 1)
    # replaying the stored actions gives the live episodes to the bit
    from vts_rl.mpc.episodes import replay_factory, settings_of

    def live_policy(env):
        return MPCPolicy(env, settings_of("mpc_h0.25"))

    episodes_live = run_batch("vts_rl/VTS-v0", [SINE, SINE], [0, 1], live_policy, STEPS, {"scenario": "nominal"})
    episodes_replay = run_batch("vts_rl/VTS-v0", [SINE, SINE], [0, 1], replay_factory(live), STEPS,
                                {"scenario": "nominal"})
    for a, b in zip(episodes_live, episodes_replay):
        np.testing.assert_array_equal(a.link_angle_rad, b.link_angle_rad)
        for key in a.info:
            np.testing.assert_array_equal(a.info[key], b.info[key])
        error = a.link_angle_rad - a.reference_rad
        assert math.degrees(float(np.sqrt(np.mean(error[STEPS // 2:] ** 2)))) < 0.2  # tracks
        assert not a.terminated


def test_episode_files_are_compact_and_old_ones_still_read(tmp_path):
    rng = np.random.default_rng(0)
    ep = mpc_episodes.MPCEpisode(rng.uniform(-1, 1, (50, 2)).astype(np.float32), rng.uniform(1e-3, 0.05, 50),
                                 rng.integers(1, 100, 50), rng.integers(0, 3, 50), {"method": "mpc_h0.25"})
    np.testing.assert_array_equal(np.round(ep.solve_time_s * 1e6) / 1e6, ep.solve_time_s)  # whole microseconds
    path = mpc_episodes.save(tmp_path, "ab" + "0" * 62, ep)
    with np.load(path) as data:
        assert data["solve_time_us"].dtype == np.uint32 and data["outcome"].dtype == np.int8
    # the layout before: float64 seconds, int64 counts
    old = tmp_path / "old.npz"
    np.savez_compressed(old, problem=np.array('{"method": "mpc_h0.25"}'), actions=ep.actions,
                        solve_time_s=ep.solve_time_s, iterations=ep.iterations, outcome=ep.outcome)
    for loaded in (mpc_episodes.load(path), mpc_episodes.load(old)):
        for name in ("actions", "solve_time_s", "iterations", "outcome"):
            np.testing.assert_array_equal(getattr(loaded, name), getattr(ep, name))
            assert getattr(loaded, name).dtype == getattr(ep, name).dtype
        assert loaded.solver_summary() == ep.solver_summary() and loaded.problem == ep.problem


def test_controller_interface_on_a_gym_env():
    env = gym.make("vts_rl/VTS-v0", reference=SINE)
    policy = MPCPolicy(env, MPCSettings(horizon_s=0.1))
    ep = run_episode(env, policy, seed=3, max_steps=30)
    assert ep.steps == 30 and not ep.terminated
    rec = policy.mpc.records()[0]
    assert len(rec["solve_time_s"]) == 30
    # a new episode starts from a cold plan: the same seed gives the same actions again
    first = run_episode(env, policy, seed=3, max_steps=30)
    np.testing.assert_array_equal(first.info["stiffness_nm_per_rad"], ep.info["stiffness_nm_per_rad"])
    with pytest.raises(ValueError, match="full task"):
        MPCPolicy(gym.make("vts_rl/VTSStiffness-v0", reference=SINE))


def test_benchmark_computes_once_then_replays(monkeypatch):
    method = Method("mpc_h0.25", "baseline", "vts_rl/VTS-v0", BASELINES["mpc_h0.25"][1])
    refs = [ReferenceSpec.of(SINE)]
    first = method_metrics(method, refs, [0], 40, {"scenario": "nominal"})
    assert set(mpc_episodes.SOLVER_KEYS) <= set(first[0][3])

    def refuse(problems):
        raise AssertionError("a cached MPC episode was computed again")

    monkeypatch.setattr(mpc_episodes, "run_live", refuse)
    second = method_metrics(method, refs, [0], 40, {"scenario": "nominal"})
    assert second[0][3] == first[0][3]
    np.testing.assert_array_equal(second[0][2].link_angle_rad, first[0][2].link_angle_rad)


def test_wins_need_the_gate_and_less_energy():
    from vts_rl.suite_spec import Gate

    class S:
        gate = Gate()

    def row(method, ref, energy, rms, gate=0.5):
        return {"method": method, "scenario": "nominal", "reference": ref, "seed": 0, "total_energy_j": energy,
                "rms_error_deg": rms, "terminated": False, "gate_deg": gate}

    rows = [row("oracle", "a", 10.0, 0.1), row("mpc_h0.5", "a", 5.0, 0.1),      # beaten
            row("oracle", "b", 10.0, 0.1), row("mpc_h0.5", "b", 9.95, 0.1),     # within the energy tie
            row("oracle", "c", 10.0, 0.1), row("mpc_h0.5", "c", 1.0, 0.9),      # MPC fails the gate
            row("oracle", "d", 10.0, 0.9), row("mpc_h0.5", "d", 20.0, 0.1)]     # only MPC passes
    methods = [Method("oracle", "baseline", "vts_rl/VTS-v0", ""), Method("mpc_h0.5", "baseline", "vts_rl/VTS-v0", "")]
    assert mpc_wins(rows, methods, S())["mpc_h0.5"]["nominal"] == (2, 4, 3)


def test_the_readme_example_runs():
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    block = next(b.split("```", 1)[0] for b in readme.split("```python")[1:] if "MPCPolicy" in b)
    namespace: dict = {}
    exec(compile(block, "README.md", "exec"), namespace)  # noqa: S102  (the README's own example)
    assert namespace["episode"].steps == 100 and not namespace["episode"].terminated


def test_campaign_lists_every_episode_and_ladder_level(tmp_path):
    from vts_rl.benchmark.suite import validate_suite
    from vts_rl.mpc.campaign import status_lines, suite_problems

    suite = validate_suite({"version": 1, "seeds": [0, 1], "episode_steps": 20, "scenarios": ["nominal", "noise"],
                            "references": [SINE, {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 5.0}],
                            "baselines": ["antiresonance", "mpc_h0.25", "mpc_h0.5"], "agents": [],
                            "ladders": {"references": [0], "noise": [0, 0.5, 1, 2, 4]}})
    problems = suite_problems(suite)
    assert len(problems) == 2 * (2 * 2 * 2 + 5 * 1 * 2)   # methods x (scenarios x refs x seeds + levels x refs x seeds)
    assert len({mpc_episodes.episode_key(p) for p in problems}) == len(problems)
    lines = status_lines(suite, tmp_path)
    assert lines[-1] == f"0 of {len(problems)} MPC episodes cached" and lines[0].startswith("missing")


MPC_SUITES = ("benchmark_suite.yaml", "benchmark_optimal.yaml", "benchmark_v2.yaml", "benchmark_broad.yaml")
# suite: the MPC baseline whose episodes of it are being computed and ship in part (a resumable campaign; the
# suite lists the baseline once all ship, so that no command computes hours of them on a fresh clone)
MPC_IN_PROGRESS: dict[str, str] = {}


def test_every_mpc_episode_of_a_shipped_suite_ships_and_none_is_an_orphan():
    """The README's commands replay MPC episodes, never compute them on a fresh clone; the wheel carries
    no episode a shipped suite does not ask for."""
    from pathlib import Path

    from vts_rl.benchmark import load_suite
    from vts_rl.mpc.campaign import suite_problems

    root = Path(__file__).resolve().parents[1]
    keys = set()
    for name in MPC_SUITES:
        for problem in suite_problems(load_suite(root / "configs" / name)):
            key = mpc_episodes.episode_key(problem)
            assert mpc_episodes.lookup(key, []) is not None, f"{name}: MPC episode {problem} does not ship"
            keys.add(key)
    for name, method in MPC_IN_PROGRESS.items():
        suite = load_suite(root / "configs" / name)
        assert method not in suite.baselines, f"{name} lists {method}: move it to MPC_SUITES once all its episodes ship"
        with_mpc = dataclasses.replace(suite, baselines=(*suite.baselines, method))
        keys |= {mpc_episodes.episode_key(p) for p in suite_problems(with_mpc)}
    shipped = sorted(mpc_episodes.SHIPPED.rglob("*.npz"))
    assert shipped and not [p.name for p in shipped if p.stem not in keys]
    sample = mpc_episodes.load(shipped[0])
    assert mpc_episodes.episode_key(sample.problem) == shipped[0].stem


def test_a_campaign_computes_each_episode_once_though_ladders_repeat_level_0(tmp_path):
    """Level 0 of the friction, mismatch and noise ladders is one episode (env arguments {}): one task."""
    from vts_rl.benchmark.suite import validate_suite
    from vts_rl.mpc.campaign import missing_problems, suite_problems

    suite = validate_suite({"version": 1, "seeds": [0], "episode_steps": 20, "scenarios": ["nominal"],
                            "references": [SINE], "baselines": ["mpc_h0.25"], "agents": [],
                            "ladders": {"references": [0], "friction": [0, 0.5, 1, 1.5, 2],
                                        "mismatch": [0, 0.05, 0.1, 0.2, 0.3], "noise": [0, 0.5, 1, 2, 4]}})
    problems = suite_problems(suite)
    assert len(problems) == 1 + 15
    missing = missing_problems(problems, tmp_path)
    assert len(missing) == 1 + 13 == len({mpc_episodes.episode_key(p) for p in problems})
