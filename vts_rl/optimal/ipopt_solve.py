"""One start of an episode solve with IPOPT on `transcription.PeriodNLP`: the smooth stage, then the
bearing-pattern rounds (the IPOPT counterpart of `stage_solve.solve_from`; `solver` explains the stages)."""

from __future__ import annotations

from typing import Any

import numpy as np

SOLVER = "ipopt"


def solve_from(nlp: Any, model: np.ndarray, q_d: np.ndarray, bounds: Any, start: tuple, reach: float, dx_max: float,
               rms_bound: float, rounds_max: int) -> tuple[np.ndarray, float, str, int, int, np.ndarray]:
    """Solve from a rollout: first with the bearing's move spread evenly over each period (smooth),
    then with the env's exact front-loaded motion, whose pattern (how many substeps each move
    fills) is taken from the previous solution and widened where a move presses on its pattern's
    bounds. Returns (w, energy, status, iterations, rounds, pattern)."""
    from .model import front_loaded_pattern, widened_pattern

    w = nlp.pack(*start, model, uniform=True)
    w, f, stats = nlp.solve(w, model, q_d, bounds, uniform=True, rms_bound_rad=rms_bound)
    iterations = int(stats["iter_count"])
    idx = nlp.dx_indices()
    pattern = front_loaded_pattern(w[idx], reach, nlp.n_sub)
    rounds = 0
    for rounds in range(1, rounds_max + 1):
        patterned = nlp.with_pattern(bounds, pattern, reach, dx_max)
        states, xs, taus, dxs = nlp.unpack(w)
        dxs = np.clip(dxs, patterned[0][idx], patterned[1][idx])
        w = nlp.pack(states, xs, taus, dxs, model, pattern, uniform=False)
        # a cold start: IPOPT warm-started from the smooth stage's multipliers took 3x longer (measured)
        w, f, stats = nlp.solve(w, model, q_d, patterned, pattern=pattern, rms_bound_rad=rms_bound)
        iterations += int(stats["iter_count"])
        widened = widened_pattern(w[idx], patterned[0][idx], patterned[1][idx], bounds[0][idx], bounds[1][idx],
                                  reach, nlp.n_sub, 1e-9 * reach)
        if widened is None:
            break
        pattern = widened
    return w, f, str(stats["return_status"]), iterations, rounds, pattern
