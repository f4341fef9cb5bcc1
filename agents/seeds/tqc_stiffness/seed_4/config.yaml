env_kwargs:
  scenario: wide_band
  reward_shape: log
n_envs: 16
seed: 4
normalize:
  norm_obs: true
  norm_reward: false
eval:
  freq: 50000
  episodes: 3
  env_kwargs: {}
checkpoint_freq: 50000
torch_threads: 1
env_id: vts_rl/VTSStiffness-v0
algo: tqc
total_timesteps: 1000000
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
  policy_kwargs:
    net_arch:
    - 128
    - 128
    n_critics: 2
    n_quantiles: 10
