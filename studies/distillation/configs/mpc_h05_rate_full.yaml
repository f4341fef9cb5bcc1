# configs/distill/bc_vts.yaml (the shipped full-task imitation agent) with the teacher whose horizon is the
# student's preview: mpc_h0.5 (0.5 s, tracking weight 1e5 W/rad^2), the MPC that issue 33's same-preview
# target compares with, with the torque-rate cost 1e-4 J/Nm^2 of bc_vts's teacher (a torque a network can fit).
# Measured in the task first: teacher_in_task.py --teacher mpc_h0.5 --torque-rate 1e-4 --tasks full.
#   vts-rl distill studies/distillation/configs/mpc_h05_rate_full.yaml --out runs/bc_vts_h05
student: ../../../configs/ppo_vts_v1.yaml
teacher: mpc_h0.5
teacher_settings: {torque_rate_weight_j_per_nm2: 1.0e-4}
rounds: 4
steps_per_round: 16000
beta: [1.0, 0.5, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001}
seed: 0
