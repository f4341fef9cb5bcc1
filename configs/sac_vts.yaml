# SAC on vts_rl/VTS-v0 (torque and stiffness). Starting point: the hyperparameters tuned on the
# stiffness task (configs/sac_stiffness.yaml: 16 copies in the native VecEnv, 4 gradient steps per
# 256 transitions) with the references and reward of configs/ppo_vts.yaml (wide_band, quadratic).
# Tuned and kept as it is: an Optuna study (7 trials incl. this config, 300,000 steps each;
#   vts-rl tune configs/sac_vts.yaml --trials 6 --with-base --timesteps 300000 --check-freq 100000 --sampler-seed 0)
# found trial 1 (lr 6.5e-4, batch 128, gamma 0.99, 1 gradient step per 16 transitions) at quick-suite
# score 3,917 against this config's 13,857 (RMS error 30x and 35x the law's: no trial tracks at 300,000
# steps). At the full budget on training seeds it was not chosen on (python benchmarks/bench_config_seeds.py
# configs/sac_vts.yaml runs/tune_sac_vts/best_config.yaml --seeds 1,2 --timesteps 1000000 --check-freq 250000;
# benchmarks/results/sac_vts_seeds.json) it did not hold: seeds 1/2 scored 836/259 against 7,539/138
# (RMS error 4.7/1.54 deg against 12.6/1.87; the law: 0.27), at 3x the training time. Both configs were
# still improving at 1M steps (PPO on this task trains for 8M): SAC does not learn VTS-v0 in this budget.
env_id: vts_rl/VTS-v0
env_kwargs: {scenario: wide_band}
algo: sac
n_envs: 16
total_timesteps: 1000000
seed: 0
normalize: {norm_obs: true, norm_reward: false}
eval: {freq: 50000, episodes: 3}
checkpoint_freq: 50000
torch_threads: 1
model_kwargs:
  policy: MlpPolicy
  learning_rate: 0.0016319488770709706
  buffer_size: 500000
  learning_starts: 5000
  batch_size: 256
  tau: 0.01
  gamma: 0.995
  train_freq: 16
  gradient_steps: 4
  policy_kwargs: {net_arch: [128, 128]}
