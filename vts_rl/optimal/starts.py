"""The starts of an optimal-control solve, by name: which trajectory the interior point begins from
(a baseline rollout of STARTS, or "solution:KEY", a solved problem's trajectory), and at which barrier
("NAME@mu=X"); and IF_NOT_CONVERGED, the marker that makes the starts after it a fallback. A start's
name is part of its problem's cache key (`cache.problem_key`)."""

from __future__ import annotations

import math
from typing import Sequence

from ..errors import UserError, is_number

MID_RANGE = "mid_range"
STARTS = ("antiresonance", "oracle", MID_RANGE)  # rollouts the NLP is started from
SOLUTION_START = "solution:"  # a start "solution:KEY": the trajectory of a solved problem with the same start
# in a list of starts: the ones after it are tried only if none before it converged (a fallback)
IF_NOT_CONVERGED = "if_not_converged"
BARRIER_SUFFIX = "@mu="  # "START@mu=X": START with stage_ipm's barrier begun at X (`with_barrier`)


def solution_start(key: str) -> str:
    """The start that begins from the solution of problem `key` (`cache.problem_key`), e.g. the same
    episode at a tighter RMS bound: its trajectory is feasible for every looser one."""
    return SOLUTION_START + key


def solution_key(start: str) -> str | None:
    """The problem key a "solution:KEY" start begins from (barrier suffix or not); None for a rollout."""
    start = split_barrier(start)[0]
    return start[len(SOLUTION_START):] if start.startswith(SOLUTION_START) else None


def with_barrier(start: str, mu_init: float) -> str:
    """The start `start` with stage_ipm's barrier begun at `mu_init` (scaled units) instead of
    `stage_ipm.MU_INIT`, e.g. "oracle@mu=100": a start of its own (its name is in the problem's key).

    Why: the problem is not convex, and the barrier's first value decides which local optimum the
    interior point ends in. A large one starts near the centre of the bounds and forgets more of the
    rollout: on the mismatch 2.5 Hz sine (RMS <= 0.988 deg, the oracle's rollout) mu 0.1 ends at
    0.758 J, 10 at 0.264 J and 100 at 0.150 J (IPOPT, adaptive barrier: 0.586 J; docs/optimal.md)."""
    if not (is_number(mu_init) and math.isfinite(mu_init) and mu_init > 0):
        raise UserError(f"optimal: a start's barrier mu must be a positive number, got {mu_init!r}")
    return f"{split_barrier(start)[0]}{BARRIER_SUFFIX}{mu_init:g}"


def with_barriers(starts: Sequence[str], mus: Sequence[float]) -> list[str]:
    """`starts` with each start followed by itself at each barrier of `mus` (`with_barrier`; the
    IF_NOT_CONVERGED marker kept in place): a suite's `optimal.barrier_mu`."""
    out: list[str] = []
    for start in starts:
        out.append(start)
        if start != IF_NOT_CONVERGED:
            out += [with_barrier(start, mu) for mu in mus]
    return out


def split_barrier(start: str) -> tuple[str, float | None]:
    """(the start without its barrier suffix, that suffix's mu or None): `with_barrier` undone."""
    base, sep, value = start.partition(BARRIER_SUFFIX)
    if not sep:
        return start, None
    try:
        mu = float(value)
    except ValueError:
        mu = math.nan
    if not (math.isfinite(mu) and mu > 0):
        raise UserError(f"optimal: start {start!r}: the barrier mu after {BARRIER_SUFFIX!r} must be a positive "
                        "number")
    return base, mu


def start_solution_keys(starts: Sequence[str]) -> list[str]:
    """The problem keys whose solutions the `starts` begin from."""
    return [key for key in map(solution_key, starts) if key is not None]
