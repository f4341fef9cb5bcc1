# PPO on vts_rl/VTSStiffness-v1 (stiffness only; v1's default preview: 10 angles over 0.5 s) over the broad_band
# family: configs/ppo_stiffness_broad.yaml's algorithm, network, reward shape and budget on the v1 observation
# (nothing retuned). The stiffness task's pure-RL entry with the agents-with-preview issue's observation and family:
#   vts-rl train configs/ppo_stiffness_v1.yaml --seeds 0-4
# Held out on the broad_band test set it passes what the shipped v0 agent passes (studies/distillation/README.md,
# "Pure RL on the same observation and family"); not shipped: it adds nothing measurable to the shipped v0 agent,
# and the wheel's room under PyPI's limit (docs/getting-started.md) is kept for data.
env_id: vts_rl/VTSStiffness-v1
env_kwargs: {scenario: broad_band, reward_shape: log}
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
  temporal_smoothness: 1.0
