# Benchmark v2's held-out test set with the optimal-control bound: nominal plant, evaluation seed 0,
# the eleven test references of configs/benchmark_v2.yaml; per episode the least energy from that
# episode's start at an RMS error no larger than the antiresonance baseline's (vts_rl.optimal), so
# every method's energy reads as a multiple of the optimum. Not all eleven solutions ship yet (the
# --status command lists them; the 0.8 Hz gait's formulation-1 solution, 4841 s, was withdrawn with
# every formulation-1 solution when the objective scaling changed the optima: docs/optimal.md).
# They are solved on first use or ahead of time with
#   vts-rl optimal --suite configs/benchmark_v2_optimal.yaml --out vts_rl/data/optimal
version: 1
training_family: {kinds: [sine, multisine, chirp, steps], frequency_hz: [0.5, 3.5], amplitude_deg: [5.0, 15.0]}
seeds: [0]
episode_steps: 1000
scenarios: [nominal]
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
baselines: [antiresonance, second_mode, stiff, oracle, optimal]
optimal:
  tolerance: antiresonance
  front_rms_deg: []
agents: [agents/ppo_vts, agents/ppo_stiffness, agents/ppo_residual]
