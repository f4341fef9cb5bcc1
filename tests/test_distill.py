"""Behaviour cloning + DAgger from a model-based teacher (`vts_rl.distill`) and RL fine-tuning from it."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from vts_rl.cli import main as cli_main
from vts_rl.distill import distill, load_distill_config
from vts_rl.distill.config import DistillConfigError

# one reference: a few hundred steps of the teacher teach its one constant stiffness
SINE = {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}
STUDENT = {"env_id": "vts_rl/VTSStiffness-v0", "env_kwargs": {"reference": SINE, "reward_shape": "log"},
           "algo": "ppo", "n_envs": 4, "total_timesteps": 256, "seed": 0,
           "normalize": {"norm_obs": True, "norm_reward": True}, "torch_threads": 1, "checkpoint_freq": 10_000,
           "eval": {"freq": 10_000, "episodes": 1},
           "model_kwargs": {"policy": "MlpPolicy", "n_steps": 64, "batch_size": 64, "n_epochs": 1,
                            "policy_kwargs": {"net_arch": [16, 16], "log_std_init": -2.0},
                            "temporal_smoothness": 1.0}}
DISTILL = {"student": "student.yaml", "teacher": "oracle", "rounds": 2, "steps_per_round": 800,
           "beta": [1.0, 0.5], "fit": {"epochs": 3, "batch_size": 256, "learning_rate": 0.003}, "seed": 0}


def _write(tmp_path: Path, distill_cfg: dict | None = None, student: dict | None = None) -> Path:
    (tmp_path / "student.yaml").write_text(yaml.safe_dump(student or STUDENT))
    path = tmp_path / "distill.yaml"
    path.write_text(yaml.safe_dump(distill_cfg or DISTILL))
    return path


@pytest.fixture(scope="module")
def distilled(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("distill")
    out = tmp / "agent"
    assert cli_main(["distill", str(_write(tmp)), "--out", str(out), "--quiet"]) == 0
    return out


def test_a_distilled_agent_is_an_ordinary_agent_that_imitates_its_teacher(distilled):
    import json

    from vts_rl.agents import load_agent
    from vts_rl.benchmark.metrics import batch_metrics
    from vts_rl.methods import BASELINES, Method
    from vts_rl.suite_spec import ReferenceSpec

    for name in ("final_model.zip", "vecnormalize.pkl", "config.yaml", "distill.yaml", "distill.json", "meta.json",
                 "command.txt"):
        assert (distilled / name).is_file(), name
    rounds = json.loads((distilled / "distill.json").read_text())["rounds"]
    assert [r["beta"] for r in rounds] == [1.0, 0.5] and rounds[1]["dataset"] == 1600
    assert 0.0 < rounds[1]["teacher_share"] < 1.0  # round 1 mixes teacher and student steps
    agent = load_agent(distilled)
    assert agent.env_id == "vts_rl/VTSStiffness-v0" and agent.normalization == "vecnormalize.pkl"
    # on a sine, the cloned stiffness is nearer the oracle's than the middle of the range the untrained
    # network starts at
    ref = [ReferenceSpec(SINE)]
    student = batch_metrics(agent.env_id, ref, [0], lambda env: agent.batch_policy(), 300, {})[0][3]
    oracle = batch_metrics("vts_rl/VTSStiffness-v0", ref, [0],
                           Method("oracle", "baseline", "vts_rl/VTSStiffness-v0", BASELINES["oracle"][1]).batch_policy,
                           300, {})[0][3]
    k_mid = 200.0
    assert abs(student["mean_stiffness_nm_per_rad"] - oracle["mean_stiffness_nm_per_rad"]) < abs(
        k_mid - oracle["mean_stiffness_nm_per_rad"])


def test_the_same_seed_gives_the_same_student_to_the_bit(distilled, tmp_path):
    import torch

    from vts_rl.agents import load_agent

    again = distill(load_distill_config(_write(tmp_path)), tmp_path / "again", progress=False)
    ours, theirs = load_agent(distilled).model.policy.state_dict(), load_agent(again).model.policy.state_dict()
    assert all(torch.equal(ours[k], theirs[k]) for k in ours)


def test_fitting_lowers_the_error_and_the_smoothness_term_smooths():
    import torch

    from vts_rl.distill.dagger import fit
    from vts_rl.envs.vector import make_sb3_vec_env
    from vts_rl.training.config import validate_config
    from vts_rl.training.runner import new_model

    config = validate_config(dict(STUDENT))
    model = new_model(config, make_sb3_vec_env(config["env_id"], 2, seed=0, **config["env_kwargs"]))
    rng = np.random.default_rng(0)
    x = rng.standard_normal((512, 17)).astype(np.float32)
    y = np.tanh(x[:, :1] + 0.5 * x[:, 1:2]).astype(np.float32)
    with torch.no_grad():
        before = float(torch.mean((model.policy.get_distribution(torch.as_tensor(x)).mode() - torch.as_tensor(y)) ** 2))
    after = fit(model.policy, x, y, epochs=30, batch_size=128, learning_rate=0.01, rng=rng)
    assert after < 0.2 * before
    # pairs of wildly different inputs: a strong smoothness weight pulls their actions together
    pairs = np.stack([np.arange(0, 512, 2), np.arange(1, 512, 2)], axis=1)

    def spread(policy):
        with torch.no_grad():
            a = policy.get_distribution(torch.as_tensor(x)).mode().numpy()[:, 0]
        return float(np.mean(np.abs(a[pairs[:, 1]] - a[pairs[:, 0]])))

    rough = spread(model.policy)
    fit(model.policy, x, y, epochs=30, batch_size=128, learning_rate=0.01, rng=rng, consecutive=pairs, smoothness=5.0)
    assert spread(model.policy) < 0.5 * rough


@pytest.mark.parametrize("change, fragment", [
    ({"colour": 1}, "unknown key 'colour'"),
    ({"teacher": "optimal"}, "teacher must be a feedback baseline"),
    ({"beta": [0.5, 0.5]}, "beta[0] must be 1"),
    ({"beta": [1.0]}, "beta must list one probability per round"),
    ({"random_hold": [0.5]}, "random_hold must list one share per round"),
    ({"random_hold": [0.5, 1.5]}, "random_hold entry"),
    ({"fit": {"epochs": 0}}, "fit.epochs"),
    ({"fit": [1]}, "fit must be a mapping"),
    ({"student": "nowhere.yaml"}, "no such training config"),
    ({"teacher_settings": [1]}, "teacher_settings must be a mapping"),
    ({"teacher_settings": {"torque_rate_weight_j_per_nm2": 1e-4}}, "teacher_settings applies to an MPC teacher"),
    ({"teacher": "mpc_h0.25", "teacher_settings": {"colour": 1}}, "unknown key 'teacher_settings.colour'"),
    ({"teacher": "mpc_h0.25", "teacher_settings": {"torque_rate_weight_j_per_nm2": -1}},
     "torque_rate_weight_j_per_nm2 must be a number >= 0"),
    ({"stiffness_label": "future"}, "stiffness_label must be one of state, schedule"),
    ({"hidden_inputs": ["colour"]}, "hidden_inputs must list distinct observation entries"),
    ({"hidden_inputs": ["stiffness", "stiffness"]}, "hidden_inputs must list distinct observation entries"),
    ({"hidden_inputs": "stiffness"}, "hidden_inputs must list distinct observation entries"),
])
def test_bad_distillation_configs_are_one_line_errors_naming_the_file_and_key(tmp_path, change, fragment):
    path = _write(tmp_path, {**DISTILL, **change})
    with pytest.raises(DistillConfigError) as info:
        load_distill_config(path)
    message = str(info.value)
    assert str(path) in message and fragment in message and "\n" not in message


def test_a_student_must_be_ppo(tmp_path):
    sac = {**STUDENT, "algo": "sac", "model_kwargs": {"policy": "MlpPolicy"}}
    with pytest.raises(DistillConfigError, match="clones into a PPO policy"):
        load_distill_config(_write(tmp_path, student=sac))


def test_rl_fine_tuning_starts_from_the_distilled_policy(distilled, tmp_path):
    from vts_rl.agents import load_agent
    from vts_rl.errors import UserError
    from vts_rl.training.config import validate_config
    from vts_rl.training.runner import make_envs, new_model, start_from, train

    # the fine-tune's own action noise (log_std_init -3), not the clone's untrained one
    kwargs = {**STUDENT["model_kwargs"], "policy_kwargs": {**STUDENT["model_kwargs"].get("policy_kwargs", {}),
                                                           "log_std_init": -3.0}}
    config = validate_config({**STUDENT, "model_kwargs": kwargs, "init_from": str(distilled)})
    env, _ = make_envs(config, 0)
    model = new_model(config, env)
    start_from(model, env, distilled)
    source = load_agent(distilled)
    obs = np.random.default_rng(1).standard_normal((16, 17)).astype(np.float32)
    ours, _ = model.predict(env.normalize_obs(obs), deterministic=True)
    theirs, _ = source.predict(obs, deterministic=True)
    np.testing.assert_array_equal(ours, theirs)
    assert np.all(model.policy.log_std.detach().numpy() == -3.0)
    assert not np.all(source.model.policy.log_std.detach().numpy() == -3.0)
    run = train(config, tmp_path / "tuned", progress_bar=False)
    assert (run / "final_model.zip").is_file() and load_agent(run).env_id == "vts_rl/VTSStiffness-v0"
    # the clone's observation statistics held through fine-tuning's rollouts
    held, original = load_agent(run).obs_rms, source.obs_rms
    np.testing.assert_allclose(held.mean, original.mean, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(held.var, original.var, rtol=1e-6)
    # the leaderboard's labels: how each agent learned, and from whom
    from vts_rl.agents import agent_lineage

    assert agent_lineage(distilled) == ("imitation", "oracle")
    assert agent_lineage(run) == ("imitation + RL", "oracle")
    assert agent_lineage(Path(__file__).resolve().parents[1] / "agents" / "ppo_vts") == ("RL", None)
    rated = tmp_path / "rated"
    rated.mkdir()
    (rated / "distill.yaml").write_text("teacher: mpc_h0.25\n"
                                        "teacher_settings: {torque_rate_weight_j_per_nm2: 1.0e-4}\n")
    assert agent_lineage(rated) == ("imitation", "mpc_h0.25 (torque_rate_weight_j_per_nm2=0.0001)")
    wider = validate_config({**STUDENT, "model_kwargs": {**STUDENT["model_kwargs"],
                                                         "policy_kwargs": {"net_arch": [32, 32]}}})
    env2, _ = make_envs(wider, 0)
    with pytest.raises(UserError, match="use the same network and env"):
        start_from(new_model(wider, env2), env2, distilled)


def test_the_shipped_distillation_configs_validate():
    root = Path(__file__).resolve().parents[1]
    paths = sorted((root / "configs" / "distill").glob("*.yaml"))
    assert paths
    for path in paths:
        cfg = load_distill_config(path)
        assert cfg["student_config"]["env_kwargs"]["scenario"] == "broad_band"


def test_the_report_checks_a_distilled_agent_against_its_teacher(distilled, tmp_path):
    """The representability row: the student's energy over its teacher's on the cases both pass,
    recomputed here from the report's own episodes."""
    import json

    from vts_rl.benchmark.report import read_episodes, write_report
    from vts_rl.benchmark.run import run_suite
    from vts_rl.benchmark.suite import validate_suite

    suite = validate_suite({"version": 1, "seeds": [0, 1], "episode_steps": 200, "scenarios": ["nominal"],
                            "references": [SINE, {**SINE, "frequency_hz": 1.5}],
                            "baselines": ["stiff", "oracle"], "agents": [str(distilled)]})
    text = write_report(tmp_path, suite, run_suite(suite)).read_text()
    assert "## Distilled agents against their teachers" in text
    (record,) = json.loads((tmp_path / "results.json").read_text())["distilled"]
    assert record["teacher"] == "oracle" and record["scenario"] == "nominal" and record["cases"] == 2
    rows = read_episodes(tmp_path)
    student = next(r["method"] for r in rows if r["method"] not in ("stiff", "oracle"))

    def case(method, frequency_hz):
        sel = [r for r in rows if r["method"] == method and r["frequency_hz"] == frequency_hz]
        rms_deg = np.mean([r["rms_error_deg"] for r in sel])
        tracks = not any(r["terminated"] for r in sel) and rms_deg <= sel[0]["gate_deg"]
        return np.mean([r["total_energy_j"] for r in sel]), tracks

    pairs = [(case(student, a), case("oracle", a)) for a in (2.0, 1.5)]
    both = [(s[0], t[0]) for s, t in pairs if s[1] and t[1]]
    assert record["teacher_passes"] == sum(t[1] for _, t in pairs) and record["compared_cases"] == len(both)
    if both:  # the IQM of two ratios with one seed is their mean
        assert abs(record["energy_ratio_iqm"] - np.mean([s / t for s, t in both])) < 1e-9


