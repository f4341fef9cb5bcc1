"""The pieces of one `stage_ipm` iteration against the implementations they replaced, in the same run.

Run: python benchmarks/bench_stage_kernels.py [--busy] [--reps 30] [--json benchmarks/results/bench_stage_kernels.json]

On a 10 s episode's shapes (1000 periods, 8 stage variables, 60 energy terms, 10 substeps), one thread:
- the compiled stage derivatives with common subexpressions merged (`stage_problem.stage_functions`,
  ca.cse) against the same expressions as AD writes them (`stage_expressions`), both built by
  `stage_compiled` with its flags; outputs compared to the bit;
- the Riccati factorization and solve (`stage_kernels.factor` / `solve`) against their previous form
  (numba with `@` and LAPACK's eigvalsh / inv per stage, kept below as the reference);
- the per-stage products (`gram`, `times`, `transposed_times`) against `np.einsum`.
Each figure is the median of --reps calls; the ratio reference / new is taken within the run. With --busy
every figure is taken twice: quiet and beside one CPU-bound process this script starts (users solve beside
training or a second solve).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import casadi as ca
import numba
import numpy as np

from vts_rl.optimal import stage_compiled, stage_kernels
from vts_rl.optimal.model import N_MODEL
from vts_rl.optimal.stage_problem import NX, NZ, stage_expressions, stage_functions

N, N_SUB, NT, NU = 1000, 10, 60, NZ - NX


@numba.njit(cache=True)
def reference_factor(Ht, A, B, nx, fixed0):
    """`stage_qp._factor` before `stage_kernels` (numba with `@`, eigvalsh and inv per stage)."""
    n = A.shape[0]
    nu = B.shape[2]
    P = np.zeros((n + 1, nx, nx))
    K = np.zeros((n, nu, nx))
    Rinv = np.zeros((n, nu, nu))
    Rm = np.zeros((n, nu, nu))
    P[n] = Ht[n, :nx, :nx]
    for k in range(n - 1, -1, -1):
        Pk = P[k + 1]
        PA = Pk @ A[k]
        PB = Pk @ B[k]
        Q = Ht[k, :nx, :nx] + A[k].T @ PA
        S = Ht[k, nx:, :nx] + B[k].T @ PA
        R = Ht[k, nx:, nx:] + B[k].T @ PB
        if np.linalg.eigvalsh(0.5 * (R + R.T))[0] <= 0.0:
            return P, K, Rinv, Rm, False
        Ri = np.linalg.inv(R)
        Rinv[k] = Ri
        Rm[k] = R
        K[k] = -Ri @ S
        Pn = Q + S.T @ K[k]
        P[k] = 0.5 * (Pn + Pn.T)
    return P, K, Rinv, Rm, True


@numba.njit(cache=True)
def reference_solve(P, K, Rinv, Rm, A, B, beta, g, nx):
    """`stage_qp._solve`'s recursions before `stage_kernels` (fixed start: d_0's states 0)."""
    n = A.shape[0]
    nz = g.shape[1]
    p = np.zeros((n + 1, nx))
    kap = np.zeros((n, nz - nx))
    p[n] = g[n, :nx]
    for k in range(n - 1, -1, -1):
        Pb = P[k + 1] @ beta[k] + p[k + 1]
        r = g[k, nx:] + B[k].T @ Pb
        q = g[k, :nx] + A[k].T @ Pb
        kap[k] = -Rinv[k] @ r
        p[k] = q - K[k].T @ (Rm[k] @ kap[k])
    d = np.zeros((n + 1, nz))
    lam = np.zeros((n + 1, nx))
    for k in range(n):
        x = d[k, :nx].copy()
        u = K[k] @ x + kap[k]
        d[k, nx:] = u
        d[k + 1, :nx] = A[k] @ x + B[k] @ u + beta[k]
        lam[k + 1] = P[k + 1] @ d[k + 1, :nx] + p[k + 1]
    return d, lam


def median_ms(call, reps: int) -> float:
    call()
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        call()
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times))


def compiled(function: ca.Function, name: str):
    return stage_compiled.compile_mapped({name: (function, (2, 3, 4))}, N, name)[name]


def stage_data(rng: np.random.Generator) -> dict:
    A = np.eye(NX)[None] + 0.01 * rng.standard_normal((N, NX, NX))
    B = 0.1 * rng.standard_normal((N, NX, NU))
    M = rng.standard_normal((N + 1, NZ, NZ))
    return {"A": A, "B": B, "Ht": M @ M.transpose(0, 2, 1) + np.eye(NZ), "G": rng.standard_normal((N, NT, NZ)),
            "W": rng.standard_normal((N, NT, NZ)), "v": rng.standard_normal((N, NT)),
            "u": rng.standard_normal((N, NZ)), "g": rng.standard_normal((N + 1, NZ)),
            "beta": rng.standard_normal((N, NX))}


def measure(reps: int) -> dict:
    rng = np.random.default_rng(0)
    model = np.abs(rng.standard_normal(N_MODEL))
    ins = [0.1 * rng.standard_normal((N, NZ)), np.ascontiguousarray(np.broadcast_to(model, (N, N_MODEL))),
           rng.choice([-1.0, 0.0, 1.0], size=(N, N_SUB)), np.zeros(N), 0.1 * rng.standard_normal(N), np.full(N, 0.01),
           rng.standard_normal((N, NX)), rng.uniform(-1, 1, (N, NT))]

    def outputs() -> list[np.ndarray]:
        shapes = [(N, NX), (N, NT), (N, NX, NZ), (N, NT, NZ), (N, NZ, NZ)]
        return [np.empty(shape) for shape in shapes]

    inputs, _, plain_outputs = stage_expressions(N_SUB, 0.001)
    plain = compiled(ca.Function("plain", inputs, plain_outputs), "bench_plain_derivatives")
    merged = compiled(stage_functions(N_SUB, 0.001)[1], "bench_merged_derivatives")
    out_plain, out_merged = outputs(), outputs()
    rows = {"derivatives": (median_ms(lambda: plain(ins, out_plain), reps),
                            median_ms(lambda: merged(ins, out_merged), reps))}
    same_bits = all(np.array_equal(a, b) for a, b in zip(out_plain, out_merged))
    d = stage_data(rng)
    fixed0 = np.ones(NX, dtype=bool)
    new_f = stage_kernels.factor(d["Ht"], d["A"], d["B"], NX, fixed0)
    ref_f = reference_factor(d["Ht"], d["A"], d["B"], NX, fixed0)
    rows["factor"] = (median_ms(lambda: reference_factor(d["Ht"], d["A"], d["B"], NX, fixed0), reps),
                      median_ms(lambda: stage_kernels.factor(d["Ht"], d["A"], d["B"], NX, fixed0), reps))
    new_s = stage_kernels.solve(*new_f[:5], d["A"], d["B"], d["beta"], d["g"], NX, fixed0)
    ref_s = reference_solve(*ref_f[:4], d["A"], d["B"], d["beta"], d["g"], NX)
    rows["solve"] = (median_ms(lambda: reference_solve(*ref_f[:4], d["A"], d["B"], d["beta"], d["g"], NX), reps),
                     median_ms(lambda: stage_kernels.solve(*new_f[:5], d["A"], d["B"], d["beta"], d["g"], NX, fixed0),
                               reps))
    products = {"gram": (lambda: np.einsum("kti,ktj->kij", d["W"], d["G"]), lambda: stage_kernels.gram(d["W"], d["G"])),
                "times": (lambda: np.einsum("kti,ki->kt", d["G"], d["u"]), lambda: stage_kernels.times(d["G"], d["u"])),
                "transposed_times": (lambda: np.einsum("kti,kt->ki", d["G"], d["v"]),
                                     lambda: stage_kernels.transposed_times(d["G"], d["v"]))}
    agree = {"factor": float(max(np.abs(a - b).max() for a, b in zip(new_f[:4], ref_f[:4]))),
             "solve": float(max(np.abs(a - b).max() for a, b in zip(new_s, ref_s)))}
    for name, (ref, new) in products.items():
        rows[name] = (median_ms(ref, reps), median_ms(new, reps))
        agree[name] = float(np.abs(ref() - new()).max())
    return {"rows": {name: {"reference_ms": r, "new_ms": n, "ratio": r / n} for name, (r, n) in rows.items()},
            "derivatives_same_bits": same_bits, "max_abs_difference": agree}


@contextmanager
def competitor(busy: bool):
    other = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if busy else None
    try:
        yield
    finally:
        if other is not None:
            other.kill()
            other.wait()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--busy", action="store_true", help="also measure beside one CPU-bound process")
    parser.add_argument("--reps", type=int, default=30)
    parser.add_argument("--json", default=str(Path(__file__).with_name("bench_stage_kernels.json")))
    args = parser.parse_args()
    result: dict = {"machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine(),
                                "numba_threads": numba.get_num_threads()}, "loads": {}}
    for load in (["quiet", "busy"] if args.busy else ["quiet"]):
        with competitor(load == "busy"):
            result["loads"][load] = measure(args.reps)
        for name, row in result["loads"][load]["rows"].items():
            print(f"{load:5s} {name:17s} reference {row['reference_ms']:8.3f} ms  new {row['new_ms']:8.3f} ms  "
                  f"x{row['ratio']:.2f}")
    Path(args.json).write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
