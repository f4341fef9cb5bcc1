"""A suite's targets: measured from synthetic rows with known answers, and the suite section's checks."""

import dataclasses

import numpy as np
import pytest
from rliable import metrics
from synthetic_runs import agent_seed_runs, row

from vts_rl.benchmark.groups import seed_groups
from vts_rl.benchmark.suite import Method, validate_suite
from vts_rl.benchmark.targets import evaluate_targets, score_pairs, target_lines
from vts_rl.errors import UserError
from vts_rl.suite_spec import ReferenceSpec, Suite, Target

REFS = [{"kind": "sine", "frequency_hz": 1.0, "amplitude_deg": 10.0},
        {"kind": "multisine", "amplitudes_deg": [5.0, 5.0], "frequencies_hz": [1.0, 2.0]}]
SINE, MULTI = "sine 1 Hz", "multisine 1+2 Hz"


def _setup(tmp_path, plan, terminated=()):
    """Baseline b (10 J, 1 deg in every case) and a group `grp` of len(plan) seeds; plan[seed] maps
    (scenario, reference) to (energy [J], RMS [deg])."""
    methods = [Method("b", "baseline", "vts_rl/VTS-v0", "law")]
    rows = []
    for sc in ("nominal", "friction"):
        for ref in (SINE, MULTI):
            rows += [row("b", sc, ref, 10.0, 1.0, seed=s) for s in (0, 1)]
    agents = agent_seed_runs(tmp_path, "grp", range(len(plan)))
    for s, (m, cases) in enumerate(zip(agents, plan)):
        for (sc, ref), (e, rms) in cases.items():
            rows += [row(m.name, sc, ref, e, rms, int((s, sc, ref) in terminated), seed=k) for k in (0, 1)]
    suite = Suite(version=1, seeds=(0,), episode_steps=1000, scenarios=("nominal", "friction"),
                  references=tuple(ReferenceSpec.of(r) for r in REFS), baselines=("antiresonance",))
    return suite, rows, methods + agents


def _targeted(suite, *targets):
    """The suite with these targets (plain mappings as in a suite file), typed."""
    return suite.replace(targets=[Target(t["kind"], tuple(t["agents"]), t["scenario"], t.get("single_sine_within"),
                                         t.get("rms_deg")) for t in targets])


def _plan(sine_e, multi_e, rms=0.5, friction=(5.0, 0.5)):
    return [{("nominal", SINE): (e1, rms), ("nominal", MULTI): (e2, rms), ("friction", SINE): friction,
             ("friction", MULTI): friction} for e1, e2 in zip(sine_e, multi_e)]


def test_energy_per_reference_bounds_single_sines_and_needs_less_on_the_others(tmp_path):
    # sine: energies 11, 12, 13, 11.5, 11.8 J against the baseline's 10: IQM of x = mean of the middle three
    suite, rows, methods = _setup(tmp_path, _plan([11, 12, 13, 11.5, 11.8], [10, 10, 10, 11, 9]))
    suite = _targeted(suite, {"kind": "energy_per_reference", "agents": ["grp"], "scenario": "nominal",
                         "single_sine_within": 0.2})
    (res,) = evaluate_targets(suite, rows, methods, seed_groups(methods))
    sine, multi = res["references"]
    assert sine["single_sine"] and not multi["single_sine"] and sine["opponent"] == "b"
    expected = metrics.aggregate_iqm(np.array([[1.1], [1.2], [1.3], [1.15], [1.18]]))
    assert sine["iqm_energy_x_opponent"][0] == pytest.approx(expected) and expected == pytest.approx(1.1767, 1e-3)
    assert sine["met"] and sine["energy_bound_x"] == 1.2
    # the multi-sine's IQM energy is 1.0x the opponent's: not below it
    assert multi["iqm_energy_x_opponent"][0] == pytest.approx(1.0)
    assert not multi["met"] and res["met_count"] == 1 and not res["met"]
    text = "\n".join(target_lines([res]))
    assert "not met (met on 1 of 2 references)" in text and "| sine 1 Hz | single sine | b |" in text
    # within 0.1 the sine fails; worse tracking than the opponent fails it
    suite = suite.replace(targets=[dataclasses.replace(suite.targets[0], single_sine_within=0.1)])
    assert not evaluate_targets(suite, rows, methods, seed_groups(methods))[0]["references"][0]["met"]
    suite, rows, methods = _setup(tmp_path / "b", _plan([11] * 5, [9] * 5, rms=1.5))
    suite = _targeted(suite, {"kind": "energy_per_reference", "agents": ["grp"], "scenario": "nominal",
                         "single_sine_within": 0.2})
    (res,) = evaluate_targets(suite, rows, methods, seed_groups(methods))
    assert [p["met"] for p in res["references"]] == [False, False]


