# PPO on vts_rl/VTSStiffness-v0 (stiffness only; the feedback-linearization baseline tracks).
# Budget: about 7k env-steps/s on the 2-core machine: 6M steps, about 14 minutes.
# Three choices make it learn the stiffness schedule (each measured, see agents/README.md):
# - temporal_smoothness (SmoothPPO, CAPS): any bearing motion under load costs energy; without it
#   the policy mean stays locked to the motion's phase (+-10 Nm/rad) at 5-30x the law's energy;
# - reward_shape: log, so the costs near a resonance (10^4 per step) do not drown the differences
#   between stiffness choices near the valleys (0.1 per step);
# - wide_band references (0.5-3.5 Hz, four kinds), small exploration noise, learning rate to 0.
env_id: vts_rl/VTSStiffness-v0
env_kwargs: {scenario: wide_band, reward_shape: log}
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
