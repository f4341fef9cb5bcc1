teacher_settings:
  torque_rate_weight_j_per_nm2: 0.0001
rounds: 4
steps_per_round: 16000
beta:
- 1.0
- 0.5
- 0.0
- 0.0
random_hold:
- 0.0
- 0.0
- 0.0
- 0.0
fit:
  epochs: 20
  batch_size: 1024
  learning_rate: 0.001
  temporal_smoothness: 0.0
seed: 4
student_overrides: []
student: ../ppo_vts_v1.yaml
teacher: mpc_h0.25
