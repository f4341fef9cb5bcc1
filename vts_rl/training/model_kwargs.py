"""Checks of a config's `model_kwargs` before anything is built or written.

The keys are stable-baselines3 constructor arguments. Their types come from
SB3's own annotations (`int`, `float`, `bool`, `str`, unions with None, ...),
so a new SB3 argument is checked without an entry here; the ranges SB3
asserts deep inside (a batch of 0, a discount above 1) are the table
`RANGES`. `policy_kwargs` is checked against the policy class's signature the
same way. What YAML cannot express (classes, callables) is refused by name.
"""

from __future__ import annotations

import inspect
import types
import typing
from collections.abc import Callable
from typing import Any, Sequence

from ..errors import check_number, is_number

# key: (integer, low, high, low_open); `None` bounds are open ends
RANGES: dict[str, tuple[bool, float | None, float | None, bool]] = {
    "n_steps": (True, 1, None, False), "batch_size": (True, 1, None, False), "n_epochs": (True, 1, None, False),
    "buffer_size": (True, 1, None, False), "learning_starts": (True, 0, None, False),
    "gradient_steps": (True, -1, None, False), "policy_delay": (True, 1, None, False),
    "target_update_interval": (True, 1, None, False), "stats_window_size": (True, 1, None, False),
    "sde_sample_freq": (True, -1, None, False), "top_quantiles_to_drop_per_net": (True, 0, None, False),
    "gamma": (False, 0, 1, False), "gae_lambda": (False, 0, 1, False), "tau": (False, 0, 1, True),
    "learning_rate": (False, 0, None, True), "clip_range": (False, 0, None, True),
    "clip_range_vf": (False, 0, None, True), "ent_coef": (False, 0, None, False), "vf_coef": (False, 0, None, False),
    "max_grad_norm": (False, 0, None, True), "target_kl": (False, 0, None, True),
    "target_policy_noise": (False, 0, None, False), "target_noise_clip": (False, 0, None, False),
}
POLICY_RANGES: dict[str, tuple[bool, float | None, float | None, bool]] = {
    "n_critics": (True, 1, None, False), "n_quantiles": (True, 1, None, False),
    "clip_mean": (False, 0, None, True),
}
TRAINER_KEYS = ("env", "seed", "tensorboard_log", "verbose", "device", "_init_setup_model")
# handled by the config module itself (YAML forms of objects)
SPECIAL_KEYS = ("policy", "policy_kwargs", "action_noise", "temporal_smoothness", "critic_warmup_steps")
POLICY_SET_BY_ALGO = ("observation_space", "action_space", "lr_schedule")


class _NotFromYaml(Exception):
    """The annotation names objects (classes, callables) that a YAML value cannot be."""


def _union_args(annotation) -> tuple | None:
    if isinstance(annotation, types.UnionType) or typing.get_origin(annotation) is typing.Union:
        return typing.get_args(annotation)
    return None


def _accepts(annotation, value) -> bool:
    """Whether the YAML `value` fits SB3's `annotation` (unknown annotations accept anything)."""
    args = _union_args(annotation)
    if args is not None:
        fits = []
        for arg in args:
            try:
                fits.append(_accepts(arg, value))
            except _NotFromYaml:
                fits.append(False)
        return any(fits)
    origin = typing.get_origin(annotation) or annotation
    if annotation is type(None):
        return value is None
    if origin is bool:
        return isinstance(value, bool)
    if origin is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if origin is float:
        return is_number(value)
    if origin is str:
        return isinstance(value, str)
    if origin is dict:
        return isinstance(value, dict)
    if origin in (list, tuple):
        return isinstance(value, list)
    if origin is type or origin is Callable or inspect.isclass(origin):
        raise _NotFromYaml
    return True


def _describe(annotation) -> str:
    args = _union_args(annotation)
    if args is not None:
        names = [_describe(a) for a in args if a is type(None) or not _only_objects(a)]
        return " or ".join(n for n in names if n)
    if annotation is type(None):
        return "null"
    origin = typing.get_origin(annotation) or annotation
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string", dict: "a mapping",
            list: "a list", tuple: "a list"}.get(origin, getattr(origin, "__name__", str(origin)))


def _only_objects(annotation) -> bool:
    try:
        _accepts(annotation, object())
    except _NotFromYaml:
        return True
    return False


def check_by_annotation(key: str, value: Any, annotation: Any, where: str, error: type[Exception]) -> None:
    """Raise `error` unless `value` is a YAML value of SB3's annotated type (with the RANGES bound)."""
    try:
        ok = _accepts(annotation, value)
    except _NotFromYaml:
        raise error(f"{where} names a Python object ({_describe(annotation)}); it cannot be set from YAML") from None
    if not ok:
        args = _union_args(annotation) or (annotation,)
        if all(_only_objects(a) for a in args if a is not type(None)):
            raise error(f"{where} names a Python object; it cannot be set from YAML, got {value!r}")
        raise error(f"{where} must be {_describe(annotation)}, got {value!r}")


def check_range(key: str, value: Any, ranges: dict[str, Any], where: str, error: type[Exception]) -> None:
    if key in ranges and is_number(value):
        integer, low, high, low_open = ranges[key]
        check_number(value, where, integer=integer, low=low, high=high, low_open=low_open, error=error)


def init_annotations(cls: type[Any]) -> dict[str, Any]:
    """Parameter name -> annotation of `cls.__init__` (inspect.empty when unannotated)."""
    return {k: p.annotation for k, p in inspect.signature(cls.__init__).parameters.items() if k != "self"}


def check_policy_kwargs(policy_class: type[Any], policy_kwargs: dict[str, Any], prefix: str, error: type[Exception],
                        names_for_activation: Sequence[str]) -> None:
    """Keys of the policy's constructor, YAML-typed; activation names and net_arch shapes."""
    params = init_annotations(policy_class)
    for key, value in policy_kwargs.items():
        where = f"{prefix}.{key}"
        if key in POLICY_SET_BY_ALGO or key not in params:
            known = [k for k in params if k not in POLICY_SET_BY_ALGO]
            raise error(f"{where}: unknown key for {policy_class.__name__}; known: {', '.join(known)}")
        if key == "activation_fn":
            if value not in names_for_activation:
                raise error(f"{where} must be one of {', '.join(names_for_activation)}, got {value!r}")
            continue
        if key == "net_arch":
            _check_net_arch(value, where, error)
            continue
        check_by_annotation(key, value, params[key], where, error)
        check_range(key, value, POLICY_RANGES, where, error)


def _check_net_arch(value, where: str, error) -> None:
    layers = list(value.values()) if isinstance(value, dict) else [value]
    ok = (isinstance(value, list) or (isinstance(value, dict) and value and set(value) <= {"pi", "vf", "qf"}))
    ok = ok and all(isinstance(layer, list) and all(
        isinstance(n, int) and not isinstance(n, bool) and n >= 1 for n in layer) for layer in layers)
    if not ok:
        raise error(f"{where} must be a list of layer widths (integers >= 1) or a mapping of pi/vf/qf to such "
                    f"lists, got {value!r}")