def test_random_hold_drives_episodes_by_held_random_actions_that_the_teacher_labels():
    """With random_hold the visited stiffness is not the teacher's, yet every label is the teacher's."""
    from vts_rl.distill.dagger import collect, teacher_policy
    from vts_rl.envs.observation import O_K
    from vts_rl.envs.vector import make_sb3_vec_env

    def run(share):
        env = make_sb3_vec_env("vts_rl/VTSStiffness-v0", 4, seed=0, reference=SINE, initial_stiffness_nm_per_rad=150.0)
        out = collect(env, teacher_policy("oracle", env, "vts_rl/VTSStiffness-v0"), None, None, 1.0, 4 * 150,
                      np.random.default_rng(0), share)
        env.close()
        return out

    obs, labels, _, stats = run(0.0)
    assert stats["teacher_share"] == 1.0
    held_obs, held_labels, _, held_stats = run(1.0)
    assert held_stats["teacher_share"] == 0.0
    np.testing.assert_array_equal(held_labels, labels)  # one sine, one constant stiffness: the same labels
    last = slice(-4, None)  # the copies' last step: under the teacher they all reach its stiffness
    assert np.ptp(obs[last, O_K]) < 1e-3 < np.ptp(held_obs[last, O_K])
    again = run(1.0)
    np.testing.assert_array_equal(again[0], held_obs)  # the held actions come from the seeded generator


