env_kwargs:
  preview_horizon_s: 0.1
  preview_steps: 5
  reward_shape: log
  scenario: broad_band
n_envs: 16
seed: 0
normalize:
  norm_obs: true
  norm_reward: true
eval:
  freq: 10000
  episodes: 5
  env_kwargs: {}
checkpoint_freq: 10000
torch_threads: 1
algo: ppo
env_id: vts_rl/VTSStiffness-v0
model_kwargs:
  batch_size: 512
  learning_rate: 0.0003
  n_steps: 256
  policy: MlpPolicy
  policy_kwargs:
    activation_fn: tanh
    log_std_init: -2.0
    net_arch:
    - 128
    - 128
  temporal_smoothness: 1.0
total_timesteps: 1000000
