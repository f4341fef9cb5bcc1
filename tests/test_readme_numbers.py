"""The docs' counts of what ships are checked against the checkout (protocol v3: README numbers are
generated or checked by a test); its results blocks are checked in test_readme_blocks.py."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_docs_count_the_shipped_solutions_and_agents():
    readme = (ROOT / "docs" / "getting-started.md").read_text()
    found = re.search(r"with (\d+) optimal-control solutions and (\d+) agents", readme)
    assert found, "docs/getting-started.md no longer states what the wheel carries"
    solutions = len(list((ROOT / "vts_rl" / "data" / "optimal").rglob("*.npz")))
    agents = len([p for p in (ROOT / "agents").rglob("*.zip") if "checkpoints" not in p.parts])
    assert (int(found.group(1)), int(found.group(2))) == (solutions, agents)


def test_readme_names_the_protocol_the_reports_follow():
    from vts_rl.benchmark.gate import PROTOCOL_VERSION

    readme = (ROOT / "README.md").read_text()
    assert f"protocol v{PROTOCOL_VERSION}" in readme
    for report in ("docs/benchmark/report.md", "docs/benchmark_v2/report.md"):
        assert f"protocol v{PROTOCOL_VERSION})" in (ROOT / report).read_text().splitlines()[0], report
