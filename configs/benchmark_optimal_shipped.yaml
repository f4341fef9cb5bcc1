# configs/benchmark_optimal.yaml restricted to the references whose optimal-control solutions
# ship in vts_rl/data/optimal (the seven sines, the chirp and the multi-sine): the suite of
# docs/benchmark_optimal/report.md, which runs in about a minute.
version: 1
seeds:
- 0
episode_steps: 1000
scenarios:
- nominal
references:
- kind: sine
  frequency_hz: 0.5
  amplitude_deg: 10.0
- kind: sine
  frequency_hz: 1.0
  amplitude_deg: 10.0
- kind: sine
  frequency_hz: 1.5
  amplitude_deg: 10.0
- kind: sine
  frequency_hz: 2.0
  amplitude_deg: 10.0
- kind: sine
  frequency_hz: 2.5
  amplitude_deg: 10.0
- kind: sine
  frequency_hz: 3.0
  amplitude_deg: 10.0
- kind: sine
  frequency_hz: 3.5
  amplitude_deg: 10.0
- kind: chirp
  f_start_hz: 0.5
  f_end_hz: 3.5
  duration_s: 10.0
  amplitude_deg: 10.0
- kind: multisine
  amplitudes_deg:
  - 7.0
  - 3.0
  frequencies_hz:
  - 1.5
  - 2.7
  phases_rad:
  - 0.0
  - 0.0
baselines:
- antiresonance
- second_mode
- oracle
- optimal
optimal:
  tolerance: antiresonance
  front_rms_deg: []
agents: []
