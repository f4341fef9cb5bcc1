# The student of configs/distill/bc_vts.yaml (the shipped full-task imitation agent) with its actor blind
# to its own stiffness (hidden_inputs: its first layer's weights on the stiffness entry are zero): the MPC
# teacher keeps the stiffness it finds, so a student that sees it learns to copy it and its imitation errors
# add up (the stiffness drift of studies/distillation/README.md); this student's stiffness command is a
# function of the motion and the reference only. Here with the temporal smoothness term on the stiffness
# (weight 0.1 on its step-to-step change, as mpc_residual_wide.yaml), so that it does not follow the motion's phase.
#   vts-rl distill studies/distillation/configs/mpc_h025_rate_full_blind_smooth.yaml --out runs/bc_vts_h025_blind_smooth
student: ../../../configs/ppo_vts_v1.yaml
teacher: mpc_h0.25
teacher_settings: {torque_rate_weight_j_per_nm2: 1.0e-4}
rounds: 4
steps_per_round: 16000
beta: [1.0, 0.5, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001, temporal_smoothness: [0.0, 0.1]}
hidden_inputs: [stiffness]
seed: 0
