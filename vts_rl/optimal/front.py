"""The optimum as a front: least energy E*(b) at RMS-error bounds b, and a method's distance to it.

A front is solved per episode on a fixed grid of bounds (`FRONT_GRID_DEG`), chained outward from the
episode's own bound (`optimal.batch`: each looser bound started from its tighter neighbour's solution,
feasible for it; each tighter one from its looser neighbour's, and from the rollouts where that does not
converge), and the least energy found at a bound is the least over that bound and every tighter one
(`Front.from_points`): a trajectory that meets RMS <= b' meets every b >= b'. What counts as found: a
solution replayed in the env within its bound (an upper bound on E*(b) whether or not the solver
converged); convergence is reported beside each point.

A method's distance is taken at its own RMS error r: E*(r) by linear interpolation of log E over
log b between the neighbouring grid points (monotone, since the front is), then
`x_optimal` = E / E*(r) and the normalized score (E_stiff - E) / (E_stiff - E*(r)) (stiff = 0,
optimum = 1). A method that tracks better than the tightest solved bound is never compared with a
looser optimum: its position is "tighter than the front" and it gets no distance. Beyond the
loosest bound E*(r) <= E*(b_max), so E*(b_max) is used and the position says "looser than the
front" (the distance is then an underestimate of how far the method is).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..typing_aliases import ArrayLike

# log-spaced over the errors the benchmark's methods reach (0.02-5 deg: the MPC baselines track at
# 0.03-0.06 deg, the laws at 0.1-0.4). Not 0.01 deg: below what an episode's start allows (the link starts
# 0.23 deg off the reference at seed 0, 0.44 deg at seed 1; in every solution the first 10 periods alone
# give RMS >= 0.016 / 0.023 deg, and all 58 solves at 0.01 deg stopped at 0.0136 deg or more). The
# tightest feasible bound itself is not computed (the grid's first point is the tightest solved).
FRONT_GRID_DEG = (0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0)
ENERGY_FLOOR_J = 1e-9  # log interpolation needs E > 0; a front at 0 J is at the floor
INSIDE, TIGHTER, LOOSER = "on the front", "tighter than the front", "looser than the front"
# An optimum solved at a method's own error meets it to IPOPT's feasibility tolerance (5e-5 of the bound,
# tests/test_benchmark.py), so a solve within this fraction of the method's RMS error counts as at it.
RMS_MATCH_REL = 1e-4


@dataclass(frozen=True)
class Front:
    """One episode's front: bounds [deg] increasing, least energy found at each bound or tighter [J]
    (non-increasing), whether that point's solver converged, and the RMS error [deg] it reached."""

    bounds_deg: np.ndarray
    energies_j: np.ndarray
    converged: np.ndarray
    rms_deg: np.ndarray

    @classmethod
    def from_points(cls, bounds_deg: ArrayLike, energies_j: ArrayLike, converged: ArrayLike,
                    rms_deg: ArrayLike) -> Front:
        """The front of solved points (any order), made monotone: the energy at each bound is the least
        found at that bound or any tighter one (its point then carries that solution's convergence)."""
        order = np.argsort(np.asarray(bounds_deg, dtype=float))
        b = np.asarray(bounds_deg, dtype=float)[order]
        e = np.asarray(energies_j, dtype=float)[order]
        c = np.asarray(converged, dtype=bool)[order]
        r = np.asarray(rms_deg, dtype=float)[order]
        best = np.array([int(np.argmin(e[:i + 1])) for i in range(len(e))], dtype=int)
        return cls(bounds_deg=b, energies_j=e[best], converged=c[best], rms_deg=r[best])

    def least_energy_at(self, rms_deg: float) -> tuple[float, str]:
        """(E*(rms_deg) [J], position): the interpolated least energy at that error, NaN when it tracks
        better than the tightest bound."""
        b, e = self.bounds_deg, np.maximum(self.energies_j, ENERGY_FLOOR_J)
        if not math.isfinite(rms_deg) or rms_deg < b[0]:
            return math.nan, TIGHTER
        if rms_deg >= b[-1]:
            return float(e[-1]), (INSIDE if rms_deg == b[-1] else LOOSER)
        log_e = np.interp(math.log(rms_deg), np.log(b), np.log(e))
        return float(math.exp(log_e)), INSIDE


def least_energy_through(points: list[tuple[float, float]], rms_deg: float) -> tuple[float, str]:
    """(E*(rms_deg) [J], position) on the monotone front through solved (RMS error [deg], energy [J])
    points, each placed at the error it reached: `Front.least_energy_at` (NaN and "tighter than the
    front" where rms_deg is below every point)."""
    errors, energies = zip(*points)
    return Front.from_points(errors, energies, np.ones(len(points), bool), errors).least_energy_at(rms_deg)


def distance(front: Front, energy_j: float, rms_deg: float, stiff_energy_j: float) -> dict:
    """A method's distance to the front at its own error: x_optimal (E / E*), the normalized score
    ((E_stiff - E) / (E_stiff - E*); NaN where the stiff law spends no more than the optimum) and the
    position; both NaN where the method tracks better than the tightest bound."""
    optimum, position = front.least_energy_at(rms_deg)
    if math.isnan(optimum):
        return {"optimal_energy_j": math.nan, "x_optimal": math.nan, "score": math.nan, "position": position}
    span = stiff_energy_j - optimum
    return {"optimal_energy_j": optimum, "x_optimal": energy_j / optimum,
            "score": (stiff_energy_j - energy_j) / span if span > 0 else math.nan, "position": position}
