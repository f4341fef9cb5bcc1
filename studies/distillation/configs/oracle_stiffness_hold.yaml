student: configs/ppo_stiffness_broad.yaml
teacher: oracle
rounds: 3
steps_per_round: 60000
beta: [1.0, 0.5, 0.0]
random_hold: [0.5, 0.5, 0.25]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001}
seed: 0
