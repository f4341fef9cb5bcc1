"""One agent's leaderboard row on a suite, quickly: `vts-rl evaluate AGENT [AGENT ...] --suite ...`.

Only the given agents' episodes run (batched, `run.run_suite`). The model-based methods' episodes
(baselines, the optimum's replays, their ladder episodes) are taken from a report of the same suite
where nothing differs: the report's `episodes_key` (in its results.json) equals this suite's and this
code's (`episodes_key`); otherwise they run too, and the printout says which it did.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Sequence

from ..suite_spec import Suite
from ..typing_aliases import PathLike, Row
from .provenance import episodes_key

MODEL_BASED = ("baseline", "optimal")


def reusable_rows(report: PathLike, suite: Suite) -> tuple[list[Row], list[Row], list[dict]] | None:
    """(episode rows, ladder rows, the optimum's front records) of the model-based methods from a report
    folder whose results.json has this suite's `episodes_key`, else None."""
    folder = Path(report)
    try:
        results = json.loads((folder / "results.json").read_text())
    except (OSError, ValueError):
        return None
    if results.get("episodes_key") != episodes_key(suite):
        return None
    from .report import read_episodes

    rows = [r for r in read_episodes(folder) if r["kind"] in MODEL_BASED]
    names = {r["method"] for r in rows}
    ladders = (json.loads((folder / "ladders.json").read_text()) if (folder / "ladders.json").is_file() else [])
    optimal = folder / "optimal.json"
    fronts = json.loads(optimal.read_text())["fronts"] if optimal.is_file() else []
    return rows, [r for r in ladders if r["method"] in names], fronts


def find_report(suite: Suite) -> Path | None:
    """A shipped report folder (docs/*/ of the checkout) whose model-based episodes this suite may reuse."""
    from ..shipped import shipped_root

    for results in sorted((shipped_root() / "docs").glob("*/results.json")):
        if reusable_rows(results.parent, suite) is not None:
            return results.parent
    return None


def not_held_out(methods: Sequence[Any]) -> list[str]:
    """The agent groups (`groups.seed_groups`, as the leaderboard names them) with a member that trained on
    references outside the suite's training family (`Method.held_out` False)."""
    from .groups import seed_groups

    outside = {m.name for m in methods if m.kind == "agent" and m.held_out is False}
    return [group for group, members in seed_groups(methods).items() if outside & set(members)]


def suites_holding_out(methods: Sequence[Any], group: str) -> list[str]:
    """The shipped suites (configs/benchmark*.yaml) that hold every member of agent group `group` out (the
    check a suite applies to its own agents, `suite._held_out`): where its rows are a held-out result."""
    from ..methods import _cached_agent
    from ..shipped import shipped_root
    from .groups import seed_groups
    from .suite import _held_out, load_suite

    names = set(seed_groups(methods)[group])
    agents = [_cached_agent(m.agent_path, m.agent_algo, m.env_id) for m in methods if m.name in names]
    out = []
    for path in sorted((shipped_root() / "configs").glob("benchmark*.yaml")):
        suite = load_suite(path)
        if all(_held_out(suite, a) is True for a in agents):
            out.append(path.stem)
    return out


def _not_held_out_line(methods: Sequence[Any], group: str) -> str:
    holding = suites_holding_out(methods, group)
    where = (f" (shipped suites that hold it out: {', '.join(holding)}; `--suite {holding[0]}`)" if holding
             else "")
    return (f"Not held out: {group} trained on references outside the suite's training family, so some of the "
            f"suite's test references may lie inside what it trained on; its rows below are not a held-out "
            f"result{where}.")


def evaluation_lines(evaluation: dict[str, Any]) -> list[str]:
    """The printout of `evaluate_agents`: the leaderboard rows, the verdict sentences, the ladder scores."""
    from .markdown import table
    from .results_file import LEADERBOARD_COLUMNS, leaderboard_rows, verdict_lines
    from .verdicts import SPLITS

    lines = [_not_held_out_line(evaluation["methods"], name) for name in not_held_out(evaluation["methods"])]
    lines += [""] if lines else []
    for split in SPLITS:
        body = leaderboard_rows({"verdicts": evaluation["verdicts"]}, split)
        if body:
            lines += [f"Split `{split}`:", "", table(LEADERBOARD_COLUMNS, body), ""]
    lines += [""] + [f"- {line}" for line in verdict_lines(evaluation["verdicts"])]
    if evaluation["ladders"]:
        scores = ", ".join(f"{k} {v:.2f}" for k, v in evaluation["ladders"].items())
        lines += ["", f"Robustness ladder scores: {scores}"]
    return lines


def evaluate_agents(suite: Suite, agents: Sequence[PathLike], report: PathLike | None,
                    root: PathLike | None = None, algo: str | None = None, env_id: str | None = None,
                    backend: str = "local", address: str | None = None) -> dict[str, Any]:
    """The agents' verdicts against the suite's model-based methods.

    :param suite: a validated suite (its own agents are ignored)
    :param agents: agent paths (run or agent folders, model .zip); training seeds of one group are one row
    :param report: a report folder of this suite whose model-based episodes may be reused, or None
    :param root: folder the suite's relative paths are read from
    :param algo: algorithm of bare SB3 .zip files
    :param env_id: env id of bare SB3 .zip files
    :returns: {"verdicts", "ladders" (ladder summary rows of the agents), "reused" (bool), "methods"}
    """
    from .ladders import ladder_summary
    from .run import SuiteResult, _add_energy_multiples, run_suite
    from .suite import methods_for
    from .verdicts import verdicts

    bare = suite.replace(agents=[])
    reused = reusable_rows(report, bare) if report is not None else None
    if reused is None:
        result = run_suite(bare, extra_agents=agents, root=root, agent_algo=algo, agent_env_id=env_id,
                           backend=backend, address=address, solve_progress=False)
    else:
        only_agents = bare.replace(baselines=[])
        mine = run_suite(only_agents, extra_agents=agents, root=root, agent_algo=algo, agent_env_id=env_id,
                         backend=backend, address=address)
        methods = [m for m in methods_for(bare) if m.kind in MODEL_BASED] + mine.methods
        rows = [dict(r) for r in reused[0]] + mine.rows
        points = _add_energy_multiples(rows, reused[2])
        result = SuiteResult(rows, mine.traces, methods, ladders=reused[1] + mine.ladders, fronts=reused[2],
                             optimum_points=points)
    vs = verdicts(result.rows, result.methods, suite, result.optimum_points)
    agent_names = {m.name for m in result.methods if m.kind == "agent"}
    lsum = ladder_summary(result.ladders) if result.ladders and suite.ladders else {}
    return {"verdicts": vs, "reused": reused is not None, "methods": result.methods,
            "suite": {"references": suite.reference_specs(), "scenarios": list(suite.scenarios),
                      "seeds": list(suite.seeds), "protocol": suite.protocol, "gate": suite.gate.as_dict()},
            "ladders": {f"{m}/{p}": d["score"] for (m, p), d in lsum.items() if m in agent_names}}
