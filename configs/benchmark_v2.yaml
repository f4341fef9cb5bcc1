# Benchmark v2: a held-out test set. The shipped agents train on the `wide_band` scenario's family
# (training_family below, as in configs/ppo_*.yaml); every reference here lies outside it in kind, a
# frequency or the amplitude (checked when the suite loads: vts_rl/benchmark/split.py), so no agent has
# trained on any of them. Evaluation only: configs, seeds and hyperparameters are never chosen on these.
version: 1
# protocol 3 (vts_rl/benchmark/gate.py, verdicts.py): a method passes a case only if no episode terminated
# and its mean RMS error over the case's episodes is within min(10 % of the reference's own RMS, 1 deg); wins need the winner to
# pass; energies within 1 % tie. The gate is the protocol-v3 issue's default, not tuned on any result.
protocol: 3
gate: {relative: 0.1, max_deg: 1.0, tie_energy: 0.01, tie_rms_deg: 0.01}
training_family: {kinds: [sine, multisine, chirp, steps], frequency_hz: [0.5, 3.5], amplitude_deg: [5.0, 15.0]}
# ten evaluation seeds: each fixes an episode's start and, in `mismatch`, its plant (spring -9.2 % .. +9.5 %)
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
episode_steps: 1000
scenarios: [nominal, friction, mismatch, noise]
references:
  # walking: knee flexion of normal gait (vts_rl/gait.py: Schwartz et al. 2008) at three cadences
  - {kind: gait, joint: knee, cadence_hz: 0.8, amplitude_deg: 10.0}
  - {kind: gait, joint: knee, cadence_hz: 1.0, amplitude_deg: 10.0}
  - {kind: gait, joint: knee, cadence_hz: 1.2, amplitude_deg: 10.0}
  # and hip angle of normal gait (vts_rl/gait.py: Olshen et al. 1989, 39 boys) at two cadences
  - {kind: gait, joint: hip, cadence_hz: 0.8, amplitude_deg: 10.0}
  - {kind: gait, joint: hip, cadence_hz: 1.2, amplitude_deg: 10.0}
  # sines outside the trained frequency band, and inside it at amplitudes outside the trained range
  - {kind: sine, frequency_hz: 0.3, amplitude_deg: 10.0}
  - {kind: sine, frequency_hz: 4.0, amplitude_deg: 10.0}
  - {kind: sine, frequency_hz: 1.7, amplitude_deg: 20.0}
  - {kind: sine, frequency_hz: 2.6, amplitude_deg: 3.0}
  # a descending chirp over a wider band than trained, and a two-tone outside the band
  - {kind: chirp, f_start_hz: 4.0, f_end_hz: 0.4, duration_s: 10.0, amplitude_deg: 10.0}
  - {kind: multisine, amplitudes_deg: [7.0, 3.0], frequencies_hz: [0.4, 1.9], phases_rad: [0.0, 1.0]}
  # protocol v3: genuinely outside. The distances above (report section "Train/test split") put the gait curves
  # and the amplitude-only sines inside the trained band; these lie one octave outside it in frequency
  # (chosen by that rule, before any method ran on them)
  - {kind: sine, frequency_hz: 0.25, amplitude_deg: 10.0}
  - {kind: sine, frequency_hz: 7.0, amplitude_deg: 10.0}
  - {kind: multisine, amplitudes_deg: [7.0, 3.0], frequencies_hz: [0.25, 7.0], phases_rad: [0.0, 0.0]}
# the IID split: 24 references drawn from training_family by numpy's Generator with this seed (no training run
# seeds a generator with it), appended after the listed ones as "iid 01: ..." (vts_rl/benchmark/split.py)
iid_references: {count: 24, seed: 918273645}
baselines: [antiresonance, second_mode, stiff, oracle, mpc_h0.25, mpc_h0.25_w1e4, optimal]
# `optimal`: the trajectory optimum (vts_rl.optimal) of the nominal plant's seed-0 episode of every reference:
# its least energy from the episode's own start at the antiresonance baseline's RMS error (one named point)
# and at each RMS bound of the front (0.02-5 deg, chained outward from the episode's bound), so that every
# method is placed against the least energy at its own error (the normalized score's 1). The other episodes
# (friction, mismatch, noise, seeds 1-9) have none yet: about 54 CPU-h at the measured solve times. The 342
# solutions ship (--status lists them with their solve times; docs/optimal.md) from
#   vts-rl optimal --suite configs/benchmark_v2.yaml --out vts_rl/data/optimal --jobs 2
optimal: {tolerance: antiresonance, front_rms_deg: [0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0],
          scenarios: [nominal], seeds: [0]}
# every PPO agent over five training seeds (seed 0 is the shipped agent, seeds 1-4 in agents/seeds;
# agents/README.md), the robust agent (domain randomization, configs/ppo_robust.yaml; five seeds), and the
# off-policy agents on the stiffness task (SAC, TD3, TQC; five seeds each)
agents: [agents/ppo_vts, agents/seeds/ppo_vts/seed_1, agents/seeds/ppo_vts/seed_2, agents/seeds/ppo_vts/seed_3,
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
# the benchmark-v2 issue's targets, measured here (vts_rl/benchmark/targets.py; report section "Targets"):
# the stiffness agents (every algorithm) within 20 % of the least-energy model-based method on every single sine and below it
# on every other reference, at no worse tracking (nominal plant); the VTS-v0 agent at most 0.5 deg RMS
# (nominal plant); the robust agent below the model-based opponent on energy and tracking under drive friction.
targets:
  - {kind: energy_per_reference, agents: [ppo_stiffness, sac_stiffness, td3_stiffness, tqc_stiffness],
     scenario: nominal, single_sine_within: 0.2}
  - {kind: rms_at_most, agents: [ppo_vts], scenario: nominal, rms_deg: 0.5}
  - {kind: beats_opponent, agents: [ppo_robust], scenario: friction}
  # the agents-with-preview issue's friction target: under the most drive friction the model-based side still
  # tracks (the friction ladder's trackable level), a learned agent beats the antiresonance law, on every training
  # seed of its group (vts_rl/benchmark/ladder_levels.py)
  - {kind: beats_at_trackable_level, agents: [ppo_vts, ppo_stiffness, ppo_residual, ppo_robust, sac_stiffness,
                                              td3_stiffness, tqc_stiffness],
     scenario: nominal, perturbation: friction, against: [antiresonance]}
# robustness ladders: each perturbation alone on the nominal plant (vts_rl/benchmark/ladders.py), on the
# 0.8 Hz gait and the 20 deg sine at 1.7 Hz; score = fraction of levels at which every episode passes the gate
# (protocol v3; v2 used a fixed 1 deg bound).
# (First tried: the 1 Hz gait and the descending chirp; on the chirp every method's nominal RMS error is
# 0.27-6.9 deg, the laws' 0.89-0.96, at the bound itself, so every score came out 0. This choice of
# evaluation references was made after seeing that; no method was tuned on any test reference.)
ladders:
  references: [0, 7]
  friction: [0, 0.25, 0.5, 1.0, 1.5]
  mismatch: [0, 0.05, 0.1, 0.2, 0.3]
  noise: [0, 0.5, 1, 2, 4]
  delay: [0, 1, 2, 3]
  torque_limit_nm: [120, 100, 80, 60, 40]
