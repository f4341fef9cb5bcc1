"""Robustness ladders: what each level sets in the env, the suite section's checks, the score, and a
tiny suite end to end."""

import dataclasses
import json
import math

import gymnasium as gym
import pytest
import yaml

from vts_rl import cli
from vts_rl.benchmark.ladders import ladder_summary, level_kwargs, validate_ladders
from vts_rl.errors import UserError
from vts_rl.params import DEFAULT_PARAMS


def test_levels_set_the_env_as_named():
    env = gym.make("vts_rl/VTS-v0", **level_kwargs("friction", 1.5)).unwrapped
    assert env.config.friction and env.params.coulomb_friction_nm == pytest.approx(1.5 * 5.9)
    assert env.params.viscous_friction_nm_s_per_rad == pytest.approx(1.5 * DEFAULT_PARAMS.viscous_friction_nm_s_per_rad)
    assert set(level_kwargs("mismatch", 0.3)["mismatch"].values()) == {0.3}
    noise = level_kwargs("noise", 4)["sensor_noise"]
    assert noise["angle_rad"] == pytest.approx(4 * math.radians(0.05)) and noise["velocity_rad_per_s"] == 0.08
    assert level_kwargs("delay", 3) == {"action_delay_steps": 3}
    assert gym.make("vts_rl/VTS-v0", **level_kwargs("torque_limit_nm", 40)).unwrapped.params.torque_limit_nm == 40
    assert level_kwargs("friction", 0) == level_kwargs("mismatch", 0) == level_kwargs("noise", 0) == {}


@pytest.mark.parametrize("section, fragment", [
    ({"friction": [0, 1]}, "at least 5 levels"),
    ({"mismatch": [0, 0.1, 0.2, 0.5, 0.95]}, "ladders.mismatch entry"),
    ({"delay": [0, 1, 2, 2.5]}, "ladders.delay entry"),
    ({"references": [0]}, "names no perturbation"),
    ({"error_bound_deg": 1.0, "delay": [0, 1, 2, 3]}, "protocol 3 scores a level by the suite's tracking gate"),
    ({"references": [3], "noise": [0, 1, 2, 3, 4]}, "ladders.references entry"),
    ({"wind": [1, 2, 3, 4, 5]}, "unknown key 'wind'"),
])
def test_bad_ladder_sections_are_one_line_errors(section, fragment):
    with pytest.raises(UserError, match=fragment):
        validate_ladders(section, 2, "s.yaml")


def test_score_is_the_fraction_of_levels_that_pass_the_gate():
    """A level passes like a case: no terminated episode and a mean RMS error within the reference's gate."""
    rows = [{"method": "m", "perturbation": "delay", "level": lv, "reference": "r", "seed": s, "rms_error_deg": rms + d,
             "total_energy_j": 1.0, "terminated": t * s, "gate_deg": 1.0}
            for lv, rms, t in ((0, 0.5, 0), (1, 0.9, 0), (2, 1.5, 0), (3, 0.2, 1)) for s, d in ((0, -0.2), (1, 0.2))]
    d = ladder_summary(rows)[("m", "delay")]
    assert d["levels"] == [0, 1, 2, 3] and d["score"] == 0.5 and d["terminations"] == [0, 0, 0, 1]
    assert d["passed"] == [True, True, False, False]  # level 1: one episode at 1.1 deg, the mean 0.9 deg


def test_ladder_wins_need_the_gate_and_less_energy_at_no_worse_error_than_every_baseline_that_passes():
    from vts_rl.benchmark.ladders import ladder_wins
    from vts_rl.benchmark.suite import Method

    def row(method, level, rms, energy, terminated=0):
        return {"method": method, "perturbation": "friction", "level": level, "reference": "r", "seed": 0,
                "rms_error_deg": rms, "total_energy_j": energy, "terminated": terminated, "gate_deg": 1.5}

    rows = [row("law", v, 1.0, 10.0) for v in (0, 0.5, 1.0, 1.5)] + \
        [row("stiff", v, 2.0, 5.0) for v in (0, 0.5, 1.0, 1.5)] + \
        [row("agent", 0, 0.9, 4.0),     # beats the law; the stiff spring fails the gate (2 deg > 1.5)
         row("agent", 0.5, 1.0, 4.0),   # equal error to the law: still no worse
         row("agent", 1.0, 1.1, 4.0),   # worse error than the law
         row("agent", 1.5, 0.5, 4.0, terminated=1)]  # terminated: fails the gate
    methods = [Method("law", "baseline", "e", ""), Method("stiff", "baseline", "e", ""),
               Method("agent", "agent", "e", "")]
    wins = ladder_wins(ladder_summary(rows), methods)
    assert wins == {("agent", "friction"): [0, 0.5]}
    rows_energy = [r if r["method"] != "agent" else {**r, "total_energy_j": 10.0} for r in rows]
    assert ladder_wins(ladder_summary(rows_energy), methods) == {("agent", "friction"): []}  # a tie is no win


