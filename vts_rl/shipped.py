"""Where the shipped suites, configs and agents live, in a checkout or an installed wheel.

In a checkout (editable install) they are the repository's `configs/` and
`agents/`. A wheel carries copies of both under `vts_rl/data/shipped/`
(setup.py's build step), so `vts-rl benchmark --out DIR` works from any
folder after `pip install vts_rl-*.whl`. Agent paths in a suite are relative
to the folder that holds `configs/` (the project root), in both layouts.
"""

from __future__ import annotations

from pathlib import Path

from .errors import UserError

PACKAGE_DIR = Path(__file__).resolve().parent
# the main benchmark: held-out test references, every agent group over its training seeds, ladders, the optimum
# (the in-distribution v1 suite stays available by name: --suite benchmark_suite)
DEFAULT_SUITE = "configs/benchmark_v2.yaml"


def shipped_root() -> Path:
    """The folder holding `configs/` and `agents/`: the checkout, else the wheel's data copy."""
    checkout = PACKAGE_DIR.parent
    if (checkout / "pyproject.toml").is_file() and (checkout / DEFAULT_SUITE).is_file():
        return checkout
    return PACKAGE_DIR / "data" / "shipped"


def resolve_project_file(name: str, what: str) -> Path:
    """`name` as given if it exists; else the shipped file of that project-relative path
    (``configs/benchmark_nominal.yaml``) or of that name in configs/ (``benchmark_nominal``)."""
    given = Path(name)
    if given.exists():
        return given
    root = shipped_root()
    for candidate in (root / name, root / "configs" / name, root / "configs" / f"{name}.yaml"):
        if candidate.is_file():
            return candidate
    suites = what == "suite"
    known = sorted(p.stem for p in (root / "configs").glob("*.yaml") if p.stem.startswith("benchmark") == suites)
    raise UserError(f"{name}: no such {what} file here or among the shipped ones ({', '.join(known)})")


def other_checkout(suite_path: Path) -> Path | None:
    """The checkout `suite_path` lies in where that is not the one this vts_rl is imported from, else None.

    Why: a report carries the imported code's key, so a report written from checkout A with a
    vts_rl installed from checkout B (an editable install re-pointed by a CI clone) is keyed by B's code."""
    for folder in suite_path.resolve().parents:
        if (folder / "pyproject.toml").is_file() and (folder / "vts_rl" / "__init__.py").is_file():
            return None if folder == PACKAGE_DIR.parent else folder
    return None
