# TQC (sb3-contrib) on vts_rl/VTS-v0 (torque and stiffness). The settings of configs/tqc_stiffness.yaml
# (16 copies, 1 gradient step per 16 transitions, two critics of 10 quantiles, 1 dropped per critic)
# with the references and reward of configs/ppo_vts.yaml (wide_band, quadratic).
# Tuned (an Optuna study, 7 trials incl. this config, 300,000 steps each, 18 min here;
#   vts-rl tune configs/tqc_vts.yaml --trials 6 --with-base --timesteps 300000 --check-freq 100000 --sampler-seed 0)
# and kept for now: trial 1 (lr 6.5e-4, batch 128, gamma 0.99, tau 0.01, 1 gradient step per 16 transitions,
# learning_starts 5000, net 128x128, 2 quantiles dropped per critic) scored 285 on the quick suite against this
# config's 470 (energy 5.8x / 5.1x, RMS error 7.0x / 9.6x the law's: neither tracks at 300,000 steps), the
# five others 900-8,680 (pruned). Not yet checked on training seeds it was not chosen on at the full budget
# (benchmarks/bench_config_seeds.py, as configs/sac_vts.yaml was), so not adopted.
env_id: vts_rl/VTS-v0
env_kwargs: {scenario: wide_band}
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
