"""The train/test split: test references lie outside the declared training family, and the shipped
agents trained only inside it."""

from pathlib import Path

import pytest
import yaml

from vts_rl.benchmark import load_suite
from vts_rl.benchmark.split import family_draws, family_within, trained_within
from vts_rl.benchmark.suite import methods_for, validate_suite
from vts_rl.errors import UserError
from vts_rl.references import ReferenceFamily

ROOT = Path(__file__).resolve().parents[1]
V2 = ROOT / "configs" / "benchmark_v2.yaml"
WIDE = ReferenceFamily(("sine", "multisine", "chirp", "steps"), (0.5, 3.5), (5.0, 15.0))


@pytest.mark.parametrize("spec, inside", [
    ({"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}, True),
    ({"kind": "sine", "frequency_hz": 3.5, "amplitude_deg": 15.0}, True),   # the edges belong to the family
    ({"kind": "sine", "frequency_hz": 4.0, "amplitude_deg": 10.0}, False),
    ({"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 20.0}, False),
    ({"kind": "chirp", "f_start_hz": 3.5, "f_end_hz": 0.5, "amplitude_deg": 10.0}, True),  # descending, in band
    ({"kind": "chirp", "f_start_hz": 4.0, "f_end_hz": 0.4, "amplitude_deg": 10.0}, False),
    ({"kind": "multisine", "frequencies_hz": [1.5, 2.7], "amplitudes_deg": [7.0, 3.0]}, True),
    ({"kind": "multisine", "frequencies_hz": [1.5, 2.7], "amplitudes_deg": [12.0, 5.0]}, False),  # 17 deg in all
    ({"kind": "gait", "joint": "knee", "cadence_hz": 1.0, "amplitude_deg": 10.0}, False),
])
def test_what_the_family_draws(spec, inside):
    assert family_draws(WIDE, spec) is inside


def test_v2_test_references_lie_outside_the_training_family_and_cover_what_the_issue_asks():
    suite = load_suite(V2)
    family = ReferenceFamily.from_mapping(dict(suite.training_family))
    refs = [r.as_dict() for r in suite.references if r.split == "ood"]
    assert not any(family_draws(family, r) for r in refs)
    iid = [r.as_dict() for r in suite.references if r.split == "iid"]
    assert len(iid) >= 20 and all(family_draws(family, r) for r in iid)  # protocol v3's IID split
    kinds = [r["kind"] for r in refs]
    gait = [r for r in refs if r["kind"] == "gait"]
    for joint in ("knee", "hip"):  # the issue: knee and hip angle of walking, at two or more cadences each
        assert len({r["cadence_hz"] for r in gait if r["joint"] == joint}) >= 2
    sines = [r for r in refs if r["kind"] == "sine"]
    assert any(not 0.5 <= r["frequency_hz"] <= 3.5 for r in sines)
    assert any(not 5.0 <= r["amplitude_deg"] <= 15.0 for r in sines)
    assert any(k == "chirp" and r["f_start_hz"] > r["f_end_hz"] for k, r in zip(kinds, refs))


def test_a_test_reference_inside_the_family_is_refused():
    suite = yaml.safe_load(V2.read_text())
    suite["references"].append({"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0})
    last = len(suite["references"]) - 1
    with pytest.raises(UserError, match=rf"references\[{last}\] \('sine 2 Hz'\) lies inside training_family"):
        validate_suite(suite, "v2.yaml")


def test_shipped_agents_trained_inside_the_family_and_are_held_out():
    suite = load_suite(V2)
    agents = [m for m in methods_for(suite, root=ROOT) if m.kind == "agent"]
    assert len(agents) == 35 and all(m.held_out is True for m in agents)  # 7 configs x 5 seeds
    from vts_rl.benchmark.groups import seed_groups

    assert {name: len(members) for name, members in seed_groups(agents).items()} == {
        "ppo_vts": 5, "ppo_stiffness": 5, "ppo_residual": 5, "ppo_robust": 5, "sac_stiffness": 5, "td3_stiffness": 5,
        "tqc_stiffness": 5}
    for m in agents:  # their own configs say so, read independently of the suite machinery
        cfg = yaml.safe_load((Path(m.agent_path) / "config.yaml").read_text())
        assert trained_within(cfg["env_id"], cfg["env_kwargs"], WIDE)


def test_an_agent_trained_on_a_wider_band_is_not_held_out():
    assert not trained_within("vts_rl/VTSStiffness-v0",
                              {"reference_family": {"kinds": ["sine"], "frequency_hz": [0.5, 5.0]}}, WIDE)
    assert not trained_within("vts_rl/VTSStiffness-v0",
                              {"reference": {"kind": "sine", "frequency_hz": 4.0, "amplitude_deg": 10.0}}, WIDE)
    assert family_within(ReferenceFamily(("sine",), (1.0, 3.0), (10.0, 10.0)), WIDE)


def test_v2_ladders_sweep_every_perturbation_over_the_issue_ranges():
    lad = load_suite(V2).ladders.as_dict()
    assert (min(lad["friction"]), max(lad["friction"])) == (0, 1.5) and len(lad["friction"]) >= 5
    assert (min(lad["mismatch"]), max(lad["mismatch"])) == (0, 0.3) and len(lad["mismatch"]) >= 5
    assert (min(lad["noise"]), max(lad["noise"])) == (0, 4) and len(lad["noise"]) >= 5
    assert lad["delay"] == [0, 1, 2, 3]
    assert (max(lad["torque_limit_nm"]), min(lad["torque_limit_nm"])) == (120, 40) and len(lad["torque_limit_nm"]) >= 5


BROAD = ReferenceFamily(("sine", "multisine", "chirp", "steps", "fourier"), (0.5, 3.5), (3.0, 20.0))


@pytest.mark.parametrize("spec, inside", [
    # a family with Fourier series draws sums of sines in its band, gait curves included (read generously)
    ({"kind": "multisine", "frequencies_hz": [0.6, 1.2, 1.8], "amplitudes_deg": [6.0, 3.0, 1.0],
      "phases_rad": [0.0, 1.0, 2.0]}, True),
    ({"kind": "multisine", "frequencies_hz": [0.25, 7.0], "amplitudes_deg": [7.0, 3.0]}, False),
    ({"kind": "gait", "joint": "knee", "cadence_hz": 0.5, "amplitude_deg": 10.0}, None),  # harmonics decide
    ({"kind": "sine", "frequency_hz": 7.0, "amplitude_deg": 10.0}, False),
    ({"kind": "sine", "frequency_hz": 1.7, "amplitude_deg": 20.0}, True),
])
def test_what_a_family_with_fourier_series_draws(spec, inside):
    from vts_rl.benchmark.split import reference_extent

    if inside is None:  # a gait curve: inside exactly when all its harmonics and its amplitude are
        _, freqs, amp = reference_extent(spec)
        inside = all(0.5 <= f <= 3.5 for f in freqs) and 3.0 <= amp <= 20.0
    assert family_draws(BROAD, spec) is inside
    if spec["kind"] == "gait":  # without Fourier series no family draws a gait curve
        assert family_draws(WIDE, spec) is False


def test_the_broad_band_scenario_is_the_family_the_split_reads():
    from vts_rl.envs import SCENARIOS

    fam = ReferenceFamily.from_mapping(SCENARIOS["broad_band"]["reference_family"])
    assert fam == BROAD and family_within(WIDE, BROAD)


def test_the_broad_band_suite_holds_broad_band_agents_out_and_reuses_v2s_outside_references():
    """configs/benchmark_broad.yaml: its OOD split is v2's references outside broad_band, in v2's order (so
    their model-based episodes and optima are v2's), its IID split is drawn from broad_band, and every agent
    it lists (the broad_band imitation agent and v2's wide_band agents) trained inside broad_band."""
    suite = load_suite(ROOT / "configs" / "benchmark_broad.yaml")
    family = ReferenceFamily.from_mapping(dict(suite.training_family))
    assert family == BROAD
    ood = [r.as_dict() for r in suite.references if r.split == "ood"]
    iid = [r.as_dict() for r in suite.references if r.split == "iid"]
    v2_outside = [r for r in yaml.safe_load(V2.read_text())["references"] if not family_draws(BROAD, r)]
    assert ood == v2_outside and len(ood) == 12
    assert len(iid) >= 20 and all(family_draws(BROAD, r) for r in iid)
    assert any(r["kind"] == "multisine" and len(r["frequencies_hz"]) > 2 for r in iid)  # Fourier series drawn
    v2_iid = [r.as_dict() for r in load_suite(V2).references if r.split == "iid"]
    assert not [r for r in iid if r in v2_iid]  # fresh draws, not v2's
    agents = [m for m in methods_for(suite, root=ROOT) if m.kind == "agent"]
    assert len(agents) == 40 and all(m.held_out is True for m in agents)
    assert {m.name for m in agents if m.category == "imitation"} >= {"bc_vts"}


def test_the_broad_suites_same_preview_score_target_names_agents_that_preview_the_mpcs_horizon():
    """The agents-with-preview issue's "MPC baseline with the same preview": the broad suite's score target
    against mpc_h0.5 names agents whose observation previews the reference as far as that MPC plans."""
    import gymnasium

    from vts_rl.methods import MPC_METHODS

    suite = load_suite(ROOT / "configs" / "benchmark_broad.yaml")
    agents = {m.name: m for m in methods_for(suite, root=ROOT) if m.kind == "agent"}
    same = [t for t in suite.targets if t.kind == "score_at_least" and t.against == ("mpc_h0.5",)]
    assert same and "mpc_h0.5" in suite.baselines
    for target in same:
        for name in target.agents:
            m = agents[name]
            kwargs = yaml.safe_load((ROOT / str(m.agent_path) / "config.yaml").read_text())["env_kwargs"]
            env = gymnasium.make(m.env_id, **kwargs)
            assert env.unwrapped.config.preview_span_s == pytest.approx(MPC_METHODS["mpc_h0.5"]["horizon_s"]), name
            env.close()
