# PPO on vts_rl/VTS-v0 (torque and stiffness) over the broad_band family:
# configs/ppo_vts.yaml's algorithm and network unchanged, only the env and the family differ. Also the
# student of configs/distill/mpc_vts_broad.yaml (behaviour cloning + DAgger from the MPC baseline) and its
# RL fine-tuning:
#   vts-rl distill configs/distill/mpc_vts_broad.yaml --out runs/bc_vts
#   vts-rl train configs/ppo_vts_broad.yaml init_from=runs/bc_vts --out runs/bc_rl_vts
env_id: vts_rl/VTS-v0
env_kwargs: {scenario: broad_band}
algo: ppo
n_envs: 16
total_timesteps: 8000000
seed: 0
normalize: {norm_obs: true, norm_reward: true}
eval: {freq: 50000, episodes: 3}
checkpoint_freq: 50000
torch_threads: 1
model_kwargs:
  policy: MlpPolicy
  learning_rate: {linear: [0.0003, 0.0]}
  n_steps: 512
  batch_size: 2048
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -2.0}
