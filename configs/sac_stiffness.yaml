# SAC on vts_rl/VTSStiffness-v0 (stiffness only; the feedback-linearization baseline tracks).
# Vectorized collection: 16 copies in the native VecEnv, 2 gradient steps per 16 transitions
# (chosen by measurement, benchmarks/bench_training.py; see README "Training at scale"):
# about 1,300 env-steps/s on the 2-core machine against about 340 with the earlier 4 copies and
# 2 gradient steps per 4 transitions. Same references and reward shape as configs/ppo_stiffness.yaml.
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
  learning_rate: 0.0003
  buffer_size: 500000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 2
  policy_kwargs: {net_arch: [128, 128]}
