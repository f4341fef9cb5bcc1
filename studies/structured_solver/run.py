"""Reproduces the measurements in README.md (run from this folder; one core: OPENBLAS_NUM_THREADS=1).

    python run.py ipopt 2.0 0.174     IPOPT, smooth stage (uniform bearing), the project's PeriodNLP
    python run.py sqp 2.0 0.174       SQP with stage_qp subproblems (sqp.py)
    python run.py ipm 2.0 0.174       the nonlinear interior point (vts_rl/optimal/stage_ipm.py)
    python run.py qp-timing           stage_qp on the first SQP linearization of the 10 s episode

Problem: 2 Hz sine, 10 deg, episode start of seed 0 (nominal), oracle rollout as the start, RMS bound
[deg] and horizon [s] as given.
"""
import sys
import time

import numpy as np
import sqp
from problem import setup

from vts_rl.optimal import stage_ipm, stage_qp
from vts_rl.optimal.transcription import period_nlp

REF = {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}


def main(argv):
    what = argv[0]
    if what == "qp-timing":
        prob, z0, _, _ = setup(REF, 10.0, 0.174)
        timings = []
        orig = stage_qp.solve

        def timed(qp, **kw):
            t0 = time.perf_counter()
            res = orig(qp, **kw)
            timings.append((time.perf_counter() - t0, res.iterations))
            return res

        stage_qp.solve = timed
        sqp.solve(prob, z0, max_iter=3)
        for seconds, its in timings:
            print(f"N=1000 QP: {seconds:.3f} s, {its} iterations, {1000 * seconds / its:.1f} ms per iteration")
        return
    duration_s, rms_deg = float(argv[1]), float(argv[2])
    prob, z0, _, _ = setup(REF, duration_s, rms_deg)
    t0 = time.perf_counter()
    if what == "ipopt":
        lo, hi = prob.lo, prob.hi
        nlp = period_nlp(prob.n, prob.n_sub, prob.dt_sub_s, True)
        bounds = nlp.bounds(q_d=prob.q_d, tau_max=hi[0, 6], x_range=(lo[0, 4], hi[0, 4]), dx_max=hi[0, 7],
                            tracking="rms", tolerance_rad=prob.rms_bound_rad, s0=z0[0, :4], x0=z0[0, 4],
                            max_link_angle=hi[0, 0], max_velocity=hi[0, 1])
        w = nlp.pack(z0[:, :4], z0[:, 4], z0[:-1, 6], z0[:-1, 7], prob.model, uniform=True)
        t0 = time.perf_counter()
        _, f, st = nlp.solve(w, prob.model, prob.q_d, bounds, uniform=True, rms_bound_rad=prob.rms_bound_rad)
        print(f"ipopt {st['return_status']} {f:.6f} J, {st['iter_count']} iterations, "
              f"{time.perf_counter() - t0:.1f} s")
    elif what == "sqp":
        r = sqp.solve(prob, z0, max_iter=100)
        print(f"sqp {r.status} {r.energy_j:.6f} J, {r.iterations} iterations ({r.qp_iterations} QP), "
              f"{r.time_s:.1f} s, defect {r.defect:.1e}")
    elif what == "ipm":
        r = stage_ipm.solve(prob, z0, max_iter=300)
        print(f"ipm {r.status} {r.energy_j:.6f} J, {r.iterations} iterations, {r.time_s:.1f} s, "
              f"defect {r.defect:.1e}, delta median {np.median([h['delta'] for h in r.history]):.1e}")


if __name__ == "__main__":
    main(sys.argv[1:])