def test_rms_target_is_an_iqm_over_seeds_and_references_and_a_termination_fails_it(tmp_path):
    plan = _plan([5] * 4, [5] * 4)
    for s, rms in enumerate((0.2, 0.3, 0.4, 0.9)):
        plan[s][("nominal", SINE)] = (5, rms)
    suite, rows, methods = _setup(tmp_path, plan)
    suite = _targeted(suite, {"kind": "rms_at_most", "agents": ["grp"], "scenario": "nominal", "rms_deg": 0.5})
    (res,) = evaluate_targets(suite, rows, methods, seed_groups(methods))
    m = np.array([[0.2, 0.5], [0.3, 0.5], [0.4, 0.5], [0.9, 0.5]])
    assert res["iqm_rms_error_deg"][0] == pytest.approx(metrics.aggregate_iqm(m)) and res["met"]
    suite, rows, methods = _setup(tmp_path / "t", plan, terminated={(3, "nominal", MULTI)})
    suite = _targeted(suite, {"kind": "rms_at_most", "agents": ["grp"], "scenario": "nominal", "rms_deg": 0.5})
    (res,) = evaluate_targets(suite, rows, methods, seed_groups(methods))
    assert res["episodes_terminated"] == 1 and not res["met"]
    assert "terminated (seed, reference) pairs: 1" in "\n".join(target_lines([res]))


def test_beats_opponent_needs_both_energy_and_tracking_below_it(tmp_path):
    suite, rows, methods = _setup(tmp_path, _plan([5] * 3, [5] * 3, friction=(5.0, 0.5)))
    suite = _targeted(suite, {"kind": "beats_opponent", "agents": ["grp"], "scenario": "friction"})
    (res,) = evaluate_targets(suite, rows, methods, seed_groups(methods))
    assert res["iqm_energy_x_opponent"][0] == pytest.approx(0.5) and res["iqm_rms_x_opponent"][0] == pytest.approx(0.5)
    assert res["met"]
    suite, rows, methods = _setup(tmp_path / "w", _plan([5] * 3, [5] * 3, friction=(5.0, 1.2)))
    suite = _targeted(suite, {"kind": "beats_opponent", "agents": ["grp"], "scenario": "friction"})
    (res,) = evaluate_targets(suite, rows, methods, seed_groups(methods))
    assert not res["met"] and "below the opponent on energy and on RMS error: not met" in target_lines([res])[-1]


def _split_setup(tmp_path, plan):
    """Baselines b (10 J, 1 deg) and c (7 J, 0.5 deg) on an IID sine and an OOD multi-sine (nominal plant),
    and a group `grp` of len(plan) seeds; plan[seed] maps a reference label to (energy [J], RMS [deg])."""
    methods = [Method("b", "baseline", "vts_rl/VTS-v0", "law"), Method("c", "baseline", "vts_rl/VTS-v0", "law")]
    rows = [row(m, "nominal", ref, e, rms, seed=k) for m, e, rms in (("b", 10.0, 1.0), ("c", 7.0, 0.5))
            for ref in (SINE, MULTI) for k in (0, 1)]
    agents = agent_seed_runs(tmp_path, "grp", range(len(plan)))
    for m, cases in zip(agents, plan):
        rows += [row(m.name, "nominal", ref, e, rms, seed=k) for ref, (e, rms) in cases.items() for k in (0, 1)]
    suite = Suite(version=1, seeds=(0,), episode_steps=1000, scenarios=("nominal",),
                  references=(ReferenceSpec.of(REFS[0], "iid"), ReferenceSpec.of(REFS[1], "ood")),
                  baselines=("antiresonance",))
    return suite, rows, methods + agents


def _wins_target(split, against, share):
    return Target("wins_share", ("grp",), "nominal", split=split, against=tuple(against), share=share)


