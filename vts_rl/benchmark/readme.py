"""Copy a report's generated verdicts into the docs' results page and its leaderboard into README.md, so
that no sentence about winning is typed by hand.

    python -m vts_rl.benchmark.readme docs/benchmark/report.md docs/results.md
    python -m vts_rl.benchmark.readme docs/benchmark_v2/report.md docs/results.md v2
    python -m vts_rl.benchmark.readme docs/benchmark_broad/report.md docs/results.md broad
    python -m vts_rl.benchmark.readme --leaderboard docs/benchmark_v2/results.json README.md
    python -m vts_rl.benchmark.readme --leaderboard docs/benchmark_broad/results.json README.md broad

Replaces everything between `<!-- results:start -->` and `<!-- results:end -->` (with a block name
N: `<!-- results-N:start -->` ...) in the README with the report's command and its "Verdicts" section
(protocol v3: the generated verdict sentences, the leaderboard per split, the episode count), verbatim,
and the sentences of its "Targets" section where it has one.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..atomic import write_text
from ..errors import UserError
from ..typing_aliases import PathLike

TITLES = {"": "Results: where trained agents stand against the model-based side",
          "v2": "Benchmark v2: held-out test references, verdicts per case",
          "broad": "The broad_band test set: held out for agents trained on the broad family"}


def markers(name: str = "", block: str = "results") -> tuple[str, str]:
    """A generated block's markers: `<!-- results:start -->` ... `<!-- results:end -->`, with a block name
    N `<!-- results-N:start -->` ...; `block` "leaderboard" gives README's leaderboard blocks."""
    tag = f"{block}-{name}" if name else block
    return f"<!-- {tag}:start -->", f"<!-- {tag}:end -->"


def _replace_block(path: PathLike, start: str, end: str, body: str) -> None:
    """Write `body` between the markers `start` and `end` of the file at `path` (atomically)."""
    text = Path(path).read_text()
    if start not in text or end not in text:
        raise UserError(f"{path}: no {start} ... {end} block")
    head, rest = text.split(start, 1)
    _, tail = rest.split(end, 1)
    write_text(path, head + start + "\n" + body + end + tail)


def results_block(report_text: str, report_link: str, name: str = "") -> str:
    lines = report_text.splitlines()
    command = next((ln for ln in lines if ln.startswith("Produced by:")), "")
    i = lines.index("## Verdicts")
    j = next((k for k in range(i + 1, len(lines)) if lines[k].startswith("## ")), len(lines))
    answer = [ln.replace("### Leaderboard", "#### Leaderboard") for ln in lines[i + 1:j]] + _target_bullets(lines)
    out = [f"## {TITLES.get(name, name)}", "",
           f"Generated from [`{report_link}`]({report_link}) by `python -m vts_rl.benchmark.readme`; "
           f"{command[0].lower() + command[1:] if command else ''}", ""]
    return "\n".join(out + answer).rstrip() + "\n"


def _target_bullets(lines: list[str]) -> list[str]:
    """The report's "Targets" sentences (not its tables), under a heading line, or nothing."""
    if "## Targets" not in lines:
        return []
    k = lines.index("## Targets") + 1
    while k < len(lines) and not lines[k].startswith("- "):
        k += 1
    bullets = []
    while k < len(lines) and lines[k].startswith("- "):
        bullets.append(lines[k])
        k += 1
    return ["", "Targets (the report's \"Targets\" section):", ""] + bullets


def compact_leaderboard(results: dict) -> str:
    """One row per method group of a results file on all its cases: cases passed and won, the normalized
    energy score, the RMS error and x optimal, with their intervals (`results_file.leaderboard_rows`' numbers)."""
    from .results_file import count_text, interval_text, kind_text

    out = ["| method | kind | seeds | cases passed | won | normalized energy score | RMS error [deg] | x optimal |",
           "|---|---|---|---|---|---|---|---|"]
    for v in results["verdicts"]:
        d = v["all"]
        agent = v["kind"] == "agent"
        score = (f"{interval_text(d['iqm_normalized_score'], '.2f')} ({d['score_cases']})"
                 if d.get("score_cases") else "-")
        xopt = f"{interval_text(d['iqm_x_optimal'])} ({d['x_optimal_cases']})" if d.get("x_optimal_cases") else "-"
        out.append(f"| {v['group']} | {kind_text(v)} | {v['seeds']} | {count_text(d['passed'])} / {d['cases']} | "
                   f"{count_text(d['won']) if agent else '-'} | {score} | "
                   f"{interval_text(d['iqm_rms_error_deg'])} | {xopt} |")
    solved = [c for c in results.get("case_table", []) if c["optimum"] != "not solved"]
    if solved:  # the optimum's own row: its solved cases, score 1 and x optimal 1 by definition
        from scipy import stats

        name = next(m["name"] for m in results["methods"] if m["kind"] == "optimal")
        rms = [c["rms_error_deg"] for c in results["cases"] if c["method"] == name]
        passed = sum(c["optimum"] == "passes" for c in solved)
        out.append(f"| {name} | optimal | - | {passed} / {len(solved)} solved | - | 1 (by definition) | "
                   f"{stats.trim_mean(rms, 0.25):.3g} (IQM) | 1 |")
    return "\n".join(out) + "\n"


def update_leaderboard(results_path: PathLike, readme_path: PathLike, name: str = "") -> None:
    """Replace README's `<!-- leaderboard:start -->` ... `<!-- leaderboard:end -->` (with a block name N:
    `<!-- leaderboard-N:start -->` ...) with the compact table of a results file."""
    import json

    table = compact_leaderboard(json.loads(Path(results_path).read_text()))
    _replace_block(readme_path, *markers(name, "leaderboard"), table)


def update_readme(report_path: PathLike, readme_path: PathLike, name: str = "") -> None:
    import os

    link = Path(os.path.relpath(report_path, Path(readme_path).parent)).as_posix()  # from where it is read
    _replace_block(readme_path, *markers(name), results_block(Path(report_path).read_text(), link, name))


if __name__ == "__main__":
    if sys.argv[1] == "--leaderboard":
        update_leaderboard(*sys.argv[2:5])
    else:
        update_readme(*sys.argv[1:4])
