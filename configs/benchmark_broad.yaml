# The broad_band test set: the held-out benchmark of agents trained on the `broad_band` family (the
# agents-with-preview issue's family: vts_rl/envs/scenarios.py), such as agents/bc_vts. Benchmark v2's
# training family is the narrower `wide_band`, and four of v2's references (the amplitude-only sines and
# its IID draws' family) lie inside broad_band, so v2 cannot hold a broad_band agent out; this suite can.
# Every agent trained inside broad_band is held out here, the wide_band agents too (wide_band lies inside it).
# Evaluation only: configs, seeds and hyperparameters are never chosen on these references.
version: 1
protocol: 3
gate: {relative: 0.1, max_deg: 1.0, tie_energy: 0.01, tie_rms_deg: 0.01}
training_family: {kinds: [sine, multisine, chirp, steps, fourier], frequency_hz: [0.5, 3.5], amplitude_deg: [3.0, 20.0]}
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
episode_steps: 1000
# the nominal plant only: the agents-with-preview issue's targets are set on it, and each further scenario
# needs 720 MPC episodes of the IID references (the three MPC baselines' nominal ones: 2.3 CPU-hours of solves and
# 8.7 MB, more than the wheel has left under PyPI's limit: docs/getting-started.md). v2 measures the perturbed plants of the wide_band agents.
scenarios: [nominal]
# the out-of-distribution split: benchmark v2's references that lie outside broad_band (all but its 20 deg
# and 3 deg sines, which broad_band's 3-20 deg draws), in v2's order; their model-based episodes are v2's
references:
  - {kind: gait, joint: knee, cadence_hz: 0.8, amplitude_deg: 10.0}
  - {kind: gait, joint: knee, cadence_hz: 1.0, amplitude_deg: 10.0}
  - {kind: gait, joint: knee, cadence_hz: 1.2, amplitude_deg: 10.0}
  - {kind: gait, joint: hip, cadence_hz: 0.8, amplitude_deg: 10.0}
  - {kind: gait, joint: hip, cadence_hz: 1.2, amplitude_deg: 10.0}
  - {kind: sine, frequency_hz: 0.3, amplitude_deg: 10.0}
  - {kind: sine, frequency_hz: 4.0, amplitude_deg: 10.0}
  - {kind: chirp, f_start_hz: 4.0, f_end_hz: 0.4, duration_s: 10.0, amplitude_deg: 10.0}
  - {kind: multisine, amplitudes_deg: [7.0, 3.0], frequencies_hz: [0.4, 1.9], phases_rad: [0.0, 1.0]}
  - {kind: sine, frequency_hz: 0.25, amplitude_deg: 10.0}
  - {kind: sine, frequency_hz: 7.0, amplitude_deg: 10.0}
  - {kind: multisine, amplitudes_deg: [7.0, 3.0], frequencies_hz: [0.25, 7.0], phases_rad: [0.0, 0.0]}
# the IID split: 24 references drawn from training_family (broad_band) by numpy's Generator with this seed,
# fixed before any method ran on them (no training run, study or other suite seeds a generator with it)
iid_references: {count: 24, seed: 564738291}
baselines: [antiresonance, second_mode, stiff, oracle, mpc_h0.25, mpc_h0.25_w1e4, mpc_h0.5, optimal]
# `optimal`: the optimum of the nominal plant's seed-0 episode of every reference, at the antiresonance law's RMS
# error and on v2's front of RMS bounds, so every method is placed against the least energy at its own error
# there. The twelve OOD references' are v2's shipped optima (the same problems: v2's references 0-6 and 9-13);
# the 24 IID references' 216 were solved for this suite (2026-12-25: 215 converged, median 15.7 s, 99th
# percentile 118 s per problem, 1.46 CPU-h) with
#   vts-rl optimal --suite configs/benchmark_broad.yaml --out vts_rl/data/optimal --jobs 2
optimal: {tolerance: antiresonance, front_rms_deg: [0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0],
          scenarios: [nominal], seeds: [0]}
