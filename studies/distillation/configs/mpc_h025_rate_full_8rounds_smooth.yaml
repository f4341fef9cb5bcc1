# configs/distill/bc_vts.yaml (the shipped full-task imitation agent) with twice the DAgger data: 8 rounds of
# 16,000 labels (beta 1, 0.5, then the student alone), to see whether the student-teacher gap in the torque,
# which the blind students showed to be most of the clone's energy, closes with more of the student's own states.
# Here with the temporal smoothness term on the stiffness (weight 0.1 on its step-to-step change, as
# mpc_residual_wide.yaml): on the fast references the 8-round student's stiffness follows the motion's phase,
# and its stiffness work is 40-50 % of its energy (references 05 and 12).
#   vts-rl distill studies/distillation/configs/mpc_h025_rate_full_8rounds_smooth.yaml --out runs/bc_vts_8rounds_smooth
student: ../../../configs/ppo_vts_v1.yaml
teacher: mpc_h0.25
teacher_settings: {torque_rate_weight_j_per_nm2: 1.0e-4}
rounds: 8
steps_per_round: 16000
beta: [1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001, temporal_smoothness: [0.0, 0.1]}
seed: 0