def test_a_suite_with_ladders_reports_them(tmp_path):
    suite = {"version": 1, "seeds": [0], "episode_steps": 40, "scenarios": ["nominal"],
             "references": [{"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}],
             "baselines": ["antiresonance"],
             "ladders": {"delay": [0, 1, 2, 3], "torque_limit_nm": [120, 90, 60, 40, 20]}}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(suite))
    assert cli.main(["benchmark", "--suite", str(path), "--out", str(tmp_path / "r"), "--quiet"]) == 0
    rows = json.loads((tmp_path / "r" / "ladders.json").read_text())
    assert len(rows) == 9 and {r["perturbation"] for r in rows} == {"delay", "torque_limit_nm"}
    text = (tmp_path / "r" / "report.md").read_text()
    assert "## Robustness ladders" in text and "| antiresonance |" in text
    assert (tmp_path / "r" / "ladder_delay.png").is_file() and (tmp_path / "r" / "ladder_torque_limit_nm.png").is_file()


def test_the_trackable_level_and_the_target_measured_there():
    """The trackable level is the largest up to which the best model-based method passes every level; the
    target needs every training seed to pass there and to beat each named law (which fails it, or spends
    more at no better error)."""
    from vts_rl.benchmark.ladder_levels import beats_at_trackable_level, beats_line, trackable_level
    from vts_rl.benchmark.suite import Method
    from vts_rl.suite_spec import Target

    def row(method, level, rms, energy=5.0):
        return {"method": method, "perturbation": "friction", "level": level, "reference": "r", "seed": 0,
                "rms_error_deg": rms, "total_energy_j": energy, "terminated": 0, "gate_deg": 1.0}

    levels = (0, 0.25, 0.5)
    rows = ([row("law", v, e) for v, e in zip(levels, (0.5, 2.0, 3.0))]          # passes 0 only
            + [row("oracle", v, e) for v, e in zip(levels, (0.4, 0.8, 2.0))]     # passes up to 0.25
            + [row("a/seed_0", v, e, 4.0) for v, e in zip(levels, (0.3, 0.9, 5.0))]
            + [row("a/seed_1", v, e, 4.0) for v, e in zip(levels, (0.3, 1.2, 5.0))])  # fails 0.25
    methods = [Method("law", "baseline", "e", ""), Method("oracle", "baseline", "e", ""),
               Method("a/seed_0", "agent", "e", ""), Method("a/seed_1", "agent", "e", "")]
    lsum = ladder_summary(rows)
    assert trackable_level(lsum, methods, "friction") == ("oracle", 0.25, {"law": 0, "oracle": 0.25})
    assert trackable_level(lsum, methods, "delay") is None
    target = Target("beats_at_trackable_level", ("a",), "nominal", against=("law",), perturbation="friction")
    res = beats_at_trackable_level(target, lsum, methods, ["a/seed_0", "a/seed_1"])
    assert res["level"] == 0.25 and res["trackable_by"] == "oracle"
    assert [m["beats"] for m in res["members"]] == [True, False] and not res["met"]  # seed 1 fails the gate
    assert res["against_at_level"]["law"] == {"passed": False, "rms_deg": 2.0, "energy_j": 5.0}
    res1 = beats_at_trackable_level(target, lsum, methods, ["a/seed_0"])
    assert res1["met"] and res1["seeds_beating"] == 1
    # against a method that passes the level, the agent must spend less at no worse error
    against_oracle = beats_at_trackable_level(dataclasses.replace(target, against=("oracle",)), lsum, methods,
                                              ["a/seed_0"])
    assert not against_oracle["met"]  # 0.9 deg against the oracle's 0.8 deg
    line = beats_line("**a** (1 seed)", {**res, "perturbation": "friction", "against": ["law"]}, "not met")
    assert "(0.25: the largest up to which oracle passes every ladder episode)" in line
    assert "beats on 1 of 2 seeds" in line and "law fails at 2 deg, 5 J" in line