def test_schedule_labels_are_the_teachers_own_stiffness_at_each_step_whatever_the_student_does():
    """stiffness_label: schedule. The student acts alone (beta 0); its stiffness labels are those of the
    teacher's own rollout of the same episodes, step for step, where the teacher's advice from the visited
    states differs (the MPC holds a stiffness it finds); its torque labels stay that advice."""
    from vts_rl.distill.dagger import ObsNormalizer, Schedule, collect, teacher_policy
    from vts_rl.envs.vector import make_sb3_vec_env
    from vts_rl.training.config import validate_config
    from vts_rl.training.runner import new_model

    env_id, kwargs = "vts_rl/VTS-v0", {"reference_family": {"kinds": ["sine"], "frequency_hz": [1.0, 3.0],
                                                           "amplitude_deg": [5.0, 10.0]}}
    n, steps = 2, 40

    def env():
        return make_sb3_vec_env(env_id, n, seed=5, max_episode_steps=steps, **kwargs)

    def run(schedule=None):
        e = env()
        policy_or_none, norm = (policy, normalizer) if schedule is not False else (None, None)
        out = collect(e, teacher_policy("mpc_h0.25", e, env_id), policy_or_none, norm, 1.0 if schedule is False
                      else 0.0, n * steps, np.random.default_rng(0), schedule=schedule or None)
        e.close()
        return out

    policy, normalizer = new_model(validate_config({**STUDENT, "env_id": env_id, "env_kwargs": kwargs, "n_envs": n}),
                                   env()).policy, None  # (SB3 reseeds the env it is built on)
    own_obs, own_labels, _, _ = run(False)  # the teacher alone
    normalizer = ObsNormalizer(own_obs)
    shadow = env()
    obs, labels, _, stats = run(Schedule(shadow, teacher_policy("mpc_h0.25", shadow, env_id)))
    plain_obs, plain_labels, _, _ = run()
    assert stats["teacher_share"] == 0.0 and stats["schedule_in_step"] == 1.0  # the episodes end together
    np.testing.assert_array_equal(obs, plain_obs)  # the same student's states either way
    assert np.max(np.abs(obs - own_obs)) > 0.1  # which the teacher did not visit
    np.testing.assert_array_equal(labels[:, 1], own_labels[:, 1])  # stiffness: the teacher's own schedule
    assert np.max(np.abs(plain_labels[:, 1] - labels[:, 1])) > 0.01  # not its advice from those states
    np.testing.assert_array_equal(labels[:, 0], plain_labels[:, 0])  # torque: the advice from the visited state


