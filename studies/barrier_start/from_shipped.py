"""Whether stage_ipm and IPOPT solve the same problem where their answers differ: each shipped (IPOPT) solution
given to stage_ipm as its only start ("solution:KEY" of its own problem). Ending where it began means the
shipped point is a local optimum of stage_ipm's problem too, and the gap is which basin each solver's path
from the rollouts reaches, not a different formulation.

    OPENBLAS_NUM_THREADS=1 python studies/barrier_start/from_shipped.py 1f11700f 4726f8c0 16e1a5f9
"""

from __future__ import annotations

import argparse
import time


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("keys", nargs="+", help="shipped problem keys (or prefixes)")
    args = parser.parse_args()

    from vts_rl import optimal
    from vts_rl.optimal import cache
    from vts_rl.optimal.starts import solution_start

    for prefix in args.keys:
        paths = sorted(cache.SHIPPED.glob(f"*/{prefix}*.npz"))
        if len(paths) != 1:
            raise SystemExit(f"from_shipped.py: {prefix!r} names {len(paths)} shipped solutions, not one")
        key, old = paths[0].stem, cache.load(paths[0])
        prob = {**cache.solve_arguments(old), "starts": [solution_start(key)]}
        t0 = time.perf_counter()
        new = optimal.solve(**prob, start_solutions={key: old}, method="stage_ipm")
        print(f"{prefix}: shipped {old.total_energy_j:.6g} J ({old.solver_status}, RMS {old.rms_error_deg:.4f} deg); "
              f"stage_ipm from it {new.total_energy_j:.6g} J ({new.solver_status}, RMS {new.rms_error_deg:.4f} deg), "
              f"{new.total_energy_j / old.total_energy_j - 1:+.1e}, {sum(a['iterations'] for a in new.attempts)} "
              f"iterations, {time.perf_counter() - t0:.0f} s", flush=True)


if __name__ == "__main__":
    main()
