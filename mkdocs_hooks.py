"""mkdocs hooks: pages generated at build time from what is committed (nothing is re-run).

- `<!-- leaderboard: FOLDER/results.json [compact] -->` becomes the leaderboard of that results file
  (`vts_rl.benchmark.verdicts.leaderboard_md`, or with `compact` one row per method group on all cases,
  `vts_rl.benchmark.readme.compact_leaderboard`);
- `<!-- docstring: module.Object -->` becomes that object's docstring (the env's spec lives there; it is
  Markdown in Gymnasium's style);
- in every page, "[a] [b]" (a unit after an interval, as the reports print "[deg] [CI]") is kept as text,
  not read as a reference-style link.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

MARKER = re.compile(r"<!-- leaderboard: (\S+)( compact)? -->")
DOCSTRING = re.compile(r"<!-- docstring: (\S+) -->")
ADJACENT_BRACKETS = re.compile(r"\] \[")


def on_page_markdown(markdown, page, config, files):  # noqa: ANN001, ANN201  (mkdocs' hook signature)
    from vts_rl.benchmark.readme import compact_leaderboard
    from vts_rl.benchmark.results_file import leaderboard_md

    docs = Path(config["docs_dir"])

    def table(match):
        results = json.loads((docs / match.group(1)).read_text())
        if match.group(2):
            return compact_leaderboard(results)
        body = leaderboard_md(results, match.group(1)).split("\n", 1)[1]  # without its own title
        return body.replace("\n## ", "\n### ")

    def docstring(match):
        import importlib
        import inspect

        module, _, name = match.group(1).rpartition(".")
        return inspect.getdoc(getattr(importlib.import_module(module), name)) or ""

    markdown = DOCSTRING.sub(docstring, MARKER.sub(table, markdown))
    return ADJACENT_BRACKETS.sub("] \\[", markdown)