def test_a_schedule_copy_leaves_the_lockstep_when_only_one_side_ends():
    from vts_rl.distill.dagger import Schedule

    class Shadow:
        num_envs = 2
        action_space = type("Box", (), {"shape": (2,)})()

        def reset(self):
            return np.zeros((2, 3), dtype=np.float32)

        def step(self, action):
            return np.zeros((2, 3), dtype=np.float32), None, np.array([True, False]), None

    class Teacher:
        def predict(self, obs, deterministic=True):
            return np.full((2, 2), 0.5, dtype=np.float32), None

    schedule = Schedule(Shadow(), Teacher())
    label = np.zeros((2, 2), dtype=np.float32)
    np.testing.assert_array_equal(schedule.relabel(label), [[0, 0.5], [0, 0.5]])
    schedule.follow(np.array([True, True]))  # copy 1 ended here only: out of step
    np.testing.assert_array_equal(schedule.relabel(label), [[0, 0.5], [0, 0]])


def test_schedule_labels_need_a_task_whose_action_is_the_stiffness(tmp_path):
    residual = {**STUDENT, "env_id": "vts_rl/VTSResidual-v0"}
    path = _write(tmp_path, {**DISTILL, "stiffness_label": "schedule"}, student=residual)
    with pytest.raises(DistillConfigError, match="stiffness_label: schedule needs a task"):
        load_distill_config(path)
    cfg = load_distill_config(_write(tmp_path, {**DISTILL, "stiffness_label": "schedule"}))
    from vts_rl.distill.config import public_record

    assert public_record(cfg)["stiffness_label"] == "schedule"
    import json

    out = distill(cfg, tmp_path / "scheduled", progress=False)  # the wiring: round 1 runs the lockstep copy
    rounds = json.loads((out / "distill.json").read_text())["rounds"]
    assert "schedule_in_step" not in rounds[0] and rounds[1]["schedule_in_step"] == 1.0
    assert "stiffness_label" not in public_record(load_distill_config(_write(tmp_path)))  # the default: unrecorded


