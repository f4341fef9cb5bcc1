# The student of mpc_h05_rate_full.yaml (teacher mpc_h0.5, the same-preview MPC) with its actor blind
# to its own stiffness (hidden_inputs: its first layer's weights on the stiffness entry are zero): the MPC
# teacher keeps the stiffness it finds, so a student that sees it learns to copy it and its imitation errors
# add up (the stiffness drift of studies/distillation/README.md); this student's stiffness command is a
# function of the motion and the reference only.
#   vts-rl distill studies/distillation/configs/mpc_h05_rate_full_blind.yaml --out runs/bc_vts_h05_blind
student: ../../../configs/ppo_vts_v1.yaml
teacher: mpc_h0.5
teacher_settings: {torque_rate_weight_j_per_nm2: 1.0e-4}
rounds: 4
steps_per_round: 16000
beta: [1.0, 0.5, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001}
hidden_inputs: [stiffness]
seed: 0
