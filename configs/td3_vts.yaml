# TD3 on vts_rl/VTS-v0 (torque and stiffness). The settings of configs/td3_stiffness.yaml (16 copies in
# the native VecEnv, 2 gradient steps per 16 transitions, Gaussian action noise 0.1) with the references
# and reward of configs/ppo_vts.yaml (wide_band, quadratic).
# Not tuned on this task yet (the SAC study on it, configs/sac_vts.yaml, found no trial that tracks
# within 1M steps).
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
