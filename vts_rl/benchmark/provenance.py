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

# the package's folders and files whose code decides no episode row (the report's wording); optimal_report
# is not among them: its optimum_points decide each row's energy_x_optimal
_EPISODE_CODE_EXCLUDED = ("benchmark/report.py", "benchmark/plots.py", "benchmark/readme.py", "benchmark/markdown.py",
                          "benchmark/verdicts.py", "benchmark/bootstrap.py", "benchmark/targets.py",
                          "benchmark/evaluate.py", "benchmark/provenance.py", "benchmark/cases_report.py",
                          "benchmark/cases.py", "benchmark/groups.py", "benchmark/ladder_levels.py",
                          "benchmark/rliable_stats.py", "benchmark/results_file.py", "benchmark/mpc_report.py",
                          "benchmark/distill_report.py",
                          "cli.py", "figures.py", "plotting.py", "training/", "distill/")


@functools.lru_cache(maxsize=None)  # once per process: the installed code and solutions do not change under it
def _code_digest() -> str:
    h = hashlib.sha256()
    update_digest(h, package_sources(_EPISODE_CODE_EXCLUDED))
    # every shipped optimum: which ones a suite replays depends on its baselines' errors (its tolerances),
    # known only after its episodes ran
    update_digest(h, sorted((PACKAGE / "data" / "optimal").rglob("*.npz")))
    return h.hexdigest()


def _mpc_digest(suite: Suite) -> str:
    """The shipped MPC episode files this suite replays, and which of them are missing (those it would
    compute): not the whole folder, so a campaign for another suite or method leaves the key alone."""
    from ..content_key import npz_path
    from ..mpc.campaign import suite_problems
    from ..mpc.episodes import SHIPPED, episode_key

    h = hashlib.sha256()
    for key in sorted({episode_key(p) for p in suite_problems(suite)}):
        path = npz_path(SHIPPED, key)
        h.update(key.encode() + b"\0" + (path.read_bytes() if path.is_file() else b"missing") + b"\0")
    return h.hexdigest()


def episodes_key(suite: Suite) -> str:
    """What the model-based episodes of a suite depend on: its episodes' definition (references and the
    IID draws, scenarios, seeds, length, baselines, optimum, ladders), the gate their rows carry (protocol
    and gate), and the code, shipped optima and the suite's own shipped MPC episodes that run them."""
    data = suite.as_dict()
    parts = {k: data.get(k) for k in ("references", "iid_references", "scenarios", "seeds", "episode_steps",
                                      "baselines", "optimal", "ladders", "protocol", "gate")}
    digest = hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()
    code = hashlib.sha256((_code_digest() + _mpc_digest(suite)).encode()).hexdigest()
    return f"{digest[:16]}-{code[:16]}"