def test_a_student_with_hidden_inputs_never_reads_them(distilled, tmp_path):
    """hidden_inputs: [stiffness]: the saved actor's first-layer weights on the stiffness entry are zero after
    every fit, so its action does not move when only that entry changes; the other inputs are fitted."""
    import json

    import torch
    from stable_baselines3 import PPO

    from vts_rl.distill.config import public_record
    from vts_rl.envs.observation import O_K

    cfg = load_distill_config(_write(tmp_path, {**DISTILL, "hidden_inputs": ["stiffness"]}))
    assert public_record(cfg)["hidden_inputs"] == ["stiffness"]
    assert "hidden_inputs" not in public_record(load_distill_config(_write(tmp_path)))  # the default: unrecorded
    out = distill(cfg, tmp_path / "blind", progress=False)
    assert json.loads((out / "distill.json").read_text())["rounds"][1]["fit_mse"] < 1.0
    policy = PPO.load(out / "final_model.zip", device="cpu").policy
    first = policy.mlp_extractor.policy_net[0].weight.detach().numpy()
    assert np.all(first[:, O_K] == 0.0) and np.count_nonzero(first) == first.size - first.shape[0]
    obs = np.zeros((2, first.shape[1]), dtype=np.float32)
    obs[1, O_K] = 3.0
    with torch.no_grad():
        a = policy.get_distribution(torch.as_tensor(obs)).mode().numpy()
    np.testing.assert_array_equal(a[0], a[1])
    seeing = PPO.load(distilled / "final_model.zip", device="cpu").policy  # the same config without hidden_inputs
    assert np.all(seeing.mlp_extractor.policy_net[0].weight.detach().numpy()[:, O_K] != 0.0)
