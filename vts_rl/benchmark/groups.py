"""Agent groups: the training seeds of one config, named after the first member's folder."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Sequence

if TYPE_CHECKING:
    from ..methods import Method


def group_name(agent_path: str) -> str:
    """A group's name from its first member's path: the folder, or the folder holding seed_N folders."""
    import re

    path = Path(agent_path)
    return path.parent.name if re.fullmatch(r"seed_?\d+", path.name) else path.name


def seed_groups(methods: Sequence[Method]) -> dict[str, list[str]]:
    """{group name: [agent method names]}: agents whose training configs are equal but for the seed.
    The group is named after its first member's folder (or the folder holding seed_N folders)."""
    import yaml

    from ..agents import _run_config

    groups: dict = {}
    names: dict = {}
    for m in methods:
        if m.kind != "agent" or m.agent_path is None:
            continue
        config, _ = _run_config(Path(m.agent_path) if Path(m.agent_path).is_file() else _model_in(m.agent_path))
        key = yaml.safe_dump({k: v for k, v in config.items() if k != "seed"}, sort_keys=True) if config else m.name
        names.setdefault(key, group_name(m.agent_path))
        groups.setdefault(key, []).append(m.name)
    return {names[k]: v for k, v in groups.items()}


def _model_in(folder) -> Path:
    from ..agents import _model_file

    return _model_file(Path(folder))
