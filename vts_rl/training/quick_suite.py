"""The quick-suite quality check during training: the live model against the antiresonance law.

Training runs, time-to-target benchmarks and hyperparameter searches ask one question of a model
while it trains: on the quick suite (`configs/benchmark_nominal.yaml`: nominal scenario, seed 0,
ten references), does it spend less energy than the feedback-linearization + antiresonance law at
no worse tracking? The episodes run through the benchmark's own batches (`evaluation_batch.run_batch`,
`benchmark.metrics.episode_metrics`), with the model's current observation normalization, so a
model saved at a check scores the same numbers in `vts-rl benchmark --suite ...`.

Score (lower is better, used as the search objective):
    energy_ratio * max(1, rms_ratio) ** 2
with energy_ratio = mean total energy / the law's and rms_ratio = mean RMS error / the law's
(means over the suite's episodes). The target is met when energy_ratio < 1 and rms_ratio <= 1.
"""

from __future__ import annotations

import copy
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from ..typing_aliases import PathLike

if TYPE_CHECKING:
    from ..agents import AgentPolicy
    from ..evaluation import Policy
    from ..suite_spec import Suite


QUICK_SUITE = Path(__file__).resolve().parents[2] / "configs" / "benchmark_nominal.yaml"
LAW = "antiresonance"


@dataclass(frozen=True)
class SuiteMeans:
    """Means over a suite's episodes: total energy [J], RMS tracking error [deg], early ends."""

    energy_j: float
    rms_deg: float
    terminated: int
    episodes: int


@dataclass(frozen=True)
class QuickCheck:
    """One check of a model during training."""

    timesteps: int
    train_wall_s: float   # wall time of training so far, the checks themselves left out
    check_s: float        # wall time of this check
    energy_j: float
    rms_deg: float
    law_energy_j: float
    law_rms_deg: float

    @property
    def energy_ratio(self) -> float:
        return self.energy_j / self.law_energy_j

    @property
    def rms_ratio(self) -> float:
        return self.rms_deg / self.law_rms_deg

    @property
    def met(self) -> bool:
        """Less energy than the law at no worse RMS error."""
        return self.energy_ratio < 1.0 and self.rms_ratio <= 1.0

    @property
    def score(self) -> float:
        return self.energy_ratio * max(1.0, self.rms_ratio) ** 2

    def as_dict(self) -> dict:
        return {**asdict(self), "energy_ratio": self.energy_ratio, "rms_ratio": self.rms_ratio, "met": self.met,
                "score": self.score}


def load_quick_suite(path: PathLike = QUICK_SUITE) -> Suite:
    from ..benchmark.suite import load_suite

    return load_suite(path)


def suite_means(policy_for: Callable[[Any], Policy], env_id: str, suite: Suite) -> SuiteMeans:
    """Run `policy_for(batch_env)` on every scenario x reference x seed of the suite in `env_id`, one
    batch per scenario, as the benchmark runs them (`evaluation_batch.run_batch`)."""
    from ..benchmark.metrics import batch_metrics

    energy, rms, ended = [], [], 0
    for scenario in suite.scenarios:
        for _, _, _, m in batch_metrics(env_id, suite.references, suite.seeds, policy_for, suite.episode_steps,
                                        {"scenario": scenario}):
            energy.append(m["total_energy_j"])
            rms.append(m["rms_error_deg"])
            ended += m["terminated"]
    return SuiteMeans(float(np.mean(energy)), float(np.mean(rms)), ended, len(energy))


def law_means(suite: Suite) -> SuiteMeans:
    """The antiresonance law's means on the suite."""
    from ..baselines import FeedbackLinearizationPolicy

    return suite_means(lambda env: FeedbackLinearizationPolicy(env, stiffness=LAW), "vts_rl/VTS-v0", suite)


def live_policy(model: Any, env: Any) -> AgentPolicy:
    """The training model as an `agents.AgentPolicy`, with a copy of the VecNormalize statistics of
    the training env `env` (if any)."""
    from stable_baselines3.common.vec_env import VecNormalize

    from ..agents import AgentPolicy
    from ..unwrap import find_layer

    norm = find_layer(env, lambda e: isinstance(e, VecNormalize))
    if norm is None or not norm.norm_obs:
        return AgentPolicy("live", model)
    return AgentPolicy("live", model, copy.deepcopy(norm.obs_rms), float(norm.clip_obs), epsilon=float(norm.epsilon))


def quick_suite_callback(env_id: str, check_freq: int, suite: Suite | None = None,
                         stop_on_target: bool = False,
                         on_check: Callable[[QuickCheck], bool | None] | None = None) -> Any:
    """An SB3 callback that checks the model every `check_freq` timesteps (at rollout ends).

    :param env_id: the env the model acts in (the suite's episodes run there)
    :param check_freq: timesteps between checks
    :param suite: the suite (default: the quick suite)
    :param stop_on_target: stop training at the first check that meets the target
    :param on_check: called with each QuickCheck; returning False stops training (a pruned trial)
    """
    from stable_baselines3.common.callbacks import BaseCallback

    the_suite: Suite = suite or load_quick_suite()

    class QuickSuiteCallback(BaseCallback):
        def __init__(self):
            super().__init__()
            self.checks: list[QuickCheck] = []
            self.law = None
            self._next = check_freq
            self._start = None
            self._checking_s = 0.0
            self._stop = False

        def _on_training_start(self) -> None:
            t0 = time.perf_counter()
            self.law = law_means(the_suite)  # not part of the training time
            self._checking_s += time.perf_counter() - t0
            self._start = time.perf_counter() - self._checking_s

        def _on_step(self) -> bool:
            return not self._stop

        def _on_rollout_end(self) -> None:
            if self.num_timesteps < self._next:
                return
            while self._next <= self.num_timesteps:
                self._next += check_freq
            t0 = time.perf_counter()
            train_wall = t0 - self._start - self._checking_s
            means = suite_means(lambda env: live_policy(self.model, self.training_env).batch_policy(), env_id,
                                the_suite)
            check_s = time.perf_counter() - t0
            self._checking_s += check_s
            check = QuickCheck(int(self.num_timesteps), train_wall, check_s, means.energy_j, means.rms_deg,
                               self.law.energy_j, self.law.rms_deg)
            self.checks.append(check)
            self.logger.record("quick/energy_ratio", check.energy_ratio)
            self.logger.record("quick/rms_ratio", check.rms_ratio)
            self.logger.record("quick/score", check.score)
            if on_check is not None and on_check(check) is False:
                self._stop = True
            if stop_on_target and check.met:
                self._stop = True

    return QuickSuiteCallback()
