# The main suite's nominal scenario (both evaluation seeds, the ten references of benchmark_suite.yaml) with the
# optimal-control method: per episode the least energy from that episode's start at an RMS error
# no larger than the antiresonance baseline's (vts_rl.optimal), and that episode's front on a grid of RMS
# bounds. All 200 solutions ship in vts_rl/data/optimal (a test checks it), so its report
# (docs/benchmark_optimal) takes about a minute; the twenty episode solutions were computed by IPOPT with
#   VTS_RL_OPTIMAL_COMPILE=1 vts-rl optimal --suite configs/benchmark_optimal.yaml --out vts_rl/data/optimal --jobs 2
# (before stage_ipm), the 180 front points by stage_ipm with the same command (2026-12-20; the 0.01 and 0.02 deg
# points and the 53 points whose chain they changed 2026-12-21)
version: 1
seeds: [0, 1]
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
# the receding-horizon MPC baselines (vts_rl/mpc, docs/baselines.md) with 0.25, 0.5 and 1 s preview; their 60
# episodes ship in vts_rl/data/mpc (actions and solve times, replayed by the benchmark), computed with
#   vts-rl mpc --suite configs/benchmark_optimal.yaml --out vts_rl/data/mpc --jobs 2
baselines: [antiresonance, second_mode, stiff, oracle, mpc_h0.25, mpc_h0.25_w1e4, mpc_h0.5, mpc_h1, optimal]
optimal:
  tolerance: antiresonance
  # the front of every episode on a log-spaced grid (vts_rl.optimal.front.FRONT_GRID_DEG and 0.01 deg): each method is
  # placed against its own episode's front at its own RMS error
  # 0.01 and 0.02 deg: the MPC baselines track at 0.03-0.06 deg, tighter than the 0.05 deg point (both are below
  # what these episodes' starts allow but 0.02 deg at seed 0: docs/optimal.md). Solved tightest bound first (each
  # from the next tighter solve, the tightest from the rollouts), as before the outward chain that v2 uses
  # (re-solving these 200 outward, about 1 CPU-h here, is not done yet)
  front_chain: tightest_first
  front_rms_deg: [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0]
  front_episodes: all
agents: []
