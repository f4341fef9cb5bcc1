"""The study's problem: one episode's stage_ipm problem (smooth stage) and its start from a baseline
rollout, built by the library's own pieces (`optimal.solver`'s problem setup, `start_trajectories`,
`stage_solve.start_z`), so the study solves what `optimal.solve` solves."""

from __future__ import annotations

import math

from vts_rl.optimal import solver, stage_solve
from vts_rl.optimal.start_trajectories import baseline_start


def setup(ref, duration_s, rms_deg, seed=0, start="oracle", env_kwargs=None):
    """(stage problem, start z (N+1, NZ), substep reach [m], largest move per period [m]) of the episode
    from its seeded start at RMS <= rms_deg [deg], started from the `start` rollout."""
    tracking = {"rms_deg": rms_deg}
    ep = solver._episode_problem(ref, duration_s, 100.0, tracking, "episode", env_kwargs, seed, None, "free",
                                 "stage_ipm")
    states, xs, taus, dxs = baseline_start(start, ref, duration_s, 100.0, env_kwargs, None, "episode", seed,
                                           ep.steps, ep.ref, ep.config)
    z0 = stage_solve.start_z(states, xs, taus, dxs, ep.q_d_all[1:], math.radians(rms_deg))
    z0[0, 0:4], z0[0, 4] = ep.s0, ep.x0
    return ep.sprob, z0, ep.reach, ep.dx_max
