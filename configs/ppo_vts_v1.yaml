# PPO on vts_rl/VTS-v1 (torque and stiffness; v1's default preview: 10 angles over 0.5 s) over the broad_band
# family: configs/ppo_vts_broad.yaml's algorithm and network on the v1 observation. The student of
# configs/distill/bc_vts.yaml (behaviour cloning + DAgger from the MPC baseline with a torque-rate cost), and,
# trained by itself, the pure-RL comparison on the same observation and family:
#   vts-rl distill configs/distill/bc_vts.yaml --out runs/bc_vts
#   vts-rl train configs/ppo_vts_v1.yaml --out runs/ppo_vts_v1
env_id: vts_rl/VTS-v1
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
