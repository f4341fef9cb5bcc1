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


def test_the_key_covers_the_suites_own_mpc_episodes_only(tmp_path, monkeypatch):
    """A campaign writing episodes another suite or method asks for leaves a suite's key alone; a change to
    one of the suite's own MPC episode files (or its arrival) changes it."""
    from vts_rl.content_key import npz_path
    from vts_rl.mpc import episodes
    from vts_rl.mpc.campaign import suite_problems

    suite = validate_suite({**TINY, "seeds": [0], "baselines": ["antiresonance", "mpc_h0.25"], "ladders": None})
    monkeypatch.setattr(episodes, "SHIPPED", tmp_path)
    before = episodes_key(suite)
    other = npz_path(tmp_path, "ab" + "0" * 62)
    other.parent.mkdir(parents=True)
    other.write_bytes(b"another campaign's episode")
    assert episodes_key(suite) == before
    own = npz_path(tmp_path, episodes.episode_key(suite_problems(suite)[0]))
    own.parent.mkdir(parents=True, exist_ok=True)
    own.write_bytes(b"one")
    arrived = episodes_key(suite)
    assert arrived != before
    own.write_bytes(b"two")
    assert episodes_key(suite) not in (before, arrived)


def test_the_shipped_reports_keys_are_the_codes():
    """Each shipped report was made by this code from these episodes: `vts-rl evaluate --report` reuses it."""
    from vts_rl.benchmark.suite import load_suite

    # each report's suite (its report.md gives the command)
    suites = {"benchmark": "benchmark_suite", "benchmark_stiffness_seeds": "benchmark_suite",
              "benchmark_v2": "benchmark_v2", "benchmark_optimal": "benchmark_optimal",
              "benchmark_broad": "benchmark_broad"}
    for folder, name in suites.items():
        results = json.loads((ROOT / "docs" / folder / "results.json").read_text())
        assert results["episodes_key"] == episodes_key(load_suite(ROOT / "configs" / f"{name}.yaml")), folder


def test_an_agent_that_trained_beyond_the_suites_family_is_said_not_to_be_held_out():
    """bc_vts trains on broad_band (amplitudes 3-20 deg, Fourier series), wider than v2's training family:
    `vts-rl evaluate` scores it and says first that its rows are not a held-out result."""
    suite = validate_suite({"version": 1, "seeds": [0], "episode_steps": 60, "scenarios": ["nominal"],
                            "references": [{"kind": "sine", "frequency_hz": 0.3, "amplitude_deg": 10.0}],
                            "baselines": ["antiresonance"],
                            "training_family": {"kinds": ["sine", "multisine", "chirp", "steps"],
                                                "frequency_hz": [0.5, 3.5], "amplitude_deg": [5.0, 15.0]}})
    evaluation = evaluate_agents(suite, [ROOT / "agents" / "bc_vts", ROOT / "agents" / "ppo_stiffness"], None,
                                 root=ROOT)
    lines = evaluation_lines(evaluation)
    assert lines[0].startswith("Not held out: bc_vts trained on references outside")
    assert lines[0].endswith("(shipped suites that hold it out: benchmark_broad; `--suite benchmark_broad`).")
    assert not any(line.startswith("Not held out: ppo_stiffness") for line in lines)
    assert any("| bc_vts | agent (imitation, mpc_h0.25 (torque_rate_weight_j_per_nm2=0.0001)) |" in line
               for line in lines)
