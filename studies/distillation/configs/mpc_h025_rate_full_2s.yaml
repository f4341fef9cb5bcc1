# mpc_h025_rate_full.yaml with 2 s collection episodes (env_kwargs.max_episode_steps=200) and 5 rounds:
# that student passed 12 / 12 validation references but spent 4.5x its teacher's energy, and the cause was
# measured (`README.md`): in the first 0.1 s it keeps its stiffness where the teacher lowers it (240 -> 212
# Nm/rad), then holds the higher one, and so does the teacher at the student's states (the MPC holds
# whatever stiffness it is at). With 10 s episodes the first 0.1 s are 1 % of the labels; with 2 s, 5 %.
#   vts-rl distill studies/distillation/configs/mpc_h025_rate_full_2s.yaml --out runs/bc_full_mpc_h025_rate_2s
student: ../../../configs/ppo_vts_broad.yaml
teacher: mpc_h0.25
teacher_settings: {torque_rate_weight_j_per_nm2: 1.0e-4}
rounds: 5
steps_per_round: 16000
beta: [1.0, 0.5, 0.25, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001}
seed: 0
student_overrides: [env_kwargs.preview_steps=10, env_kwargs.preview_horizon_s=0.5, env_kwargs.max_episode_steps=200]
