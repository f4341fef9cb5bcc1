"""Receding-horizon nonlinear MPC with reference preview (`MPCController`, `MPCSettings`)."""

from .controller import MPCController, MPCPolicy
from .ocp import MPCSettings

__all__ = ["MPCController", "MPCPolicy", "MPCSettings"]