def test_wins_share_counts_wins_against_the_named_methods_on_its_split_and_needs_every_case_passed(tmp_path):
    # IID sine: 9 J (a win against b), 9.95 J (within b's 1 % tie: no win), 5 J (a win against b and c)
    plan = [{SINE: (9.0, 0.5), MULTI: (20.0, 0.5)}, {SINE: (9.95, 0.5), MULTI: (20.0, 0.5)},
            {SINE: (5.0, 0.5), MULTI: (20.0, 0.5)}]
    suite, rows, methods = _split_setup(tmp_path, plan)
    run = lambda *targets: evaluate_targets(suite.replace(targets=list(targets)), rows, methods,  # noqa: E731
                                             seed_groups(methods))
    (res,) = run(_wins_target("iid", ["b"], 0.6))
    assert res["cases"] == 1 and res["won_per_seed"] == [1, 0, 1] and res["pairs_failing_gate"] == 0
    assert res["iqm_win_share"][0] == pytest.approx(metrics.aggregate_iqm(np.array([[1.0], [0.0], [1.0]])))
    assert res["met"]
    (res,) = run(_wins_target("iid", ["b", "c"], 0.6))  # c passes at 7 J: it is the opponent
    assert res["won_per_seed"] == [0, 0, 1] and not res["met"]
    expected = metrics.aggregate_iqm(np.array([[9.0 / 7.0], [9.95 / 7.0], [5.0 / 7.0]]))
    assert res["energy_cases"] == 1 and res["iqm_energy_x_opponent"][0] == pytest.approx(expected)
    (res,) = run(_wins_target("ood", ["b"], 0.0))  # 20 J on the OOD multi-sine: no wins, yet every case passed
    assert res["won_per_seed"] == [0, 0, 0] and res["met"]
    text = "\n".join(target_lines([res]))
    assert "split `ood`: wins at least 0% of its cases against the least-energy of b that passes" in text
    plan[1][SINE] = (5.0, 2.0)  # seed 1 fails the gate (1.5 deg) on the IID sine
    suite, rows, methods = _split_setup(tmp_path / "f", plan)
    (res,) = evaluate_targets(suite.replace(targets=[_wins_target("all", ["b"], 0.0)]), rows, methods,
                              seed_groups(methods))
    assert res["cases"] == 2 and res["pairs_failing_gate"] == 1 and not res["met"]


def test_passes_every_case_counts_the_failing_pairs_per_split(tmp_path):
    plan = [{SINE: (9.0, 0.5), MULTI: (20.0, 0.5)}, {SINE: (9.0, 0.5), MULTI: (20.0, 3.0)}]
    suite, rows, methods = _split_setup(tmp_path, plan)
    target = Target("passes_every_case", ("grp",), "nominal")
    (res,) = evaluate_targets(suite.replace(targets=[target]), rows, methods, seed_groups(methods))
    assert res["splits"] == {"iid": {"cases": 1, "passed_per_seed": [1, 1], "pairs_failing_gate": 0},
                             "ood": {"cases": 1, "passed_per_seed": [1, 0], "pairs_failing_gate": 1}}
    assert not res["met"] and "passes the tracking gate on every case: not met" in target_lines([res])[-1]


BASE = {"version": 1, "references": REFS, "scenarios": ["nominal"], "baselines": ["antiresonance"],
        "agents": ["agents/ppo_stiffness", "agents/seeds/ppo_stiffness/seed_1"]}


@pytest.mark.parametrize("targets, fragment", [
    ([{"kind": "fastest", "agents": ["ppo_stiffness"], "scenario": "nominal"}], "targets[0]: a target is a mapping"),
    ([{"kind": "rms_at_most", "agents": ["ppo_vts"], "scenario": "nominal", "rms_deg": 0.5}],
     "targets[0].agents: 'ppo_vts' is no agent group of the suite; its groups: ppo_stiffness"),
    ([{"kind": "rms_at_most", "agents": ["ppo_stiffness"], "scenario": "friction", "rms_deg": 0.5}],
     "targets[0].scenario: 'friction'"),
    ([{"kind": "rms_at_most", "agents": ["ppo_stiffness"], "scenario": "nominal"}], "targets[0]: needs rms_deg"),
    ([{"kind": "rms_at_most", "agents": ["ppo_stiffness"], "scenario": "nominal", "rms_deg": -1}],
     "targets[0].rms_deg"),
    ([{"kind": "beats_opponent", "agents": ["ppo_stiffness"], "scenario": "nominal", "rms_deg": 1}],
     "unknown key 'rms_deg' for kind beats_opponent"),
    ([], "targets must be a non-empty list"),
    ([{"kind": "wins_share", "agents": ["ppo_stiffness"], "scenario": "nominal", "split": "test",
       "against": ["antiresonance"], "share": 0.8}], "targets[0].split must be one of iid, ood, all"),
    ([{"kind": "wins_share", "agents": ["ppo_stiffness"], "scenario": "nominal", "split": "iid",
       "against": ["oracle"], "share": 0.8}], "targets[0].against: 'oracle' is no model-based method of the suite"),
    ([{"kind": "wins_share", "agents": ["ppo_stiffness"], "scenario": "nominal", "split": "iid",
       "against": ["antiresonance"], "share": 1.5}], "targets[0].share"),
    ([{"kind": "wins_share", "agents": ["ppo_stiffness"], "scenario": "nominal", "split": "iid",
       "against": ["antiresonance"]}], "targets[0]: needs share"),
    ([{"kind": "wins_share", "agents": ["ppo_stiffness"], "scenario": "nominal", "split": "iid",
       "against": ["antiresonance"], "share": 0.8}], "targets[0].split: the suite has no iid references"),
    ([{"kind": "beats_at_trackable_level", "agents": ["ppo_stiffness"], "scenario": "nominal",
       "perturbation": "friction", "against": ["antiresonance"]}],
     "targets[0].perturbation: the suite's ladders sweep nothing, got 'friction'"),
    ([{"kind": "beats_at_trackable_level", "agents": ["ppo_stiffness"], "scenario": "nominal",
       "perturbation": "friction"}], "targets[0]: needs against"),
])
def test_bad_target_sections_are_one_line_errors_naming_file_and_key(targets, fragment):
    with pytest.raises(UserError, match="^s.yaml: ") as err:
        validate_suite({**BASE, "targets": targets}, "s.yaml")
    assert fragment in str(err.value) and "\n" not in str(err.value)


