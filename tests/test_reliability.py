"""Bad input is one line with exit status 2 and nothing on disk; bugs keep their traceback; reports are
atomic; nothing is silently lost (normalization statistics, non-finite controls)."""

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vts_rl import cli
from vts_rl.agents import load_agent
from vts_rl.benchmark import load_suite
from vts_rl.benchmark.report import read_episodes
from vts_rl.benchmark.suite import validate_suite
from vts_rl.errors import UserError
from vts_rl.evaluation import run_episode
from vts_rl.training import load_config, validate_config
from vts_rl.training.runner import make_envs, new_model

ROOT = Path(__file__).resolve().parents[1]
PPO = ROOT / "configs" / "ppo_stiffness.yaml"
TD3 = ROOT / "configs" / "td3_stiffness.yaml"
TINY_SUITE = {"version": 1, "seeds": [0], "episode_steps": 30, "scenarios": ["nominal"],
              "references": [{"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}],
              "baselines": ["antiresonance"], "agents": []}


def run_cli(args, capsys):
    """(exit status, stderr) of the CLI run in this process."""
    status = cli.main([str(a) for a in args])
    return status, capsys.readouterr().err


def assert_user_error(status, err, *fragments):
    lines = err.strip().splitlines()
    assert status == 2, err
    assert len(lines) == 1 and "error:" in lines[0], err
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


def nothing_under(folder: Path) -> bool:
    return not folder.exists() or not any(folder.iterdir())


# every bad config input the issue lists, through `vts-rl train`: (config, overrides, words of the message)
BAD_CONFIGS = [
    (PPO, ["model_kwargs.n_steps=two"], ["model_kwargs.n_steps", "'two'"]),
    (PPO, ["model_kwargs.batch_size=0"], ["model_kwargs.batch_size", "0"]),
    (PPO, ["model_kwargs.batch_size=1"], ["model_kwargs.batch_size", ">= 2"]),
    (PPO, ["model_kwargs.policy_kwargs.frobnicate=1"], ["policy_kwargs.frobnicate", "unknown key"]),
    (PPO, ["model_kwargs.policy_kwargs.net_arch=[64, 0]"], ["net_arch", "[64, 0]"]),
    (PPO, ["env_kwargs.reference={kind: sine, frequency_hz: 2, amplitude_deg: big}"], ["amplitude_deg", "'big'"]),
    (PPO, ["eval.freq=0"], ["eval.freq", "0"]),
    (PPO, ["model_kwargs.gamma=1.5"], ["model_kwargs.gamma", "1.5"]),
    (PPO, ["model_kwargs.learning_rate=-1"], ["model_kwargs.learning_rate", "-1"]),
    (PPO, ["model_kwargs.temporal_smoothness=[1, 2, 3]"], ["temporal_smoothness", "[1, 2, 3]"]),
    (PPO, ["model_kwargs.rollout_buffer_class=RolloutBuffer"], ["rollout_buffer_class", "cannot be set from YAML"]),
    (PPO, ["n_envs=0"], ["n_envs", "0"]),
    (TD3, ["model_kwargs.action_noise={type: normal, sigma: -0.1}"], ["action_noise.sigma", "-0.1"]),
    (TD3, ["model_kwargs.action_noise={type: normal, sigma: .nan}"], ["action_noise.sigma", "nan"]),
    (TD3, ["model_kwargs.train_freq=[1, steps]"], ["train_freq", "steps"]),
]


@pytest.mark.parametrize("config, overrides, fragments", BAD_CONFIGS,
                         ids=[o[0] for _, o, _ in BAD_CONFIGS])
def test_bad_config_values_are_one_line_errors_and_create_nothing(config, overrides, fragments, tmp_path, capsys):
    out = tmp_path / "run"
    status, err = run_cli(["train", config, *overrides, "--out", out, "--no-progress"], capsys)
    assert_user_error(status, err, str(config), *fragments)
    assert not out.exists()


def test_a_folder_given_as_config_is_a_one_line_error(tmp_path, capsys):
    status, err = run_cli(["train", tmp_path, "--out", tmp_path / "run"], capsys)
    assert_user_error(status, err, "is a folder")
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("content, fragment", [("", "must be a mapping"), ("a: [1,", "not valid YAML"),
                                               ("algo: ppo\n", "missing key")])
def test_resume_from_an_empty_or_broken_config_is_a_one_line_error(content, fragment, tmp_path, capsys):
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.yaml").write_text(content)
    status, err = run_cli(["train", "--resume", run], capsys)
    assert_user_error(status, err, "config.yaml", fragment)
    assert sorted(p.name for p in run.iterdir()) == ["config.yaml"]


@pytest.mark.parametrize("extra, flag", [([str(PPO)], "CONFIG"), (["--seed", "3"], "--seed"),
                                         (["--timesteps", "10"], "--timesteps")])
def test_resume_refuses_arguments_it_would_ignore(extra, flag, tmp_path, capsys):
    status, err = run_cli(["train", *extra, "--resume", tmp_path], capsys)
    assert_user_error(status, err, "--resume", flag)


def _suite_file(tmp_path, **changes):
    suite = {**TINY_SUITE, **changes}
    path = tmp_path / "suite.yaml"
    path.write_text(yaml.safe_dump(suite))
    return path


BAD_SUITES = [
    ({"references": [{"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": "big"}]}, ["references[0]", "'big'"]),
    ({"references": [{"kind": "sine", "amplitude_deg": 10.0}]}, ["references[0]", "frequency_hz"]),
    ({"agents": [5]}, ["agents", "[5]"]),
    ({"seeds": [-1]}, ["seeds", "-1"]),
    ({"scenarios": "nominal"}, ["scenarios", "'nominal'"]),
    ({"baselines": "oracle"}, ["baselines", "'oracle'"]),
    ({"version": 7}, ["version", "7"]),
    ({"episode_steps": 0}, ["episode_steps", "0"]),
    ({"references": [{"kind": "multisine", "frequencies_hz": [1.5, 2.7], "amplitudes_deg": [7, 3]},
                     {"kind": "multisine", "frequencies_hz": [1.5, 2.7], "amplitudes_deg": [3, 7]}]},
     ["references 0 and 1", "name"]),
]


@pytest.mark.parametrize("changes, fragments", BAD_SUITES, ids=[str(sorted(c)) for c, _ in BAD_SUITES])
def test_bad_suites_are_one_line_errors_and_create_nothing(changes, fragments, tmp_path, capsys):
    out = tmp_path / "report"
    status, err = run_cli(["benchmark", "--suite", _suite_file(tmp_path, **changes), "--out", out, "--quiet"], capsys)
    assert_user_error(status, err, "suite.yaml", *fragments)
    assert not out.exists()


def test_a_named_reference_tells_two_multisines_apart(tmp_path):
    refs = [{"kind": "multisine", "frequencies_hz": [1.5, 2.7], "amplitudes_deg": [7, 3], "name": "mostly 1.5 Hz"},
            {"kind": "multisine", "frequencies_hz": [1.5, 2.7], "amplitudes_deg": [3, 7], "name": "mostly 2.7 Hz"}]
    suite = load_suite(_suite_file(tmp_path, references=refs))
    from vts_rl.benchmark.suite import reference_label

    assert [reference_label(r) for r in suite.references] == ["mostly 1.5 Hz", "mostly 2.7 Hz"]


def test_report_folder_must_be_new_empty_or_a_previous_report(tmp_path, capsys):
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "notes.txt").write_text("mine")
    status, err = run_cli(["benchmark", "--suite", _suite_file(tmp_path), "--out", busy, "--quiet"], capsys)
    assert_user_error(status, err, "--out", "not a report folder")
    assert [p.name for p in busy.iterdir()] == ["notes.txt"]


def test_short_episodes_report_and_a_failed_report_leaves_the_previous_one(tmp_path, capsys, monkeypatch):
    out = tmp_path / "report"
    status, _ = run_cli(["benchmark", "--suite", _suite_file(tmp_path), "--out", out, "--quiet"], capsys)
    assert status == 0 and (out / "traces.png").is_file()  # 30-step episodes: the plots cope
    rows = read_episodes(out)
    assert rows[0]["steps"] == 30 and rows[0]["nonfinite_controls"] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    from vts_rl.benchmark import report

    def broken(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(report, "suite_plots", broken)
    with pytest.raises(RuntimeError, match="disk full"):  # not bad input: the traceback stays
        cli.main(["benchmark", "--suite", str(_suite_file(tmp_path)), "--out", str(out), "--quiet"])
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report", "suite.yaml"]  # no temporary folder left


def test_a_bug_is_not_reported_as_bad_input(monkeypatch):
    def buggy(args):
        np.zeros(2).reshape(3)  # numpy's ValueError: a bug, not a user error

    monkeypatch.setattr(cli, "_figures", buggy)
    parser_args = ["figures", "--out", "unused"]
    monkeypatch.setattr(cli, "build_parser", _parser_with(cli.build_parser, buggy))
    with pytest.raises(ValueError, match="reshape"):
        cli.main(parser_args)


def _parser_with(build, run):
    def build_parser():
        parser = build()
        sub = next(a for a in parser._actions if a.dest == "command")
        sub.choices["figures"].set_defaults(run=run)
        return parser
    return build_parser


class NaNSometimes:
    """A policy whose torque is NaN on every 7th step."""

    def __init__(self):
        self.calls = 0

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        self.calls += 1
        action = np.zeros((1, 2), dtype=np.float32)
        if self.calls % 7 == 0:
            action[0, 0] = np.nan
        return action, state


def test_non_finite_controls_are_counted_per_episode_not_hidden():
    from vts_rl.benchmark.metrics import episode_metrics

    env = gym.make("vts_rl/VTS-v0", max_episode_steps=70)
    ep = run_episode(env, NaNSometimes(), seed=0)
    metrics = episode_metrics(ep, env.unwrapped.params.torque_limit_nm)
    assert ep.steps == 70 and metrics["nonfinite_controls"] == 10
    assert np.all(np.isfinite(ep.info["input_torque_nm"]))


def test_kernel_records_a_non_finite_computed_torque():
    """A baseline torque that diverges (NaN reference derivative) is applied as 0 and recorded."""
    env = gym.make("vts_rl/VTSStiffness-v0", max_episode_steps=5)
    env.reset(seed=0)
    batch = env.unwrapped.batch
    _, _, _, _, info = env.step(np.zeros(1, dtype=np.float32))
    assert info["nonfinite_torque"] == 0.0
    batch.arrays.meas[0, 1] = np.nan  # the measured link velocity the law differentiates
    _, _, _, _, info = env.step(np.zeros(1, dtype=np.float32))
    assert info["nonfinite_torque"] == 1.0 and info["input_torque_nm"] == 0.0


# ---- normalization statistics are never lost ---------------------------------------------------------------

SMALL = ["n_envs=2", "env_kwargs.max_episode_steps=200", "eval.freq=400", "eval.episodes=1",
         "eval.env_kwargs.max_episode_steps=200", "checkpoint_freq=400", "model_kwargs.n_steps=64",
         "model_kwargs.batch_size=64", "total_timesteps=800"]


def test_best_model_and_checkpoints_carry_their_statistics(tmp_path):
    from vts_rl.training import train

    run = train(load_config(PPO, SMALL), tmp_path / "run", command=["vts-rl", "train"], progress_bar=False)
    assert (run / "best_model.zip").is_file() and (run / "best_vecnormalize.pkl").is_file()
    for ckpt in (run / "checkpoints").glob("step_*"):
        assert (ckpt / "vecnormalize.pkl").is_file()
        assert load_agent(ckpt / "model.zip").normalization == "vecnormalize.pkl"
    # an interrupted run has no final model: its best model loads with the best model's statistics
    (run / "final_model.zip").unlink()
    (run / "vecnormalize.pkl").unlink()
    agent = load_agent(run)
    assert agent.path.endswith("best_model.zip") and agent.normalization == "best_vecnormalize.pkl"
    (run / "best_vecnormalize.pkl").unlink()
    with pytest.raises(UserError, match="trained with observation normalization.*best_vecnormalize.pkl is missing"):
        load_agent(run)


def test_a_bare_sb3_zip_is_evaluated_with_algo_and_env_id(tmp_path, capsys):
    bare = tmp_path / "bare.zip"
    bare.write_bytes((ROOT / "agents" / "ppo_stiffness" / "final_model.zip").read_bytes())
    status, err = run_cli(["benchmark", "--suite", _suite_file(tmp_path), "--agents", bare, "--out",
                           tmp_path / "r1", "--quiet"], capsys)
    assert_user_error(status, err, "bare.zip", "--algo", "--env-id")
    status, err = run_cli(["benchmark", "--suite", _suite_file(tmp_path), "--agents", bare, "--algo", "ppo",
                           "--out", tmp_path / "r1", "--quiet"], capsys)
    assert_user_error(status, err, "--algo and --env-id go together")
    status, err = run_cli(["benchmark", "--suite", _suite_file(tmp_path), "--agents", bare, "--algo", "ppo",
                           "--env-id", "vts_rl/VTSStiffness-v0", "--out", tmp_path / "r2", "--quiet"], capsys)
    assert status == 0, err
    rows = read_episodes(tmp_path / "r2")
    assert {r["method"] for r in rows} == {"antiresonance", tmp_path.name}  # named by its folder
    assert {r["env_id"] for r in rows if r["kind"] == "agent"} == {"vts_rl/VTSStiffness-v0"}


# ---- property-based: mutated configs and suites ------------------------------------------------------------

BAD_VALUES = st.sampled_from(["x", "", -1, 0, 1, 0.5, 1.5, 3, -0.1, math.nan, math.inf, None, True, [], ["a"], [1, 2],
                              {}, {"a": 1}])


def _paths(tree, prefix=()):
    """Every key path of a nested mapping."""
    for key, value in tree.items():
        yield prefix + (key,)
        if isinstance(value, dict):
            yield from _paths(value, prefix + (key,))


def _mutate(tree, path, value, delete):
    import copy

    tree = copy.deepcopy(tree)
    node = tree
    for key in path[:-1]:
        node = node[key]
    if delete:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return tree


def _rejected_cleanly(exc, label, data, command, tmp_path):
    """A rejected mutation: a one-line UserError, and the CLI on the same file exits 2 writing nothing."""
    assert isinstance(exc, UserError) and len(str(exc).splitlines()) == 1, f"{label}: {type(exc).__name__}: {exc}"
    file = tmp_path / "mutated.yaml"
    file.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert cli.main(command(str(file), str(out))) == 2
    assert not out.exists()


RAW_PPO = yaml.safe_load(PPO.read_text())
PPO_PATHS = sorted(_paths(RAW_PPO))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(path=st.sampled_from(PPO_PATHS), value=BAD_VALUES, delete=st.booleans())
def test_mutated_configs_validate_or_fail_in_one_line_and_what_validates_builds(path, value, delete, tmp_path):
    config = _mutate(RAW_PPO, path, value, delete)
    try:
        resolved = validate_config(config, origin="mutated.yaml")
    except Exception as exc:
        _rejected_cleanly(exc, f"{path}={value!r} (delete={delete})", config,
                          lambda file, out: ["train", file, "--out", out, "--no-progress"], tmp_path)
        return
    env, eval_env = make_envs({**resolved, "n_envs": min(resolved["n_envs"], 4)}, resolved["seed"])
    new_model(resolved, env)  # what validates, builds: nothing left for SB3 to reject
    env.close(), eval_env.close()


RAW_SUITE = yaml.safe_load((ROOT / "configs" / "benchmark_nominal.yaml").read_text())
SUITE_PATHS = sorted(_paths(RAW_SUITE)) + [("references", 0), ("references", 8)]


def _suite_mutate(suite, path, value, delete):
    import copy

    suite = copy.deepcopy(suite)
    if path[0] == "references" and len(path) == 2:
        ref = suite["references"][path[1]]
        key = sorted(ref)[len(str(value)) % len(ref)]
        if delete:
            del ref[key]
        else:
            ref[key] = value
        return suite
    return _mutate(suite, path, value, delete)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(path=st.sampled_from(SUITE_PATHS), value=BAD_VALUES, delete=st.booleans())
def test_mutated_suites_validate_or_fail_in_one_line_and_what_validates_runs(path, value, delete, tmp_path):
    from vts_rl.benchmark.suite import methods_for, reference_label

    suite = _suite_mutate(RAW_SUITE, path, value, delete)
    try:
        resolved = validate_suite(suite, origin="mutated.yaml")
        methods_for(resolved, root=ROOT)  # agent files are checked before anything runs or is written
    except Exception as exc:
        _rejected_cleanly(exc, f"{path}={value!r} (delete={delete})", suite,
                          lambda file, out: ["benchmark", "--suite", file, "--out", out, "--quiet"], tmp_path)
        return
    labels = [reference_label(r) for r in resolved.references]
    assert len(set(labels)) == len(labels)
    for scenario in resolved.scenarios:
        for ref in resolved.reference_specs():
            env = gym.make("vts_rl/VTS-v0", scenario=scenario, reference=ref,
                           max_episode_steps=resolved.episode_steps)
            env.reset(seed=resolved.seeds[0])
            env.close()


def test_atomic_files_and_folders_get_the_mode_a_new_file_would(tmp_path):
    """Not mkstemp's private 0600 / mkdtemp's 0700: a report is readable as any file the user writes."""
    import os
    import stat

    from vts_rl.atomic import atomic_folder, write_text

    previous = os.umask(0o022)
    try:
        write_text(tmp_path / "a.md", "x")
        with atomic_folder(tmp_path / "rep") as tmp:
            write_text(tmp / "report.md", "y")
    finally:
        os.umask(previous)
    assert stat.S_IMODE((tmp_path / "a.md").stat().st_mode) == 0o644
    assert stat.S_IMODE((tmp_path / "rep").stat().st_mode) == 0o755
    assert stat.S_IMODE((tmp_path / "rep" / "report.md").stat().st_mode) == 0o644
