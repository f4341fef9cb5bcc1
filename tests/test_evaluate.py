"""`vts-rl evaluate`: one agent's row, reusing a report's model-based episodes only where its episodes_key
says nothing differs; the row equals the one a full benchmark run gives."""

import json
from pathlib import Path

from vts_rl.benchmark import run_suite, validate_suite, write_report
from vts_rl.benchmark.evaluate import evaluate_agents, evaluation_lines, reusable_rows
from vts_rl.benchmark.provenance import episodes_key
from vts_rl.cli import main

ROOT = Path(__file__).resolve().parents[1]
TINY = {"version": 1, "seeds": [0, 1], "episode_steps": 120, "scenarios": ["nominal", "noise"],
        "references": [{"kind": "sine", "frequency_hz": 1.0, "amplitude_deg": 10.0},
                       {"kind": "gait", "joint": "hip", "cadence_hz": 1.0, "amplitude_deg": 10.0}],
        "baselines": ["antiresonance", "oracle"], "agents": ["agents/ppo_stiffness"],
        "ladders": {"references": [0], "delay": [0, 1, 2, 3]}}


def test_a_reused_report_gives_the_full_runs_row_and_a_changed_suite_is_not_reused(tmp_path, capsys):
    suite = validate_suite(TINY)
    full = run_suite(suite, root=ROOT)
    write_report(tmp_path / "rep", suite, full)
    assert json.loads((tmp_path / "rep" / "results.json").read_text())["episodes_key"] == episodes_key(suite)
    agents = [ROOT / "agents" / "ppo_stiffness"]
    reused = evaluate_agents(suite, agents, tmp_path / "rep", root=ROOT)
    ran = evaluate_agents(suite, agents, None, root=ROOT)
    assert reused["reused"] and not ran["reused"]
    assert reused["verdicts"] == ran["verdicts"] and reused["ladders"] == ran["ladders"]
    expected = json.loads((tmp_path / "rep" / "results.json").read_text())["verdicts"]
    assert json.loads(json.dumps(reused["verdicts"])) == expected  # the report's own row
    assert any("ppo_stiffness |" in line for line in evaluation_lines(reused))
    # another seed list is other episodes: nothing is reused
    other = validate_suite({**TINY, "seeds": [0]})
    assert reusable_rows(tmp_path / "rep", other) is None
    assert not evaluate_agents(other, agents, tmp_path / "rep", root=ROOT)["reused"]
    suite_file = tmp_path / "tiny.yaml"
    suite_file.write_text(json.dumps(TINY))
    assert main(["evaluate", str(agents[0]), "--suite", str(suite_file), "--report", str(tmp_path / "rep")]) == 0
    out = capsys.readouterr().out
    assert "model-based episodes reused from" in out and "| ppo_stiffness | agent (RL) | 1 |" in out
