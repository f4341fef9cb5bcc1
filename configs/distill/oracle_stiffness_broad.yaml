# Behaviour cloning + DAgger (vts-rl distill) of the oracle (feedback linearization + the best constant
# stiffness for the episode's reference) into the stiffness-task student of configs/ppo_stiffness_broad.yaml.
# Round 0 clones the oracle's own rollouts; rounds 1-2 mix in the student's actions (beta: the share of steps
# the teacher acts), rounds 3-4 run the student alone, the teacher labelling every visited state.
#   vts-rl distill configs/distill/oracle_stiffness_broad.yaml --out runs/bc_stiffness
student: ../ppo_stiffness_broad.yaml
teacher: oracle
rounds: 5
steps_per_round: 40000
beta: [1.0, 0.5, 0.25, 0.0, 0.0]
fit: {epochs: 10, batch_size: 1024, learning_rate: 0.001}
seed: 0
