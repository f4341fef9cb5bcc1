# A quick suite for iterating on agents: the nominal scenario of benchmark_suite.yaml, one seed,
# the two analytic laws, the best constant stiffness (oracle) and no shipped agents (add yours with
# --agents). About 10 s per agent. configs/benchmark_optimal.yaml adds the optimal-control method.
#   vts-rl benchmark --suite configs/benchmark_nominal.yaml --agents runs/my_run --out reports/quick
version: 1
seeds: [0]
episode_steps: 1000
scenarios: [nominal]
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
baselines: [antiresonance, second_mode, oracle]
agents: []
