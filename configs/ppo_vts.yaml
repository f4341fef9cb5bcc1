# PPO on vts_rl/VTS-v0 (torque and stiffness). Trained on the wide_band scenario: sines, chirps,
# multi-sines and frequency steps in 0.5-3.5 Hz, 5-15 deg (agents trained on 1-3 Hz sines alone
# failed the benchmark's 0.5 and 3.5 Hz sines: 2.2 and 7.5 deg RMS).
# Budget: about 11k env-steps/s on the 2-core machine (native vector env): 8M steps, about 12 minutes.
# Small exploration noise (log_std_init -2: 16 Nm) and a learning rate annealed to 0 let the
# torque settle; the stiffness action is left unsmoothed.
env_id: vts_rl/VTS-v0
env_kwargs: {scenario: wide_band}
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
