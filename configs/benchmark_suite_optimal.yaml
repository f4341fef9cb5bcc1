# configs/benchmark_suite.yaml with the optimal-control method: per episode (4 scenarios x 10
# references x 2 seeds) the least energy from that episode's own start and true plant at an RMS
# error no larger than the antiresonance baseline's, and per reference the energy-vs-RMS-error
# front (nominal, seed 0) at 0.5, 1 and 2 deg, where the agents' errors lie. The solutions are
# computed ahead of time into the package's shipped cache (10-20 CPU-hours on two cores, docs/optimal.md):
#   vts-rl optimal --suite configs/benchmark_suite_optimal.yaml --out vts_rl/data/optimal --jobs 2
# (resumable: solved cases are skipped). Until every solution ships, the main suite runs without it.
version: 1
seeds: [0, 1]
episode_steps: 1000
scenarios: [nominal, friction, mismatch, noise]
references:
  - {kind: sine, frequency_hz: 0.5, amplitude_deg: 10.0}
  - {kind: sine, frequency_hz: 1.0, amplitude_deg: 10.0}
  - {kind: sine, frequency_hz: 1.5, amplitude_deg: 10.0}
  - {kind: sine, frequency_hz: 2.0, amplitude_deg: 10.0}
  - {kind: sine, frequency_hz: 2.5, amplitude_deg: 10.0}
  - {kind: sine, frequency_hz: 3.0, amplitude_deg: 10.0}
  - {kind: sine, frequency_hz: 3.5, amplitude_deg: 10.0}
  - {kind: chirp, f_start_hz: 0.5, f_end_hz: 3.5, duration_s: 10.0, amplitude_deg: 10.0}
  - {kind: multisine, amplitudes_deg: [7.0, 3.0], frequencies_hz: [1.5, 2.7], phases_rad: [0.0, 0.0]}
  - {kind: steps, frequencies_hz: [1.5, 2.5, 2.0], hold_s: 3.0, transition_s: 0.5, amplitude_deg: 10.0}
baselines: [antiresonance, second_mode, stiff, oracle, optimal]
optimal:
  tolerance: antiresonance
  front_rms_deg: [0.5, 1.0, 2.0]
agents: [agents/ppo_vts, agents/ppo_stiffness, agents/ppo_residual]
