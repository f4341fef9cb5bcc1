# TD3 on vts_rl/VTS-v0 (torque and stiffness). The settings of configs/td3_stiffness.yaml (16 copies in
# the native VecEnv, 2 gradient steps per 16 transitions, Gaussian action noise 0.1) with the references
# and reward of configs/ppo_vts.yaml (wide_band, quadratic).
# Tuned and kept as it is: an Optuna study (7 trials incl. this config, 300,000 steps each, 9 min 54 s here;
#   vts-rl tune configs/td3_vts.yaml --trials 6 --with-base --timesteps 300000 --check-freq 100000 --sampler-seed 0)
# found nothing better: this config scored 1,556 on the quick suite (energy 5.8x the law's, RMS error 16x),
# trial 2 (lr 8.8e-4, gamma 0.995, tau 0.01, 1 gradient step per 16 transitions, noise 0.2) 1,575, trial 1
# 2,066, the four others pruned at 100,000 steps (9,003-29,532). No trial tracks at 300,000 steps, as with
# SAC (configs/sac_vts.yaml); the quick suite is the main suite's references, not the v2 test set.
env_id: vts_rl/VTS-v0
env_kwargs: {scenario: wide_band}
algo: td3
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
  gradient_steps: 2
  action_noise: {type: normal, sigma: 0.1}
  policy_kwargs: {net_arch: [128, 128]}
