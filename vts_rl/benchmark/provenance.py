"""What a suite's model-based episodes depend on, as one key (`episodes_key`), written into results.json.

`vts-rl evaluate` reuses a report's baseline episodes only where its key equals the current one.
"""

from __future__ import annotations

import functools
import hashlib
import json
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..suite_spec import Suite

# the package's folders and files whose code decides an episode (the report's wording does not)
_EPISODE_CODE_EXCLUDED = ("benchmark/report.py", "benchmark/plots.py", "benchmark/readme.py", "benchmark/markdown.py",
                          "benchmark/verdicts.py", "benchmark/targets.py", "benchmark/optimal_report.py",
                          "benchmark/evaluate.py", "benchmark/provenance.py", "benchmark/cases_report.py",
                          "benchmark/cases.py", "benchmark/groups.py", "benchmark/rliable_stats.py",
                          "benchmark/results_file.py", "benchmark/mpc_report.py", "benchmark/distill_report.py",
                          "cli.py", "figures.py", "plotting.py", "training/", "distill/")


@functools.lru_cache(maxsize=None)  # once per process: the installed code and solutions do not change under it
def _code_digest() -> str:
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if any(rel == ex or (ex.endswith("/") and rel.startswith(ex)) for ex in _EPISODE_CODE_EXCLUDED):
            continue
        h.update(rel.encode() + b"\0" + path.read_bytes() + b"\0")
    for path in sorted((root / "data").rglob("*.npz")):  # the shipped optima the report replays
        h.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def episodes_key(suite: Suite) -> str:
    """What the model-based episodes of a suite depend on: its episodes' definition (references and the
    IID draws, scenarios, seeds, length, baselines, optimum, ladders), the gate their rows carry (protocol
    and gate), and the code and shipped solutions that run them."""
    data = suite.as_dict()
    parts = {k: data.get(k) for k in ("references", "iid_references", "scenarios", "seeds", "episode_steps",
                                      "baselines", "optimal", "ladders", "protocol", "gate")}
    digest = hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()
    return f"{digest[:16]}-{_code_digest()[:16]}"
