import sys, time
from vts_rl import optimal
from vts_rl.optimal import cache
from vts_rl.optimal.starts import solution_start
for prefix in sys.argv[1:]:
    paths = sorted(cache.SHIPPED.glob(f"*/{prefix}*.npz")); key = paths[0].stem; old = cache.load(paths[0])
    prob = cache.solve_arguments(old)
    prob["starts"] = [solution_start(key)]
    t0 = time.time()
    new = optimal.solve(**prob, start_solutions={key: old}, method="stage_ipm")
    print(prefix, f"shipped {old.total_energy_j:.6g} ({old.solver_status}, rms {old.rms_error_deg:.4f}) -> from it: {new.total_energy_j:.6g} ({new.solver_status}, rms {new.rms_error_deg:.4f}) {time.time()-t0:.0f}s its {[a['iterations'] for a in new.attempts]}", flush=True)
