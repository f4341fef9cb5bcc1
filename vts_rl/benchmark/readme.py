"""Copy a report's generated verdicts into README.md, so that no sentence about winning is typed by hand.

    python -m vts_rl.benchmark.readme docs/benchmark/report.md README.md
    python -m vts_rl.benchmark.readme docs/benchmark_v2/report.md README.md v2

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

START, END = "<!-- results:start -->", "<!-- results:end -->"
TITLES = {"": "Results: where trained agents stand against the model-based side",
          "v2": "Benchmark v2: held-out test references, verdicts per case"}


def markers(name: str = "") -> tuple[str, str]:
    return (START, END) if not name else (f"<!-- results-{name}:start -->", f"<!-- results-{name}:end -->")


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


def update_readme(report_path: PathLike, readme_path: PathLike, name: str = "") -> None:
    start, end = markers(name)
    readme = Path(readme_path).read_text()
    if start not in readme or end not in readme:
        raise UserError(f"{readme_path}: no {start} ... {end} block")
    head, rest = readme.split(start, 1)
    _, tail = rest.split(end, 1)
    link = Path(report_path).as_posix()
    block = results_block(Path(report_path).read_text(), link, name)
    write_text(readme_path, head + start + "\n" + block + end + tail)


if __name__ == "__main__":
    update_readme(*sys.argv[1:4])
