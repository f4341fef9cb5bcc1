# PPO on vts_rl/VTSResidual-v0 with domain randomization (the `randomized` scenario): each episode's
# drive friction is 0-150 % of Table I, every plant parameter up to 30 % off the model, and the
# measurement carries the noise scenario's noise; references from the wide_band family. The recipe of
# ppo_residual.yaml otherwise. The robust agent of the v2 benchmark's ladders: today's agents never
# saw friction in training and fail there.
env_id: vts_rl/VTSResidual-v0
env_kwargs: {scenario: [wide_band, randomized], reward_shape: log}
algo: ppo
n_envs: 16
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
