"""Training at scale: quick-suite checks, Optuna studies, the Ray backend (on a local Ray, 2 CPUs)."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from vts_rl import cli
from vts_rl.training import load_config

ROOT = Path(__file__).resolve().parents[1]
SMALL_PPO = ["n_envs=2", "model_kwargs.n_steps=64", "model_kwargs.batch_size=64", "checkpoint_freq=400",
             "eval.freq=400", "eval.episodes=1", "eval.env_kwargs.max_episode_steps=100"]


@pytest.fixture
def tiny_suite(tmp_path):
    suite = {"version": 1, "seeds": [0], "episode_steps": 100, "scenarios": ["nominal"],
             "references": [{"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0},
                            {"kind": "multisine", "amplitudes_deg": [7.0, 3.0], "frequencies_hz": [1.5, 2.7],
                             "phases_rad": [0.0, 0.0]}],
             "baselines": ["antiresonance"], "agents": []}
    path = tmp_path / "tiny_suite.yaml"
    path.write_text(yaml.safe_dump(suite))
    return path


def test_a_quick_check_scores_what_the_benchmark_scores_for_the_saved_model(tmp_path, tiny_suite):
    from stable_baselines3.common.utils import set_random_seed

    from vts_rl.benchmark import load_suite, run_suite
    from vts_rl.training.config import algo_class, build_model_kwargs
    from vts_rl.training.quick_suite import quick_suite_callback
    from vts_rl.training.runner import make_envs

    config = load_config(ROOT / "configs" / "ppo_stiffness.yaml", SMALL_PPO + ["total_timesteps=256"])
    suite = load_suite(tiny_suite)
    set_random_seed(0)
    env, _ = make_envs(config, 0)
    model = algo_class("ppo")(env=env, seed=0, device="cpu", verbose=0, **build_model_kwargs(config))
    saved = tmp_path / "agent"
    saved.mkdir()

    def on_check(check):
        model.save(saved / "final_model.zip")
        env.save(str(saved / "vecnormalize.pkl"))
        return False  # stop after the first check

    callback = quick_suite_callback(config["env_id"], 128, suite=suite, on_check=on_check)
    model.learn(10_000, callback=callback)
    assert len(callback.checks) == 1 and model.num_timesteps < 10_000
    check = callback.checks[0]
    (saved / "config.yaml").write_text(yaml.safe_dump(config))
    rows = run_suite(suite, extra_agents=[str(saved)]).rows
    agent = [r for r in rows if r["kind"] == "agent"]
    law = [r for r in rows if r["method"] == "antiresonance"]
    assert check.energy_j == np.mean([r["total_energy_j"] for r in agent])
    assert check.rms_deg == np.mean([r["rms_error_deg"] for r in agent])
    assert check.law_energy_j == np.mean([r["total_energy_j"] for r in law])
    assert check.met == (check.energy_ratio < 1 and check.rms_ratio <= 1)


def _tune(tmp_path, tiny_suite, trials, extra=()):
    return cli.main(["tune", str(ROOT / "configs" / "ppo_stiffness.yaml"), *SMALL_PPO, "--trials", str(trials),
                     "--timesteps", "256", "--check-freq", "128", "--suite", str(tiny_suite), "--out",
                     str(tmp_path / "study"), "--sampler-seed", "0", "--no-progress", *extra])


def test_a_two_trial_study_writes_trials_a_journal_and_a_best_config_that_trains(tmp_path, tiny_suite, capsys):
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    assert _tune(tmp_path, tiny_suite, 2) == 0
    out = capsys.readouterr().out
    study_dir = tmp_path / "study"
    storage = JournalStorage(JournalFileBackend(str(study_dir / "study.journal")))
    study = optuna.load_study(study_name="ppo_stiffness", storage=storage)
    assert len(study.trials) == 2
    assert all(t.state in (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED) for t in study.trials)
    for t in study.trials:
        assert (study_dir / f"trial_{t.number}" / "config.yaml").is_file()
        assert list((study_dir / f"trial_{t.number}" / "tb").glob("events.out.tfevents.*"))
        assert f"{t.number:>5} {t.state.name}" in out
    best = load_config(study_dir / "best_config.yaml")  # a config `vts-rl train` takes unchanged
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    winner = min(done, key=lambda t: t.value)
    assert best["model_kwargs"]["n_epochs"] == winner.params["n_epochs"]
    assert best["total_timesteps"] == 256
    # a second worker command adds to the same study
    assert _tune(tmp_path, tiny_suite, 1) == 0
    assert len(optuna.load_study(study_name="ppo_stiffness", storage=storage).trials) == 3


def test_with_base_the_unchanged_config_is_one_finished_trial_of_the_study(tmp_path, tiny_suite, capsys):
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    assert _tune(tmp_path, tiny_suite, 1, ["--with-base"]) == 0
    assert "the base config, unchanged" in capsys.readouterr().out
    storage = JournalStorage(JournalFileBackend(str(tmp_path / "study" / "study.journal")))
    trials = optuna.load_study(study_name="ppo_stiffness", storage=storage).trials
    assert len(trials) == 2 and trials[0].user_attrs["base"] is True and trials[0].params == {}
    base = trials[0]
    assert base.state == optuna.trial.TrialState.COMPLETE and base.value == base.user_attrs["last_check"]["score"]
    # the pruner compares trials at the same step: steps are check numbers, whatever timesteps a check fell on
    # (a trial's sampled n_steps may make its rollouts longer than the budget: one check)
    assert set(base.intermediate_values) == {1, 2}
    assert set(trials[1].intermediate_values) == set(range(1, len(trials[1].intermediate_values) + 1))
    trained = yaml.safe_load((tmp_path / "study" / "base" / "config.yaml").read_text())
    expected = load_config(ROOT / "configs" / "ppo_stiffness.yaml", SMALL_PPO + ["total_timesteps=256"])
    assert trained["model_kwargs"] == expected["model_kwargs"]  # unchanged but for the budget
    assert _tune(tmp_path, tiny_suite, 1, ["--with-base"]) == 0  # a second worker: no second base trial
    trials = optuna.load_study(study_name="ppo_stiffness", storage=storage).trials
    assert len(trials) == 3 and sum(bool(t.user_attrs.get("base")) for t in trials) == 1


def test_tune_input_errors_are_one_line(tmp_path, tiny_suite, capsys):
    assert cli.main(["tune", str(ROOT / "configs" / "ppo_stiffness.yaml"), "--trials", "0"]) == 2
    assert "--trials must be >= 1" in capsys.readouterr().err
    assert not (tmp_path / "study").exists()


def test_local_solve_workers_save_each_solution_and_log_it(tmp_path, capsys, monkeypatch):
    from vts_rl.optimal import batch, cache

    probs = [batch.problem({"kind": "sine", "frequency_hz": f, "amplitude_deg": 10.0}, "nominal", 0, "exact", 20)
             for f in (1.0, 2.0)]
    for prob in probs:
        prob["initial_state"] = "free"
    solved = batch.solve_all(probs, tmp_path, jobs=2, progress=True)
    keys = [cache.problem_key(p) for p in probs]
    assert sorted(solved) == sorted(keys)
    assert all(cache.lookup(k, [tmp_path]) is not None for k in keys)
    assert not tmp_path.with_name(tmp_path.name + ".partial").exists()  # checkpoints gone once saved
    assert capsys.readouterr().out.count("Solve_Succeeded") == 2  # one line per finished solve

    def no_solving(**_):
        raise AssertionError("a cached problem was solved again")

    monkeypatch.setattr(batch, "solve", no_solving)
    again = batch.solve_all(probs, tmp_path, jobs=2, progress=True)
    assert {k: v.total_energy_j for k, v in again.items()} == {k: v.total_energy_j for k, v in solved.items()}


# ----- Ray backend on a local Ray with 2 CPUs -----
ray = pytest.importorskip("ray")


@pytest.fixture(scope="module")
def local_ray():
    from vts_rl.distributed import THREAD_ENV

    ray.init(num_cpus=2, include_dashboard=False, logging_level="ERROR", runtime_env={"env_vars": THREAD_ENV})
    yield
    ray.shutdown()


def _params(path):
    from stable_baselines3 import PPO

    return PPO.load(path, device="cpu").policy.state_dict()


def test_ray_results_arrive_as_their_tasks_finish(local_ray):
    """Callers save each result on arrival, so the slow task must not hold back the fast one."""
    import time

    from vts_rl.distributed import ray_as_completed, ray_map

    def answer_after(value, delay_s):  # local: cloudpickle sends it by value
        time.sleep(delay_s)
        return value

    tasks = [("slow", 3.0), ("fast", 0.0)]
    assert next(ray_as_completed(answer_after, tasks)) == (1, "fast")
    assert ray_map(answer_after, tasks, progress=False) == ["slow", "fast"]


def test_ray_seeds_train_what_the_local_backend_trains(tmp_path, local_ray):
    config = str(ROOT / "configs" / "ppo_stiffness.yaml")
    args = [config, *SMALL_PPO, "total_timesteps=128", "--seeds", "0-1", "--no-progress"]
    assert cli.main(["train", *args, "--out", str(tmp_path / "local")]) == 0
    assert cli.main(["train", *args, "--out", str(tmp_path / "ray"), "--backend", "ray"]) == 0
    for seed in (0, 1):
        local = _params(tmp_path / "local" / f"seed_{seed}" / "final_model.zip")
        remote = _params(tmp_path / "ray" / f"seed_{seed}" / "final_model.zip")
        assert local.keys() == remote.keys()
        assert all(torch.equal(local[k], remote[k]) for k in local)
        assert json.loads((tmp_path / "ray" / f"seed_{seed}" / "meta.json").read_text())["seed"] == seed


def test_ray_benchmark_writes_the_local_report(tmp_path, tiny_suite, local_ray):
    base = ["benchmark", "--suite", str(tiny_suite), "--quiet", "--agents", str(ROOT / "agents" / "ppo_stiffness")]
    assert cli.main([*base, "--out", str(tmp_path / "local")]) == 0
    assert cli.main([*base, "--out", str(tmp_path / "ray"), "--backend", "ray"]) == 0
    for name in ("episodes.json.gz", "episodes.csv.gz", "summary.json"):
        assert (tmp_path / "local" / name).read_bytes() == (tmp_path / "ray" / name).read_bytes(), name


def test_ray_solves_what_the_local_solver_solves(tmp_path, local_ray):
    from vts_rl.optimal import cache
    from vts_rl.optimal.batch import problem, solve_all
    from vts_rl.optimal.starts import solution_start

    prob = problem({"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}, "nominal", 0, "exact", 100)
    prob["initial_state"] = "free"
    # and one that starts from its solution (solved in a second wave)
    looser = {**prob, "tracking": {"rms_deg": 0.5}, "starts": [solution_start(cache.problem_key(prob))]}
    local = solve_all([looser, prob], tmp_path / "local", jobs=1, progress=False)
    remote = solve_all([looser, prob], tmp_path / "ray", progress=False, backend="ray")
    for key in (cache.problem_key(prob), cache.problem_key(looser)):
        assert local[key].total_energy_j == remote[key].total_energy_j
        np.testing.assert_array_equal(local[key].stiffness_nm_per_rad, remote[key].stiffness_nm_per_rad)
        assert cache.lookup(key, [tmp_path / "ray"]) is not None  # the driver saved it


def test_a_ray_task_on_another_machine_returns_the_run_files_without_checkpoints(tmp_path):
    from vts_rl.training.distributed import _train_task

    config = load_config(ROOT / "configs" / "ppo_stiffness.yaml", SMALL_PPO + ["total_timesteps=128"])
    run_dir, files = _train_task(config, str(tmp_path / "seed_0"), ["pytest"], driver_host="not-this-machine")
    assert run_dir == str(tmp_path / "seed_0") and not (tmp_path / "seed_0").exists()
    assert {"config.yaml", "meta.json", "final_model.zip", "vecnormalize.pkl", "status.json"} <= set(files)
    assert not any(name.startswith("checkpoints") for name in files)
