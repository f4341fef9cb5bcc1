"""Time the full Fig. 3 grid (basic and extended model) of the power analysis.

Run: python benchmarks/bench_analysis.py
Reports the best of several repeats; the reference is the same grid for the
ideal stiff actuator alone, measured in the same run.
"""

from __future__ import annotations

import time

import numpy as np

from vts_rl import analysis
from vts_rl.figures import FIG3_FREQ_HZ, FIG3_STIFFNESS


def best_of(fn, repeats=7):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    f, k = np.meshgrid(FIG3_FREQ_HZ, FIG3_STIFFNESS, indexing="ij")
    both = best_of(lambda: [analysis.motion_power(f, k, m) for m in ("basic", "extended")])
    stiff = best_of(lambda: analysis.motion_power(f, k, "stiff"))
    print(f"Fig. 3 grid: {f.size} (f, k) points x 256 phase samples, basic + extended model")
    print(f"  both models: {both * 1e3:.1f} ms   (stiff actuator alone: {stiff * 1e3:.1f} ms, "
          f"ratio {both / stiff:.1f})")


if __name__ == "__main__":
    main()
