# configs/distill/bc_vts.yaml (the shipped full-task imitation agent) with a wider student, [256, 256] tanh
# (the same PPO config otherwise): whether the student-teacher gap in the torque is the network's size.
#   vts-rl distill studies/distillation/configs/mpc_h025_rate_full_256.yaml --out runs/bc_vts_256
student: ../../../configs/ppo_vts_v1.yaml
student_overrides: ["model_kwargs.policy_kwargs.net_arch=[256, 256]"]
teacher: mpc_h0.25
teacher_settings: {torque_rate_weight_j_per_nm2: 1.0e-4}
rounds: 4
steps_per_round: 16000
beta: [1.0, 0.5, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001}
seed: 0
