# PPO on vts_rl/VTSStiffness-v0 over the broad_band family: configs/ppo_stiffness.yaml's
# algorithm and network unchanged (its choices are measured in agents/README.md), only the env and the
# family differ. Also the student of configs/distill/oracle_stiffness_broad.yaml (behaviour cloning + DAgger
# from the oracle), and its RL fine-tuning:
#   vts-rl distill configs/distill/oracle_stiffness_broad.yaml --out runs/bc_stiffness
#   vts-rl train configs/ppo_stiffness_broad.yaml init_from=runs/bc_stiffness --out runs/bc_rl_stiffness
env_id: vts_rl/VTSStiffness-v0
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
