# mpc_rate_full.yaml with more references and more labels: 2.5 s collection episodes (four times the
# references per round: 10 s episodes gave 16 per round) and 6 rounds (96,000 labels). Chosen after
# mpc_rate_full.yaml's student passed 5 of 12 validation references (its data: 64 references).
#   vts-rl distill studies/distillation/configs/mpc_rate_full_short.yaml --out runs/bc_full_mpc_rate_short
student: ../../../configs/ppo_vts_broad.yaml
teacher: mpc_h0.25_w1e4_r1e-4
rounds: 6
steps_per_round: 16000
beta: [1.0, 0.5, 0.25, 0.0, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001}
seed: 0
student_overrides: [env_kwargs.preview_steps=10, env_kwargs.preview_horizon_s=0.5, env_kwargs.max_episode_steps=250]
