"""Experiment runs behind the paper's figures (the figures module plots them; tests check them)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .envs.registry import registered_spec
from .params import VTSParams, resolve

if TYPE_CHECKING:
    from .baselines import PolynomialSchedule
    from .evaluation import Episode


FIG6_REFERENCE = {"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0}


def stiffness_transition_run(params: VTSParams | None = None,
                             control_hz: float = 100.0) -> tuple[Episode, PolynomialSchedule]:
    """Fig. 6 data: baseline through VTS-v0, 2 Hz 10 deg sine, stiffness 160 -> 60 Nm/rad by a
    fifth-order polynomial over t = 3-7 s. Returns (episode, schedule)."""
    import gymnasium as gym

    from .baselines import FeedbackLinearizationPolicy, PolynomialSchedule
    from .evaluation import run_episode

    p = resolve(params)
    schedule = PolynomialSchedule(160.0, 60.0, 3.0, 4.0)
    env = gym.make(registered_spec("vts_rl/VTS-v0"), reference=FIG6_REFERENCE, params=p, control_hz=control_hz,
                   initial_stiffness_nm_per_rad=160.0, initial_perturbation_rad=0.0,
                   max_episode_steps=int(round(10.0 * control_hz)))
    # the paper's controller: current stiffness, dk/dt terms neglected
    policy = FeedbackLinearizationPolicy(env, stiffness=schedule, include_dk_terms=False)
    return run_episode(env, policy, seed=0), schedule


def period_mean(values: np.ndarray, steps_per_period: int) -> np.ndarray:
    """Moving mean over one reference period (centred), to read power without its 2f ripple."""
    kernel = np.ones(steps_per_period) / steps_per_period
    return np.convolve(values, kernel, mode="same")