# the broad_band imitation agent over five training seeds, and every agent of benchmark v2 (held out too)
agents: [agents/bc_vts, agents/seeds/bc_vts/seed_1, agents/seeds/bc_vts/seed_2, agents/seeds/bc_vts/seed_3,
         agents/seeds/bc_vts/seed_4,
         agents/ppo_vts, agents/seeds/ppo_vts/seed_1, agents/seeds/ppo_vts/seed_2, agents/seeds/ppo_vts/seed_3,
         agents/seeds/ppo_vts/seed_4,
         agents/ppo_stiffness, agents/seeds/ppo_stiffness/seed_1, agents/seeds/ppo_stiffness/seed_2,
         agents/seeds/ppo_stiffness/seed_3, agents/seeds/ppo_stiffness/seed_4,
         agents/ppo_residual, agents/seeds/ppo_residual/seed_1, agents/seeds/ppo_residual/seed_2,
         agents/seeds/ppo_residual/seed_3, agents/seeds/ppo_residual/seed_4,
         agents/ppo_robust, agents/seeds/ppo_robust/seed_1, agents/seeds/ppo_robust/seed_2,
         agents/seeds/ppo_robust/seed_3, agents/seeds/ppo_robust/seed_4,
         agents/sac_stiffness, agents/seeds/sac_stiffness/seed_1, agents/seeds/sac_stiffness/seed_2,
         agents/seeds/sac_stiffness/seed_3, agents/seeds/sac_stiffness/seed_4,
         agents/td3_stiffness, agents/seeds/td3_stiffness/seed_1, agents/seeds/td3_stiffness/seed_2,
         agents/seeds/td3_stiffness/seed_3, agents/seeds/td3_stiffness/seed_4,
         agents/tqc_stiffness, agents/seeds/tqc_stiffness/seed_1, agents/seeds/tqc_stiffness/seed_2,
         agents/seeds/tqc_stiffness/seed_3, agents/seeds/tqc_stiffness/seed_4]
# robustness ladders (as v2's) on the 0.8 Hz knee gait, whose episodes are v2's: v2's second ladder
# reference (the 20 deg sine) lies inside broad_band
ladders:
  references: [0]
  friction: [0, 0.25, 0.5, 1.0, 1.5]
  mismatch: [0, 0.05, 0.1, 0.2, 0.3]
  noise: [0, 0.5, 1, 2, 4]
  delay: [0, 1, 2, 3]
  torque_limit_nm: [120, 100, 80, 60, 40]
# the agents-with-preview issue's targets (nominal plant, 5 training seeds, IQM with intervals), measured
# here (vts_rl/benchmark/targets.py; report section "Targets"): a stiffness-task group beats the least-energy
# of the laws and the oracle on >= 80 % of the IID cases and >= 50 % of the OOD ones, passing the gate on every
# case; the full-task agents pass the gate on every nominal case of both splits; on the OOD split a stiffness-task
# group's normalized energy score is above the oracle's (both over the cases where both have a score, as in
# every score_at_least target); the best learned agent's score is at least 0.9x the MPC's: mpc_h0.25's for
# every group, and mpc_h0.5's, the MPC with the same preview, for bc_vts (0.5 s). The issue's "< 1 ms per
# control step" is timed by benchmarks/bench_policy_step.py, not here: a report's bytes do not depend on the
# machine.
targets:
  - {kind: wins_share, agents: [ppo_stiffness, sac_stiffness, td3_stiffness, tqc_stiffness, bc_vts],
     scenario: nominal, split: iid, against: [antiresonance, second_mode, stiff, oracle], share: 0.8}
  - {kind: wins_share, agents: [ppo_stiffness, sac_stiffness, td3_stiffness, tqc_stiffness, bc_vts],
     scenario: nominal, split: ood, against: [antiresonance, second_mode, stiff, oracle], share: 0.5}
  - {kind: passes_every_case, agents: [bc_vts, ppo_vts], scenario: nominal}
  # under the most drive friction the model-based side still tracks (the friction ladder's trackable level),
  # a learned agent beats the antiresonance law, on every training seed of its group
  # (vts_rl/benchmark/ladder_levels.py)
  - {kind: beats_at_trackable_level, agents: [ppo_stiffness, sac_stiffness, td3_stiffness, tqc_stiffness, bc_vts,
                                              ppo_vts, ppo_residual, ppo_robust],
     scenario: nominal, perturbation: friction, against: [antiresonance]}
  - {kind: score_at_least, agents: [ppo_stiffness, sac_stiffness, td3_stiffness, tqc_stiffness, bc_vts],
     scenario: nominal, split: ood, against: [oracle], ratio: 1.0}
  - {kind: score_at_least, agents: [bc_vts, ppo_vts, ppo_stiffness, ppo_residual, ppo_robust, sac_stiffness,
                                    td3_stiffness, tqc_stiffness],
     scenario: nominal, split: all, against: [mpc_h0.25], ratio: 0.9}
  # the MPC with the same preview: bc_vts observes 0.5 s of the reference (vts_rl/VTS-v1), mpc_h0.5 plans over
  # 0.5 s (the v0 agents observe 0.1 s: for them mpc_h0.25 above already sees further)
  - {kind: score_at_least, agents: [bc_vts], scenario: nominal, split: all, against: [mpc_h0.5], ratio: 0.9}
