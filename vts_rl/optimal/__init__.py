"""Optimal control of the VTS drive: the least energy any controller could spend on an episode.

`solve(...)` optimizes torque and bearing motion over the env's own discrete plant with CasADi and a
structured interior point (`stage_ipm`; IPOPT for exact tracking); `front` places a method against
the least energy at its own tracking error; `replay(...)` and `integrate_independently(...)` check a
solution without trusting the optimizer. See `solve` for the formulation and `docs/optimal.md` for the measured numbers.
"""

from .replay import OpenLoopPolicy, integrate_independently, replay
from .solver import OptimalSolution, solve
from .starts import STARTS

__all__ = ["solve", "replay", "integrate_independently", "OptimalSolution", "OpenLoopPolicy", "STARTS"]
