# TQC (sb3-contrib) on vts_rl/VTSStiffness-v0: the stronger off-policy method beside SAC and TD3.
# Vectorized collection (16 copies), 1 gradient step per 16 transitions, two critics of 10
# quantiles with 1 dropped per critic: 1,770 env-steps/s on the 2-core machine, where 25 quantiles
# and 2 gradient steps ran at 380 (benchmarks/bench_training.py --speed-only; README "Training at
# scale"). sb3-contrib's default (5 critics of 25) costs more still.
# Tuned and kept as it was: an Optuna study (9 trials incl. this config, 300,000 steps each;
#   vts-rl tune configs/tqc_stiffness.yaml --trials 8 --with-base --timesteps 300000 --check-freq 100000 --sampler-seed 0)
# found trial 3 (lr 7e-4, gamma 0.995, tau 0.01, 4 gradient steps per 256 transitions, no quantile
# dropped) at quick-suite score 11.7 against this config's 16.2, but on training seeds it was not
# chosen on it did not hold (python benchmarks/bench_config_seeds.py; benchmarks/results/
# tqc_stiffness_seeds.json): seeds 1/2 scored 18.2/21.0 against 13.6/21.8 (3x less training time).
env_id: vts_rl/VTSStiffness-v0
env_kwargs: {scenario: wide_band, reward_shape: log}
algo: tqc
n_envs: 16
total_timesteps: 1000000
seed: 0
normalize: {norm_obs: true, norm_reward: false}
eval: {freq: 50000, episodes: 3}
checkpoint_freq: 50000
torch_threads: 1
model_kwargs:
  policy: MlpPolicy
  learning_rate: 0.0003
  buffer_size: 500000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  top_quantiles_to_drop_per_net: 1
  policy_kwargs: {net_arch: [128, 128], n_critics: 2, n_quantiles: 10}
