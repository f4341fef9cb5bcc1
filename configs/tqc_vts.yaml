# TQC (sb3-contrib) on vts_rl/VTS-v0 (torque and stiffness). The settings of configs/tqc_stiffness.yaml
# (16 copies, 1 gradient step per 16 transitions, two critics of 10 quantiles, 1 dropped per critic)
# with the references and reward of configs/ppo_vts.yaml (wide_band, quadratic).
# Tuned and kept as it is: an Optuna study (7 trials incl. this config, 300,000 steps each, 18 min here;
#   vts-rl tune configs/tqc_vts.yaml --trials 6 --with-base --timesteps 300000 --check-freq 100000 --sampler-seed 0)
# found trial 1 (overrides: model_kwargs.learning_rate=0.0006466422717414558 batch_size=128 gamma=0.99 tau=0.01
# learning_starts=5000 top_quantiles_to_drop_per_net=2, the rest as here) at quick-suite score 285 against this
# config's 470 (energy 5.8x / 5.1x, RMS error 7.0x / 9.6x the law's: neither tracks at 300,000 steps), the five
# others 900-8,680 (pruned). On training seeds it was not chosen on, at the study's budget (python
# benchmarks/bench_config_seeds.py configs/tqc_vts.yaml TRIAL1 --seeds 1,2 --timesteps 300000 --check-freq 100000,
# TRIAL1 = this file with the overrides above; benchmarks/results/tqc_vts_seeds.json; 7 min per run here) it did
# not hold: seeds 1/2 scored 409/236 against 213/514 (RMS error 7.8x/6.4x against 7.9x/9.7x the law's, energy
# 6.7x/5.8x against 3.4x/5.5x). Checked at 300,000 rather than the full 1M steps: 4 runs at 1M are ~1.6 h here.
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
