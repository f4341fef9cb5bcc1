# The student of mpc_residual_wide.yaml: configs/ppo_residual.yaml's algorithm and network in the residual
# task with residual ranges that cover the actuator (the stiffness offset spans k_min-k_max around the law,
# the residual torque +-40 Nm), on the broad_band family, 2.5 s episodes (more references per round).
# Residual ranges this wide are not a registered env id: a pilot, evaluated by evaluate.py with its env_kwargs.
env_id: vts_rl/VTSResidual-v0
env_kwargs: {scenario: broad_band, reward_shape: log, residual_stiffness_nm_per_rad: 300.0, residual_torque_nm: 40.0,
             max_episode_steps: 250}
algo: ppo
n_envs: 32
total_timesteps: 6000000
seed: 0
normalize: {norm_obs: true, norm_reward: true}
eval: {freq: 50000, episodes: 3}
checkpoint_freq: 50000
torch_threads: 1
model_kwargs:
  policy: MlpPolicy
  learning_rate: {linear: [0.0003, 0.0]}
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -2.0}
  temporal_smoothness: [0.0, 1.0]
