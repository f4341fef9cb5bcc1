"""A front point started from its neighbour's (pattern-round) solution, solved (a) as `optimal.solve` does,
the smooth stage then the pattern rounds, and (b) straight into the pattern rounds with the neighbour's
pattern: is the smooth stage only a cost for such a start? The sample: bench_optimal_shipped.py's 24.

    OPENBLAS_NUM_THREADS=1 python studies/barrier_start/rounds_only.py
"""

import json
import time

from vts_rl.optimal import cache, solver, stage_ipm, stage_solve
from vts_rl.optimal.model import front_loaded_pattern
from vts_rl.optimal.start_trajectories import solution_trajectory
from vts_rl.optimal.starts import solution_key


def rounds_only(prob, start, reach, dx_max, rounds_max):
    z0 = stage_solve.start_z(*start, prob.q_d, prob.rms_bound_rad)
    pattern = front_loaded_pattern(z0[:-1, 7], reach, prob.n_sub)
    _, energy, status, iterations, rounds, _ = stage_solve.pattern_rounds(prob, z0, pattern, reach, dx_max, rounds_max,
                                                                          stage_ipm.MU_INIT)
    return energy, status, iterations, rounds


RESULTS = "benchmarks/results/bench_optimal_shipped_sample24_acceptable.json"
rows = [r for r in json.load(open(RESULTS))["rows"]]
for r in rows:
    old = cache.lookup(r["key"])
    prob = cache.solve_arguments(old)
    starts = [s for s in prob["starts"] if solution_key(s)]
    if not starts:
        continue
    name = starts[0]
    key = solution_key(name)
    nb = cache.lookup(key)
    ep = solver._episode_problem(prob["reference"], prob["duration_s"], prob["control_hz"], prob["tracking"],
                                 prob["initial_state"], prob["env_kwargs"], prob["seed"], prob["params"],
                                 prob["stiffness"], "stage_ipm")
    start = solution_trajectory(name, key, {key: nb}, ep.steps, ep.s0, ep.x0)
    t0 = time.perf_counter()
    z, e_a, st_a, it_a, rd_a, _ = stage_solve.solve_from(ep.sprob, start, ep.reach, ep.dx_max, solver.PATTERN_ROUNDS)
    ta = time.perf_counter() - t0
    t0 = time.perf_counter()
    e_b, st_b, it_b, rd_b = rounds_only(ep.sprob, start, ep.reach, ep.dx_max, solver.PATTERN_ROUNDS)
    tb = time.perf_counter() - t0
    print(f"{r['key'][:8]} {r['scenario']:8} {r['tracking']} | now {e_a:.6g} J {st_a} {it_a} it {ta:.1f} s | "
          f"rounds only {e_b:.6g} J {st_b} {it_b} it {tb:.1f} s | {e_b / e_a - 1:+.1e}", flush=True)
