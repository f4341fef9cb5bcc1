"""What a suite's model-based episodes depend on, as one key (`episodes_key`), written into results.json.

`vts-rl evaluate` reuses a report's baseline episodes only where its key equals the current one.
"""

from __future__ import annotations

import functools
import hashlib
import json
from typing import TYPE_CHECKING

from ..source_files import PACKAGE, package_sources, update_digest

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
    h = hashlib.sha256()
    update_digest(h, package_sources(_EPISODE_CODE_EXCLUDED))
    update_digest(h, sorted((PACKAGE / "data").rglob("*.npz")))  # the shipped optima the report replays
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
