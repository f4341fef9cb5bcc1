# PPO on vts_rl/VTS-v0 (torque and stiffness). Trained on the wide_band scenario: sines, chirps,
# multi-sines and frequency steps in 0.5-3.5 Hz, 5-15 deg (agents trained on 1-3 Hz sines alone
# failed the benchmark's 0.5 and 3.5 Hz sines: 2.2 and 7.5 deg RMS).
# Budget: about 11k env-steps/s on the 2-core machine (native vector env): 8M steps, about 12 minutes.
# Tuned and kept as it was. An Optuna study on the quick suite (configs/benchmark_nominal.yaml: the main
# suite's training-family references, never the v2 test set), 15 trials incl. this config, 2,000,000 steps each:
#   vts-rl tune configs/ppo_vts.yaml --trials 6 --with-base --timesteps 2000000 --check-freq 500000 --sampler-seed 0 --out runs/tune_ppo_vts
#   vts-rl tune configs/ppo_vts.yaml --trials 8 --with-base --timesteps 2000000 --check-freq 500000 --sampler-seed 1 --out runs/tune_ppo_vts
# Its best trial (12: lr 6.2e-4 annealed, n_steps 128, batch 1024, 5 epochs, gae_lambda 0.98, clip 0.3, 64x64,
# log_std_init -1.20, temporal smoothness 1) scored 8.76 against this config's 17.70 and held at 2M steps on
# seeds it was not chosen on (benchmarks/bench_config_seeds.py, seeds 1 and 2: 4.25 / 7.62 against 29.7 / 36.6;
# benchmarks/results/ppo_vts_seeds.json), but trained at this config's 8M steps over seeds 0-4 it fell apart
# on the same suite: seed 0 terminated all 10 episodes, seeds 1-4 stopped tracking (0.19x the law's energy at
# 2.4-5.5 deg RMS, scores 15-75) where this config's five shipped seeds score 7.0-25.0 (0.59-0.87 deg).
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