def test_score_at_least_compares_the_paired_scores_on_the_split():
    suite = Suite(version=1, seeds=(0,), episode_steps=1000, scenarios=("nominal",),
                  references=tuple(ReferenceSpec.of(r) for r in REFS), baselines=("oracle", "mpc_h0.25"))
    target = Target("score_at_least", ("grp",), "nominal", split="all", against=("mpc_h0.25",), ratio=0.9)
    # (group, method, split) -> both sides' scores over the cases both have one on (verdicts.paired_scores)
    paired = {("grp", "mpc_h0.25", "all"): {"cases": 9, "score": [0.55, 0.5, 0.6], "other_score": [0.6, 0.58, 0.62]},
              ("low", "mpc_h0.25", "all"): {"cases": 9, "score": [0.53, 0.5, 0.6], "other_score": [0.6, 0.58, 0.62]},
              ("none", "mpc_h0.25", "all"): {"cases": 0, "score": None, "other_score": None}}
    groups = {"grp": ["grp"], "low": ["low"], "none": ["none"], "absent": ["absent"]}
    res = {}
    for name in groups:
        t = dataclasses.replace(target, agents=(name,))
        assert score_pairs(suite.replace(targets=[t]), groups) == [(name, "mpc_h0.25", "all")]
        (res[name],) = evaluate_targets(suite.replace(targets=[t]), [], [], groups, paired=paired)
    assert res["grp"]["met"] and not res["low"]["met"]  # 0.55 >= 0.9 x 0.6 = 0.54 > 0.53
    for name in ("none", "absent"):  # no common scored case; no pair computed
        assert not res[name]["met"] and "where both have a normalized score" in res[name]["not_evaluable"]
    line = target_lines([res["grp"]])[-1]
    assert ("normalized energy score at least 0.9x mpc_h0.25's: **met** (IQM 0.55 [0.5, 0.6] against "
            "mpc_h0.25's 0.6 [0.58, 0.62], over the 9 cases where both have one)") in line
    assert score_pairs(suite.replace(targets=[target]), {"other": ["other"]}) == []  # its group not in the run


def test_a_score_target_names_one_method_and_a_split_the_suite_has():
    base = {**BASE, "baselines": ["antiresonance", "oracle"]}
    t = {"kind": "score_at_least", "agents": ["ppo_stiffness"], "scenario": "nominal", "split": "all",
         "against": ["antiresonance", "oracle"], "ratio": 1.0}
    with pytest.raises(UserError, match="compares with one method"):
        validate_suite({**base, "targets": [t]}, "s.yaml")
    with pytest.raises(UserError, match="the suite has no ood references"):
        validate_suite({**base, "targets": [{**t, "against": ["oracle"], "split": "ood"}]}, "s.yaml")
    with pytest.raises(UserError, match=r"targets\[0\].ratio"):
        validate_suite({**base, "targets": [{**t, "against": ["oracle"], "ratio": -1}]}, "s.yaml")
    (ok,) = validate_suite({**base, "targets": [{**t, "against": ["oracle"]}]}, "s.yaml").targets
    assert ok.ratio == 1.0 and ok.against == ("oracle",) and ok.as_dict()["ratio"] == 1.0
