"""Reading the project's YAML files (training configs, benchmark suites) with one-line errors."""

from __future__ import annotations

from pathlib import Path

import yaml


def read_yaml(path, what: str, missing_error=FileNotFoundError, invalid_error=ValueError):
    """Parsed content of `path`; a missing file or bad YAML raises one line naming the file.

    `what` names the file's role in the message ("config", "suite").
    """
    path = Path(path)
    try:
        return yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise missing_error(f"{path}: no such {what} file") from None
    except yaml.YAMLError as exc:
        raise invalid_error(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
