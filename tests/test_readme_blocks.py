"""README's results blocks are the reports' generated text, verbatim (no sentence about winning typed by hand)."""

from pathlib import Path

import pytest

from vts_rl.benchmark.readme import markers, results_block, update_readme
from vts_rl.errors import UserError

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("report, name", [("docs/benchmark/report.md", ""), ("docs/benchmark_v2/report.md", "v2")])
def test_readme_blocks_equal_what_the_shipped_reports_generate(report, name):
    start, end = markers(name)
    readme = (ROOT / "README.md").read_text()
    block = readme.split(start, 1)[1].split(end, 1)[0]
    assert block == "\n" + results_block((ROOT / report).read_text(), report, name), (
        f"README's {name or 'main'} block is stale: python -m vts_rl.benchmark.readme {report} README.md {name}")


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
