# TD3 on vts_rl/VTSStiffness-v0 (stiffness only; the feedback-linearization baseline tracks).
# Vectorized collection as configs/sac_stiffness.yaml: 16 copies, 2 gradient steps per 16
# transitions (measured with benchmarks/bench_training.py; see README "Training at scale").
# Tuned and kept as it was: an Optuna study (9 trials incl. this config, 300,000 steps each;
#   vts-rl tune configs/td3_stiffness.yaml --trials 8 --with-base --timesteps 300000 --check-freq 100000 --sampler-seed 0)
# found nothing better: this config scored 3.86 on the quick suite (energy 1.30x the law's, RMS 1.72x),
# the best trial 4.98, the others 6.4-194.
env_id: vts_rl/VTSStiffness-v0
env_kwargs: {scenario: wide_band, reward_shape: log}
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
