# mpc_h025_rate_full.yaml with the env's default preview (5 angles over 0.1 s) instead of 10 over 0.5 s, all
# else the same: does the longer preview matter to a clone of this teacher (a v1 observation's question)?
#   vts-rl distill studies/distillation/configs/mpc_h025_rate_full_p01.yaml --out runs/bc_full_mpc_h025_rate_p01
student: ../../../configs/ppo_vts_broad.yaml
teacher: mpc_h0.25
teacher_settings: {torque_rate_weight_j_per_nm2: 1.0e-4}
rounds: 4
steps_per_round: 16000
beta: [1.0, 0.5, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001}
seed: 0
