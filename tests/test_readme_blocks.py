"""The results page's blocks are the reports' generated text, verbatim, and README's leaderboard is the v2
results file's (no sentence or number about winning typed by hand)."""

from pathlib import Path

import pytest

from vts_rl.benchmark.readme import compact_leaderboard, markers, results_block, update_readme
from vts_rl.errors import UserError

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("report, name", [("docs/benchmark/report.md", ""), ("docs/benchmark_v2/report.md", "v2"),
                                          ("docs/benchmark_broad/report.md", "broad")])
def test_results_page_blocks_equal_what_the_shipped_reports_generate(report, name):
    start, end = markers(name)
    page = (ROOT / "docs" / "results.md").read_text()
    block = page.split(start, 1)[1].split(end, 1)[0]
    link = report.removeprefix("docs/")  # relative to the page
    assert block == "\n" + results_block((ROOT / report).read_text(), link, name), (
        f"docs/results.md's {name or 'main'} block is stale: "
        f"python -m vts_rl.benchmark.readme {report} docs/results.md {name}")


@pytest.mark.parametrize("folder, name", [("benchmark_v2", ""), ("benchmark_broad", "broad")])
def test_readme_leaderboards_are_the_results_files(folder, name):
    import json

    readme = (ROOT / "README.md").read_text()
    start, end = markers(name, "leaderboard")
    block = readme.split(start, 1)[1].split(end, 1)[0]
    results = json.loads((ROOT / "docs" / folder / "results.json").read_text())
    assert block == "\n" + compact_leaderboard(results), (
        "README's leaderboard is stale: python -m vts_rl.benchmark.readme --leaderboard "
        f"docs/{folder}/results.json README.md {name}")
    assert len(readme.splitlines()) <= 250 and len(readme) <= 15_000  # a README that fits on a few screens


def test_the_block_copies_the_verdicts_and_the_target_sentences(tmp_path):
    report = tmp_path / "report.md"
    report.write_text("# r\n\nProduced by: `vts-rl benchmark`\n\n## Verdicts\n\n- **a** wins 1 of 2.\n\n"
                      "### Leaderboard, split `all`\n\n| board |\n\n"
                      "4 episodes: 2 methods x 1 scenarios x 2 references x 1 seeds.\n\n## Methods\n\nx\n\n"
                      "## Targets\n\nintro\n\n- **a**: rms at most 0.5 deg: not met.\n\n| table |\n")
    readme = tmp_path / "README.md"
    readme.write_text("head\n<!-- results-v2:start -->\nold\n<!-- results-v2:end -->\ntail\n")
    update_readme(report, readme, "v2")
    text = readme.read_text()
    assert "old" not in text and text.startswith("head\n") and text.endswith("tail\n")
    assert "- **a** wins 1 of 2." in text and "- **a**: rms at most 0.5 deg: not met." in text
    assert "#### Leaderboard, split `all`" in text and "| board |" in text and "4 episodes: 2 methods" in text
    assert "\nx\n" not in text  # the Methods section is not copied
    assert "| table |" not in text and "produced by: `vts-rl benchmark`" in text
    with pytest.raises(UserError, match="no <!-- results:start -->"):
        update_readme(report, readme)
