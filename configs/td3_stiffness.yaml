# TD3 on vts_rl/VTSStiffness-v0 (stiffness only; the feedback-linearization baseline tracks).
# Vectorized collection as configs/sac_stiffness.yaml: 16 copies, 2 gradient steps per 16
# transitions (measured with benchmarks/bench_training.py; see README "Training at scale").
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
