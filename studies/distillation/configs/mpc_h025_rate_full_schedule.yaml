# mpc_h025_rate_full.yaml (the teacher mpc_h0.25 + torque rate 1e-4) on the v1 student, with the stiffness
# labels from the teacher's own schedule (`stiffness_label: schedule`): the clones of that config hold a
# stiffness they drifted to, because the MPC asked from a drifted state holds it (stiffness_drift.py).
#   vts-rl distill studies/distillation/configs/mpc_h025_rate_full_schedule.yaml --out runs/bc_full_schedule
student: ../../../configs/ppo_vts_v1.yaml
teacher: mpc_h0.25
teacher_settings: {torque_rate_weight_j_per_nm2: 1.0e-4}
rounds: 4
steps_per_round: 16000
beta: [1.0, 0.5, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001}
stiffness_label: schedule
seed: 0
