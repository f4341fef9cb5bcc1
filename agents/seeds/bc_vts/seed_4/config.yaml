env_kwargs:
  scenario: broad_band
n_envs: 16
seed: 0
normalize:
  norm_obs: true
  norm_reward: true
eval:
  freq: 50000
  episodes: 3
  env_kwargs: {}
checkpoint_freq: 50000
torch_threads: 1
env_id: vts_rl/VTS-v1
algo: ppo
total_timesteps: 8000000
model_kwargs:
  policy: MlpPolicy
  learning_rate:
    linear:
    - 0.0003
    - 0.0
  n_steps: 512
  batch_size: 2048
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch:
    - 128
    - 128
    activation_fn: tanh
    log_std_init: -2.0
