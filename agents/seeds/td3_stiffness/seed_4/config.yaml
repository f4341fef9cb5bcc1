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
algo: td3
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
  gradient_steps: 2
  action_noise:
    type: normal
    sigma: 0.1
  policy_kwargs:
    net_arch:
    - 128
    - 128
