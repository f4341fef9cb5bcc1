"""Agents that learn from the model-based side: behaviour cloning and DAgger from a baseline teacher
(`dagger.distill`), configured by `config.load_distill_config`."""

from .config import load_distill_config
from .dagger import distill

__all__ = ["distill", "load_distill_config"]
