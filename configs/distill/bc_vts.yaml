# The shipped full-task imitation agent (agents/bc_vts, seeds 1-4 in agents/seeds/bc_vts): behaviour cloning +
# DAgger (vts-rl distill) of the MPC baseline mpc_h0.25 (0.25 s preview, tracking weight 1e5 W/rad^2) with a
# torque-rate cost of 1e-4 J/Nm^2 (`teacher_settings`: its torque is then a function a network can fit) into
# the [128, 128] student of configs/ppo_vts_v1.yaml (vts_rl/VTS-v1, broad_band). Chosen on 12 validation
# references drawn from broad_band with a seed no config or suite uses, never on a test reference
# (studies/distillation/README.md, "Full-task students of the torque-rate teachers"). About 14 minutes on one
# core; every label is an MPC solve from the visited state (4 x 16,000).
#   vts-rl distill configs/distill/bc_vts.yaml --out runs/bc_vts                 # seed 0
#   vts-rl distill configs/distill/bc_vts.yaml --seed 1 --out runs/bc_vts_seed1  # seeds 1-4 likewise
student: ../ppo_vts_v1.yaml
teacher: mpc_h0.25
teacher_settings: {torque_rate_weight_j_per_nm2: 1.0e-4}
rounds: 4
steps_per_round: 16000
beta: [1.0, 0.5, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001}
seed: 0
