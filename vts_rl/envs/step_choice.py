"""The batch's step on the calling thread or on numba's threads, whichever measures faster now.

Why: the parallel step (numba's OpenMP layer, 2 threads here) is the fastest when the cores are
free, and slower than one thread when another CPU-bound process shares them (users train, tune,
solve and benchmark side by side): a thread that loses its core for a scheduler slice holds up the
step's barrier while the other spins. Measured on the 2-core machine, N = 1024, random actions,
beside one busy loop: 2 threads 0.82M env-steps/s, 1 thread 0.96M; passive waiting 0.94M but 17 %
slower idle; the workqueue layer 0.88M and also slower idle; under load a parallel step takes
0.5 ms or 7.7 ms (a thread lost its slice), so only a mean over many steps says what it costs.
Both steps run the same `step_range` per copy, so the choice never changes a result (tests/test_env.py
checks serial == parallel bit for bit); it only changes the time.

How: every step is timed. Every so many steps the other step runs EXPLORE_STEPS times; it is
chosen if its mean step time beats the chosen one's mean since the last look by MARGIN (a short
look is optimistic for the parallel step on a busy machine: the scheduler evens out the shares
only over longer spans). A look that keeps the choice doubles the span to the next one (from
EXPLORE_EVERY up to MAX_EXPLORE_EVERY steps: looking costs time when the other step is slower); a
switch starts again from EXPLORE_EVERY.
"""

from __future__ import annotations

import time
from typing import Callable

EXPLORE_EVERY = 512        # steps between looks at the other step, at first and after a switch
MAX_EXPLORE_EVERY = 8192   # ... and at most, after looks that kept the choice
EXPLORE_STEPS = 16         # steps of a look
MARGIN = 0.1          # the other step must be this much faster to be chosen


class StepChoice:
    """Call `serial` or `parallel` (two interchangeable zero-argument steps), the faster by measurement.

    :param serial: the step on the calling thread
    :param parallel: the step on numba's threads (chosen first)
    """

    def __init__(self, serial: Callable[[], None], parallel: Callable[[], None]) -> None:
        self.steps = (serial, parallel)
        self.chosen = 1
        self.span = EXPLORE_EVERY  # steps from one look to the next
        self._count = EXPLORE_STEPS  # no look before the chosen step has a time of its own
        self._sums = [0.0, 0.0]   # seconds spent in each step since the last decision
        self._calls = [0, 0]

    def __call__(self) -> None:
        phase = self._count
        self._count += 1
        which = 1 - self.chosen if phase < EXPLORE_STEPS else self.chosen
        t0 = time.perf_counter()
        self.steps[which]()
        self._sums[which] += time.perf_counter() - t0
        self._calls[which] += 1
        if phase == EXPLORE_STEPS - 1 and self._calls[self.chosen]:
            other = 1 - self.chosen
            mine = self._sums[self.chosen] / self._calls[self.chosen]
            theirs = self._sums[other] / self._calls[other]
            if theirs < (1.0 - MARGIN) * mine:
                self.chosen = other
                self.span = EXPLORE_EVERY
            else:
                self.span = min(2 * self.span, MAX_EXPLORE_EVERY)
            self._sums, self._calls = [0.0, 0.0], [0, 0]
        if self._count >= self.span:
            self._count = 0  # the next look

    @property
    def mean_step_s(self) -> list[float]:
        """Mean seconds per step of (serial, parallel) since the last decision (nan if not run)."""
        return [s / c if c else float("nan") for s, c in zip(self._sums, self._calls)]
