# configs/distill/mpc_vts_broad.yaml's full-task pilot (the same student, preview, rounds and fit: the
# README's "MPC teacher, full task") with one change: the teacher mpc_h0.25_w1e4_r1e-4, the gate-aware MPC
# with a torque-rate cost, whose torque a [128, 128] network fits to 8 % of its variance on its own rollouts
# (mpc_h0.25_w1e4's: 26 %; mpc_label_fit.py) at 12 / 12 validation passes and 0.51x the oracle's energy.
#   vts-rl distill studies/distillation/configs/mpc_rate_full.yaml --out runs/bc_full_mpc_rate
student: ../../../configs/ppo_vts_broad.yaml
teacher: mpc_h0.25_w1e4_r1e-4
rounds: 4
steps_per_round: 16000
beta: [1.0, 0.5, 0.0, 0.0]
fit: {epochs: 20, batch_size: 1024, learning_rate: 0.001}
seed: 0
student_overrides: [env_kwargs.preview_steps=10, env_kwargs.preview_horizon_s=0.5]
