rounds: 5
steps_per_round: 40000
beta:
- 1.0
- 0.5
- 0.25
- 0.0
- 0.0
fit:
  epochs: 10
  batch_size: 1024
  learning_rate: 0.001
  temporal_smoothness: 1.0
seed: 0
student_overrides: []
student: student.yaml
teacher: oracle
