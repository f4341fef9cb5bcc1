# TD3 on vts_rl/VTS-v0. Budget: about 100-300 env-steps/s on the 2-core machine.
env_id: vts_rl/VTS-v0
env_kwargs: {}
algo: td3
n_envs: 4
total_timesteps: 100000
seed: 0
normalize: {norm_obs: true, norm_reward: false}
eval: {freq: 20000, episodes: 3}
checkpoint_freq: 20000
torch_threads: 1
model_kwargs:
  policy: MlpPolicy
  learning_rate: 0.0003
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 2
  action_noise: {type: normal, sigma: 0.1}
  policy_kwargs: {net_arch: [128, 128]}
