"""Reading the project's YAML files (training configs, benchmark suites) with one-line errors."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import UserError
from .typing_aliases import PathLike


def read_yaml(path: PathLike, what: str, error: type[Exception] = UserError) -> Any:
    """Parsed content of `path`; a missing, unreadable or non-YAML file raises `error` with one line
    naming the file. `what` names the file's role in the message ("config", "suite")."""
    path = Path(path)
    if path.is_dir():
        raise error(f"{path}: is a folder, not a {what} file")
    try:
        return yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise error(f"{path}: no such {what} file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot read the {what} file ({type(exc).__name__}: {exc})") from None
    except yaml.YAMLError as exc:
        raise error(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
