# Behaviour cloning + DAgger (vts-rl distill) of the real-time MPC baseline (mpc_h0.25: 0.25 s preview,
# 5 ms per step) into the full-task student of configs/ppo_vts_broad.yaml. Every label is an MPC solve from
# the visited state (about 5 ms each on one core: 4 x 16,000 labels, about 6 minutes of solves).
#   vts-rl distill configs/distill/mpc_vts_broad.yaml --out runs/bc_vts
student: ../ppo_vts_broad.yaml
teacher: mpc_h0.25
rounds: 4
steps_per_round: 16000
beta: [1.0, 0.5, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001}
seed: 0
