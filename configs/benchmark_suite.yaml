# Benchmark suite v1: every method runs every (scenario, reference, seed) case through
# vts_rl.evaluation.run_episode. The shipped agents train on the nominal plant with references
# drawn from the wide_band family (sines, chirps, multi-sines, steps; 0.5-3.5 Hz; 5-15 deg): the
# references below are fixed members of that family, not held out. What is held out is the
# plant: drive friction, model mismatch and sensor noise are never seen in training.
# `optimal` is the trajectory optimum per episode (that episode's own start and true plant, RMS error
# no larger than the antiresonance baseline's), the energy every "x optimal" divides by, and per
# reference the energy-vs-RMS-error front (nominal, seed 0) at 0.5, 1 and 2 deg, where the agents'
# errors lie. Its 110 solutions ship in the package, solved ahead of time (hours each for some; the
# same command with --status lists them with their solve times; docs/optimal.md) with
#   VTS_RL_OPTIMAL_COMPILE=1 vts-rl optimal --suite configs/benchmark_suite.yaml --out vts_rl/data/optimal --jobs 2
# which resumes, so the benchmark only replays them (a fresh clone solves nothing).
version: 1
# protocol 3 (vts_rl/benchmark/gate.py): wins need the winner to pass the tracking gate, min(10 % of the
# reference's own RMS, 1 deg); energies within 1 % tie
protocol: 3
gate: {relative: 0.1, max_deg: 1.0, tie_energy: 0.01, tie_rms_deg: 0.01}
# ten evaluation seeds (starts; plants in `mismatch`); the optimum is shipped for seeds 0 and 1
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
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
# mpc_h0.25: receding-horizon MPC with a 0.25 s preview (vts_rl/mpc), the configuration that solves within a
# control period; its 400 episodes ship in vts_rl/data/mpc (actions and solve times, replayed), computed with
#   vts-rl mpc --suite configs/benchmark_suite.yaml --out vts_rl/data/mpc --jobs 2
baselines: [antiresonance, second_mode, stiff, oracle, mpc_h0.25, mpc_h0.25_w1e4, optimal]
optimal:
  tolerance: antiresonance
  front_rms_deg: [0.5, 1.0, 2.0]
  seeds: [0, 1]
agents: [agents/ppo_vts, agents/ppo_stiffness, agents/ppo_residual]
