# SAC on vts_rl/VTSStiffness-v0 (stiffness only; the feedback-linearization baseline tracks).
# 16 copies in the native VecEnv. Hyperparameters tuned with Optuna (11 trials incl. the previous
# config, 300,000 steps each, quick-suite score = energy ratio to the law x squared RMS ratio where
# tracking is worse; trial 3 of
#   vts-rl tune configs/sac_stiffness.yaml --trials 8 --timesteps 300000 --check-freq 100000 --sampler-seed 0
# then --trials 2 --with-base) and kept because it holds on training seeds it was not chosen on
# (python benchmarks/bench_config_seeds.py, benchmarks/results/sac_stiffness_seeds.json):
# score at 300,000 steps, seeds 0/1/2: 4.13/18.7/13.7 against 19.1/42.4/25.4 for the previous
# config (lr 3e-4, batch 256, tau 0.005, gamma 0.99, 2 gradient steps every step of 16 copies),
# energy 1.6-2.7x the law's against 2.9-3.0x, and 5x less training time (4 gradient steps per 256
# transitions instead of 2 per 16). Not at the law yet: PPO reaches it (README "Training at scale").
# Same references and reward shape as configs/ppo_stiffness.yaml.
env_id: vts_rl/VTSStiffness-v0
env_kwargs: {scenario: wide_band, reward_shape: log}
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
