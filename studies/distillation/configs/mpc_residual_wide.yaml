# mpc_h0.25_w1e4 (0.25 s preview, tracking weight 1e4 W/rad^2: passes the gate on all 12 validation
# references at half the oracle's energy) cloned into the residual task: the student adds to the env's
# feedback-linearization torque and antiresonance stiffness what turns them into the MPC's commands
# (vts_rl.distill.teachers), instead of representing the whole torque as the full-task student must.
#   vts-rl distill studies/distillation/configs/mpc_residual_wide.yaml --out runs/bc_residual_mpc
student: residual_wide_student.yaml
teacher: mpc_h0.25_w1e4
rounds: 5
steps_per_round: 20000
beta: [1.0, 0.5, 0.25, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001, temporal_smoothness: [0.0, 0.1]}
seed: 0
