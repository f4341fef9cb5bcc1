"""Hyperparameter search with Optuna, the rl-baselines3-zoo way.

    vts-rl tune CONFIG --trials N [--storage STORAGE] [--study NAME] [--timesteps T] [--backend ray]

Each trial trains CONFIG with the algorithm's search space applied (`search_space.py`) for
`--timesteps` and reports the quick-suite score (`quick_suite.py`) at every check; Optuna's TPE
sampler proposes, its median pruner stops trials that score worse than the median of earlier
trials at the same step. The study lives in STORAGE: a journal file (the default,
OUT/study.journal; several processes on one machine may share it) or an RDB URL such as
postgresql://user@host/db (one worker command per machine against the same study). Each trial
writes OUT/trial_N/config.yaml (the config it trained: `vts-rl train` takes it unchanged) and
OUT/trial_N/tb (TensorBoard) on the machine that ran it; the study keeps each trial's config too,
so the best one is written to OUT/best_config.yaml wherever the command runs.
"""

from __future__ import annotations

import copy
import json
import math
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import yaml

from ..atomic import write_text
from ..typing_aliases import PathLike
from .config import apply_overrides, validate_config
from .search_space import trial_overrides

if TYPE_CHECKING:
    import optuna

    from ..suite_spec import Suite
    from ..training.quick_suite import QuickCheck



def open_storage(storage: str | None, out_dir: Path) -> Any:
    """An Optuna storage: an RDB URL as given, else a journal file (default OUT/study.journal)."""
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    if storage is not None and "://" in storage:
        return storage
    path = Path(storage) if storage is not None else out_dir / "study.journal"
    path.parent.mkdir(parents=True, exist_ok=True)
    return JournalStorage(JournalFileBackend(str(path)))


def open_study(storage: Any, study_name: str, sampler_seed: int | None) -> optuna.Study:
    import optuna

    return optuna.create_study(storage=storage, study_name=study_name, direction="minimize", load_if_exists=True,
                               sampler=optuna.samplers.TPESampler(seed=sampler_seed, n_startup_trials=5),
                               pruner=optuna.pruners.MedianPruner(n_startup_trials=2, n_warmup_steps=0))


def trial_config(base: dict[str, Any], trial: optuna.Trial,
                 timesteps: int | None) -> tuple[dict[str, Any], list[str]]:
    """The base config with the trial's suggestions (and the trial budget) applied, validated."""
    overrides = trial_overrides(trial, base["algo"]) + _budget(timesteps)
    config = validate_config(apply_overrides(base, overrides, origin=f"trial {trial.number}"),
                             origin=f"trial {trial.number}")
    return config, overrides


def _budget(timesteps: int | None) -> list[str]:
    """The override that gives a trial the study's budget (none: the config's own)."""
    return [] if timesteps is None else [f"total_timesteps={timesteps}"]


def _write_trial_config(trial_dir: Path, config: dict[str, Any]) -> str:
    """Create the trial's folder and write the config it trains there; returns the YAML text."""
    trial_dir.mkdir(parents=True, exist_ok=True)
    text = yaml.safe_dump(config, sort_keys=False)
    write_text(trial_dir / "config.yaml", text)
    return text


def _last_check(checks: list[QuickCheck], who: str, config: dict[str, Any]) -> QuickCheck:
    if not checks:
        raise RuntimeError(f"{who}: no quick-suite check ran; lower --check-freq below total_timesteps "
                           f"{config['total_timesteps']}")
    return checks[-1]


def run_trial(config: dict[str, Any], trial_dir: Path, check_freq: int, suite: Suite | None,
              report: Callable[[QuickCheck], bool]) -> list[QuickCheck]:
    """Train one trial's config with quick-suite checks; `report(check)` returns False to stop."""
    import torch
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.utils import set_random_seed

    from .quick_suite import quick_suite_callback
    from .runner import make_envs, new_model

    torch.set_num_threads(config["torch_threads"])
    set_random_seed(config["seed"])
    env, _ = make_envs(config, config["seed"])
    model = new_model(config, env)
    model.set_logger(configure(str(trial_dir / "tb"), ["tensorboard"]))
    callback = quick_suite_callback(config["env_id"], check_freq, suite=suite, on_check=report)
    model.learn(config["total_timesteps"], callback=callback, log_interval=1)
    return callback.checks


# Trials report their scores to the pruner by check number (1, 2, ...), not by timesteps: a check
# falls on the first rollout boundary past each multiple of --check-freq, which depends on the trial's
# train_freq and n_envs (300,000 or 300,032 steps), and the median pruner only compares values
# reported at the same step, so a trial would be judged against the few that happen to share its
# boundary (seen: a trial pruned at its last check with a score below the base config's).


def make_objective(base: dict[str, Any], out_dir: Path, timesteps: int | None, check_freq: int,
                   suite: Suite | None) -> Callable[[optuna.Trial], float]:
    def objective(trial):
        import optuna

        config, overrides = trial_config(base, trial, timesteps)
        trial_dir = out_dir / f"trial_{trial.number}"
        text = _write_trial_config(trial_dir, config)
        trial.set_user_attr("overrides", overrides)
        trial.set_user_attr("config_yaml", text)  # in the study: a worker on another machine wrote the file
        pruned = []
        reported = []

        def report(check):
            reported.append(check)
            trial.report(check.score, len(reported))  # by check number (see above make_objective)
            trial.set_user_attr("last_check", check.as_dict())
            if trial.should_prune():
                pruned.append(check)
                return False
            return True

        t0 = time.perf_counter()
        checks = run_trial(config, trial_dir, check_freq, suite, report)
        trial.set_user_attr("wall_s", time.perf_counter() - t0)
        if pruned:
            raise optuna.TrialPruned(f"score {pruned[0].score:.3f} at {pruned[0].timesteps} steps")
        return _last_check(checks, f"trial {trial.number}", config).score

    return objective


