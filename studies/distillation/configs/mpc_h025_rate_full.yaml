# mpc_rate_full.yaml with the tightly tracking teacher: mpc_h0.25 (tracking weight 1e5 W/rad^2) with the
# torque-rate cost 1e-4 J/Nm^2 (`teacher_settings`). mpc_rate_full.yaml's student passed 5 / 12 validation
# references behind a teacher at 0.35 deg median, near the gates (0.36-1 deg); this teacher tracks at 0.072 deg
# (12 / 12, 0.57x the oracle's energy: teacher_in_task.py --teacher mpc_h0.25 --torque-rate 1e-4), leaving
# the student's imitation error room inside the gate.
#   vts-rl distill studies/distillation/configs/mpc_h025_rate_full.yaml --out runs/bc_full_mpc_h025_rate
student: ../../../configs/ppo_vts_broad.yaml
teacher: mpc_h0.25
teacher_settings: {torque_rate_weight_j_per_nm2: 1.0e-4}
rounds: 4
steps_per_round: 16000
beta: [1.0, 0.5, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001}
seed: 0
student_overrides: [env_kwargs.preview_steps=10, env_kwargs.preview_horizon_s=0.5]
