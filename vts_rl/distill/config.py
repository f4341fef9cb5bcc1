"""Distillation configs: a student (a training config) and how it learns from a teacher, one YAML file.

    student: configs/ppo_stiffness_broad.yaml   # its env, observation normalization and network; RL fine-tuning
                                             # trains it further (`init_from` in a training config)
    teacher: oracle                          # a model-based baseline by name (`methods.BASELINES`; an MPC one
                                             # advises in any task: `distill.teachers`)
    teacher_settings: {}                     # MPC teachers only: `mpc.MPCSettings` fields that differ from the
                                             # baseline's, e.g. {torque_rate_weight_j_per_nm2: 1.0e-4} (default: none)
    rounds: 4                                # round 0: behaviour cloning on the teacher's own rollouts; then DAgger
    steps_per_round: 20000                   # env steps collected per round (all copies together)
    beta: [1.0, 0.5, 0.25, 0.0]              # per round: probability that a step executes the teacher's action
    random_hold: [0.5, 0.5, 0.0, 0.0]        # optional, per round: share of episodes driven by a random action
                                             # held for the episode (the teacher still labels every state), so
                                             # the data's state is not the teacher's own (default: none)
    fit: {epochs: 10, batch_size: 1024, learning_rate: 0.001}   # supervised fit on the aggregated data;
                                             # fit.temporal_smoothness: the student's own by default
    stiffness_label: state                   # the stiffness label of a visited state: `state` (the teacher's
                                             # advice from that state, default) or `schedule` (the stiffness
                                             # the teacher commands at that step when it runs the episode
                                             # alone: a target the student's drift does not move; full and
                                             # stiffness tasks)
    hidden_inputs: [stiffness]               # optional: observation entries the student's actor never reads (its
                                             # first layer's weights on them are zero and stay zero; names:
                                             # `distill.config.SCALAR_ENTRIES`; default: none)
    seed: 0

`student` is resolved relative to the project root when it is not a file relative to the config.
Errors are one line naming the file, the key and the value.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

from ..envs.observation import O_DQ_I, O_DQ_O, O_ERR, O_K, O_Q_I, O_Q_O
from ..errors import UserError, check_number
from ..typing_aliases import PathLike
from ..yaml_files import read_yaml

KEYS = ("student", "teacher", "teacher_settings", "rounds", "steps_per_round", "beta", "random_hold", "fit", "seed",
        "student_overrides", "stiffness_label", "hidden_inputs")
STIFFNESS_LABELS = ("state", "schedule")
# the observation's scalar entries by name, for `hidden_inputs` (here, not in envs/observation.py: that file is
# part of the source every report's model-based episodes are keyed by)
SCALAR_ENTRIES = {"outer_angle": O_Q_O, "outer_velocity": O_DQ_O, "motor_angle": O_Q_I, "motor_velocity": O_DQ_I,
                  "stiffness": O_K, "tracking_error": O_ERR}
FIT_KEYS = {"epochs": 10, "batch_size": 1024, "learning_rate": 1e-3, "temporal_smoothness": None}
DEFAULTS: dict[str, Any] = {"teacher_settings": {}, "rounds": 4, "steps_per_round": 20000, "beta": None,
                            "random_hold": None, "fit": dict(FIT_KEYS), "seed": 0, "student_overrides": [],
                            "stiffness_label": "state", "hidden_inputs": []}


class DistillConfigError(UserError):
    """A bad distillation config: the message names the file and the key."""


def _student_path(value: Any, origin: Path) -> Path:
    from ..shipped import shipped_root

    if not isinstance(value, str):
        raise DistillConfigError(f"{origin}: student must be the path of a training config, got {value!r}")
    for base in (origin.parent, shipped_root()):
        path = (base / value).resolve()
        if path.is_file():
            return path
    raise DistillConfigError(f"{origin}: student {value!r}: no such training config")


def load_distill_config(path: PathLike) -> dict[str, Any]:
    """Read and validate a distillation config; the student's training config is loaded and validated too.

    :param path: the YAML file
    :returns: the resolved config, with `student_config` (the resolved training config) added
    :raises DistillConfigError: one line naming the file, key and value
    """
    origin = Path(path)
    raw = read_yaml(origin, "config", error=DistillConfigError)
    if not isinstance(raw, dict):
        raise DistillConfigError(f"{origin}: a distillation config must be a mapping of keys, got {raw!r}")
    for key in raw:
        if key not in KEYS:
            raise DistillConfigError(f"{origin}: unknown key {key!r}; known: {', '.join(KEYS)}")
    for key in ("student", "teacher"):
        if key not in raw:
            raise DistillConfigError(f"{origin}: missing key {key!r}")
    if not isinstance(raw.get("fit", {}), dict):
        raise DistillConfigError(f"{origin}: fit must be a mapping, got {raw['fit']!r}")
    cfg: dict[str, Any] = copy.deepcopy(DEFAULTS)
    cfg.update(copy.deepcopy(raw))
    cfg["fit"] = {**{k: v for k, v in FIT_KEYS.items() if v is not None}, **(raw.get("fit") or {})}
    student = _student(cfg, origin)
    _check_teacher(cfg["teacher"], student, origin)
    _check_teacher_settings(cfg["teacher"], cfg["teacher_settings"], origin)
    check_number(cfg["rounds"], f"{origin}: rounds", integer=True, low=1, high=1000, error=DistillConfigError)
    check_number(cfg["steps_per_round"], f"{origin}: steps_per_round", integer=True, low=1, error=DistillConfigError)
    check_number(cfg["seed"], f"{origin}: seed", integer=True, low=0, high=2**32 - 1, error=DistillConfigError)
    cfg["beta"] = _beta(cfg["beta"], cfg["rounds"], origin)
    cfg["random_hold"] = _random_hold(cfg["random_hold"], cfg["rounds"], origin)
    _check_fit(cfg["fit"], origin)
    _check_stiffness_label(cfg["stiffness_label"], student, origin)
    _check_hidden_inputs(cfg["hidden_inputs"], origin)
    cfg["fit"].setdefault("temporal_smoothness", student["model_kwargs"].get("temporal_smoothness", 0.0))
    cfg["student"] = str(cfg["student"])
    cfg["student_config"] = student
    return cfg


def _student(cfg: dict[str, Any], origin: Path) -> dict[str, Any]:
    from ..training.config import load_config

    student_file = _student_path(cfg["student"], origin)
    overrides = cfg["student_overrides"]
    if not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
        raise DistillConfigError(f"{origin}: student_overrides must be a list of key=value strings, got {overrides!r}")
    student = load_config(student_file, overrides)
    if student["algo"] != "ppo":
        raise DistillConfigError(f"{origin}: student {cfg['student']!r} trains {student['algo']!r}; distillation "
                                 "clones into a PPO policy (a Gaussian actor whose mean is fitted)")
    return student


def _check_teacher(teacher: Any, student: dict[str, Any], origin: Path) -> None:
    from ..methods import BASELINES, OPTIMAL

    if not isinstance(teacher, str) or teacher not in BASELINES or teacher == OPTIMAL:
        known = ", ".join(b for b in BASELINES if b != OPTIMAL)
        raise DistillConfigError(f"{origin}: teacher must be a feedback baseline ({known}), got {teacher!r}")


def _check_teacher_settings(teacher: str, settings: Any, origin: Path) -> None:
    """`teacher_settings`: a mapping of `MPCSettings` fields, for an MPC teacher only, that make valid settings."""
    import dataclasses

    from ..methods import MPC_METHODS
    from ..mpc import MPCSettings

    if not isinstance(settings, dict):
        raise DistillConfigError(f"{origin}: teacher_settings must be a mapping of MPCSettings fields, "
                                 f"got {settings!r}")
    if not settings:
        return
    if teacher not in MPC_METHODS:
        raise DistillConfigError(f"{origin}: teacher_settings applies to an MPC teacher ({', '.join(MPC_METHODS)}); "
                                 f"teacher is {teacher!r}")
    fields = [f.name for f in dataclasses.fields(MPCSettings)]
    for key in settings:
        if key not in fields:
            raise DistillConfigError(f"{origin}: unknown key 'teacher_settings.{key}'; known: {', '.join(fields)}")
    try:
        MPCSettings(**{**MPC_METHODS[teacher], **settings})
    except ValueError as err:  # the settings' own one-line message, with the file
        raise DistillConfigError(f"{origin}: teacher_settings: {err}") from None


def _check_stiffness_label(label: Any, student: dict[str, Any], origin: Path) -> None:
    """`stiffness_label`: one of STIFFNESS_LABELS; `schedule` needs an action that commands the stiffness
    itself (full and stiffness tasks; the residual task's is an offset from the env's law)."""
    from ..envs.registry import ENV_IDS

    if label not in STIFFNESS_LABELS:
        raise DistillConfigError(f"{origin}: stiffness_label must be one of {', '.join(STIFFNESS_LABELS)}, "
                                 f"got {label!r}")
    if label == "schedule" and ENV_IDS.get(student["env_id"]) == "residual":
        raise DistillConfigError(f"{origin}: stiffness_label: schedule needs a task whose action commands the "
                                 f"stiffness (full or stiffness); the student's {student['env_id']} is residual")


def _check_hidden_inputs(names: Any, origin: Path) -> None:
    """`hidden_inputs`: a list of distinct names of `SCALAR_ENTRIES`."""
    if (not isinstance(names, list) or not all(isinstance(n, str) and n in SCALAR_ENTRIES for n in names)
            or len(set(names)) < len(names)):
        raise DistillConfigError(f"{origin}: hidden_inputs must list distinct observation entries "
                                 f"({', '.join(SCALAR_ENTRIES)}), got {names!r}")


def public_record(cfg: dict[str, Any]) -> dict[str, Any]:
    """The config as distill.yaml records it: without the resolved student, and without `stiffness_label` and
    `hidden_inputs` where they are the default (records from before the keys existed stay equal)."""
    out = {k: v for k, v in cfg.items() if k != "student_config"}
    for key in ("stiffness_label", "hidden_inputs"):
        if out.get(key) == DEFAULTS[key]:
            del out[key]
    return out


def _beta(beta: Any, rounds: int, origin: Path) -> list[float]:
    if beta is None:  # imitation's default schedule: teacher only in round 0, then halving
        beta = [0.5 ** r for r in range(rounds)]
    beta = _per_round(beta, "beta", "probability", rounds, origin)
    if beta[0] != 1:
        raise DistillConfigError(f"{origin}: beta[0] must be 1 (round 0 clones the teacher's own rollouts; the "
                                 f"student has not been fitted yet), got {beta[0]!r}")
    return beta


def _random_hold(share: Any, rounds: int, origin: Path) -> list[float]:
    return [0.0] * rounds if share is None else _per_round(share, "random_hold", "share", rounds, origin)


def _per_round(values: Any, key: str, noun: str, rounds: int, origin: Path) -> list[float]:
    """A list of one number in [0, 1] per round, as floats (one-line error naming `key` otherwise)."""
    if not isinstance(values, list) or len(values) != rounds:
        raise DistillConfigError(f"{origin}: {key} must list one {noun} per round ({rounds}), got {values!r}")
    for value in values:
        check_number(value, f"{origin}: {key} entry", low=0, high=1, error=DistillConfigError)
    return [float(v) for v in values]


def _check_fit(fit: dict[str, Any], origin: Path) -> None:
    for key, value in fit.items():
        if key not in FIT_KEYS:
            raise DistillConfigError(f"{origin}: unknown key 'fit.{key}'; known: {', '.join(FIT_KEYS)}")
        if key == "temporal_smoothness":
            for v in value if isinstance(value, list) else [value]:
                check_number(v, f"{origin}: fit.temporal_smoothness entry", low=0, error=DistillConfigError)
            continue
        integer = key != "learning_rate"
        check_number(value, f"{origin}: fit.{key}", integer=integer, low=0 if not integer else 1,
                     low_open=not integer, error=DistillConfigError)