BASE_ATTR = "base"  # user attribute of the trial that trained the base config unchanged


def add_base_trial(study: optuna.Study, base: dict[str, Any], out_dir: Path, timesteps: int | None,
                   check_freq: int, suite: Suite | None) -> optuna.trial.FrozenTrial:
    """Train the base config unchanged, with the trials' budget and checks, and add it to the study as a
    finished trial without parameters (once per study): the best trial is then judged against the
    config it would replace, in the same study, and the median pruner compares trials with it too.
    TPE ignores it (it has none of the sampled parameters)."""
    import optuna

    for t in study.trials:
        if t.user_attrs.get(BASE_ATTR):
            return t
    overrides = _budget(timesteps)
    config = validate_config(apply_overrides(base, overrides, origin="base config"), origin="base config")
    trial_dir = out_dir / "base"
    text = _write_trial_config(trial_dir, config)
    t0 = time.perf_counter()
    checks = run_trial(config, trial_dir, check_freq, suite, lambda check: True)
    last = _last_check(checks, "base config", config)
    trial = optuna.trial.create_trial(
        value=last.score, params={}, distributions={},
        intermediate_values={n: c.score for n, c in enumerate(checks, start=1)},
        user_attrs={BASE_ATTR: True, "overrides": overrides, "config_yaml": text,
                    "last_check": last.as_dict(), "wall_s": time.perf_counter() - t0})
    study.add_trial(trial)
    return study.trials[-1]


def _ray_worker(storage_arg, out_dir, study_name, sampler_seed, base, timesteps, check_freq, suite):
    """One trial in a Ray task, against the shared study (one numba and torch thread)."""
    import numba

    numba.set_num_threads(1)
    study = open_study(open_storage(storage_arg, Path(out_dir)), study_name, sampler_seed)
    study.optimize(make_objective(base, Path(out_dir), timesteps, check_freq, suite), n_trials=1)


def tune(base: dict[str, Any], trials: int, out_dir: PathLike, storage: str | None = None,
         study_name: str = "vts_rl", timesteps: int | None = None, check_freq: int = 100_000,
         suite: Suite | None = None, sampler_seed: int | None = None, backend: str = "local",
         address: str | None = None, progress: bool = True, with_base: bool = False) -> optuna.Study:
    """Run `trials` trials of the study (adding to it if it exists); returns the study.

    :param base: a validated training config (the search space overrides its model_kwargs)
    :param trials: trials this call runs (other workers may add more to the same study)
    :param out_dir: folder for trial configs, TensorBoard logs, the journal and best_config.yaml
    :param storage: RDB URL or journal file path (default OUT/study.journal)
    :param study_name: the study's name in the storage (workers sharing a study give the same one)
    :param timesteps: training budget per trial (default: the config's total_timesteps)
    :param check_freq: timesteps between quick-suite checks (the pruner's steps)
    :param suite: the suite the checks run (default: the quick suite)
    :param sampler_seed: seed of the TPE sampler (None: random)
    :param backend: "local" (trials one after another in this process) or "ray" (trials as tasks)
    :param address: with backend "ray": a running cluster's address (default: a local Ray)
    :param progress: show a progress bar
    :param with_base: first train the base config unchanged as a trial of the study (`add_base_trial`;
        skipped if the study has it)
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    study = open_study(open_storage(storage, out_dir), study_name, sampler_seed)
    if with_base:
        add_base_trial(study, base, out_dir, timesteps, check_freq, suite)
    if backend == "ray":
        from ..distributed import ray_map

        ray_map(_ray_worker, [(storage, str(out_dir), study_name, None if sampler_seed is None else sampler_seed + k,
                               base, timesteps, check_freq, suite) for k in range(trials)], address=address)
        study = open_study(open_storage(storage, out_dir), study_name, sampler_seed)
    else:
        study.optimize(make_objective(base, out_dir, timesteps, check_freq, suite), n_trials=trials,
                       show_progress_bar=progress)
    write_best(study, out_dir)
    return study


def write_best(study: optuna.Study, out_dir: Path) -> Path | None:
    """Copy the best finished trial's config to OUT/best_config.yaml (with a header saying where from)."""
    import optuna

    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if not done:
        return None
    best = min(done, key=lambda t: t.value if t.value is not None else math.inf)  # complete: it has a value
    config = yaml.safe_load(best.user_attrs["config_yaml"])
    header = (f"# Best trial {best.number} of study {study.study_name!r}: quick-suite score {best.value:.4f}\n"
              f"# overrides: {json.dumps(best.user_attrs['overrides'])}\n")
    path = out_dir / "best_config.yaml"
    write_text(path, header + yaml.safe_dump(copy.deepcopy(config), sort_keys=False))
    return path


def summary_table(study: optuna.Study) -> str:
    """One line per trial: number, state, score, energy and RMS ratios to the law, steps, wall time."""
    lines = [f"{'trial':>5} {'state':9} {'score':>8} {'energy x':>9} {'RMS x':>7} {'steps':>9} {'wall [s]':>8}  params"]
    for t in study.trials:
        check = t.user_attrs.get("last_check", {})
        score = f"{t.value:.4f}" if t.value is not None else "-"
        params = "the base config, unchanged" if t.user_attrs.get(BASE_ATTR) else json.dumps(t.params)
        lines.append(f"{t.number:>5} {t.state.name:9} {score:>8} {check.get('energy_ratio', float('nan')):9.3f} "
                     f"{check.get('rms_ratio', float('nan')):7.3f} {check.get('timesteps', 0):9d} "
                     f"{t.user_attrs.get('wall_s', float('nan')):8.1f}  {params}")
    return "\n".join(lines)
