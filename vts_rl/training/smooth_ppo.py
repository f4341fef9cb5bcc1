"""PPO with a temporal action-smoothness term (the temporal part of CAPS, Mysore et al. 2021).

Why it exists: in `VTSStiffness-v0` every motion of the counter bearing under
load costs setting energy and stiffness-change work, so the best schedule for
a sine is a constant stiffness. Plain PPO leaves the policy mean locked to the
motion's phase (+-15 Nm/rad at 2 Hz, 10x the analytic law's energy): once the
exploration noise is as large as that jitter the clipped surrogate hardly
sees it. The term below acts on the policy mean itself:

    L = L_PPO + sum_d w_d * mean_t |mu_d(s_{t+1}) - mu_d(s_t)|

over consecutive states of one episode in the rollout (never across a reset).
Per-dimension weights let a torque stay free while a stiffness is smoothed.
With all weights 0 this is stable-baselines3's PPO, step for step.

`critic_warmup_steps`: while no more env steps than this have been collected, each update trains the
value function only (the actor's parameters frozen). For RL fine-tuning of a cloned policy
(`init_from`): its critic is untrained, and PPO's first updates follow advantages from a random value
function. (In studies/distillation a full-task clone that passed 12 / 12 validation references passed
0 / 12 after fine-tuning with no warm-up, but also with too large an action noise and drifting observation
statistics, `runner.start_from`; the warm-up's own share was not isolated.) 0 (default): plain PPO.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
import torch as th
from stable_baselines3 import PPO

# parameter names of the policy's value function (SB3's ActorCriticPolicy): everything else is the actor's
CRITIC_PREFIXES = ("mlp_extractor.value_net", "value_net", "vf_features_extractor")


def actor_parameters(policy: Any, with_log_std: bool = True) -> list[th.nn.Parameter]:
    """The parameters of a PPO policy's action distribution (all but the value function's); without its
    log_std where only the Gaussian's mean is fitted (`distill.dagger.fit`)."""
    return [p for name, p in policy.named_parameters()
            if not name.startswith(CRITIC_PREFIXES) and (with_log_std or name != "log_std")]


def temporal_penalty(now: th.Tensor, nxt: th.Tensor, weights: th.Tensor) -> th.Tensor:
    """sum_d w_d mean |mu_d(s_{t+1}) - mu_d(s_t)|: the policy means at consecutive steps, (pairs, action dim)
    each (also the behaviour-cloning fit's term, `distill.dagger.fit`)."""
    return ((nxt - now).abs() * weights).sum(dim=1).mean()


class SmoothPPO(PPO):
    """SB3 PPO plus `temporal_smoothness` (a number, or one weight per action dimension)."""

    def __init__(self, *args: Any, temporal_smoothness: float | Sequence[float] = 0.0, critic_warmup_steps: int = 0,
                 **kwargs: Any) -> None:
        self.temporal_smoothness = temporal_smoothness
        self.critic_warmup_steps = critic_warmup_steps
        super().__init__(*args, **kwargs)
        if getattr(self, "action_space", None) is not None:
            try:
                self._weights()
            except ValueError:
                raise ValueError(f"temporal_smoothness: {temporal_smoothness!r} does not fit the action space "
                                 f"of shape {self.action_space.shape}") from None

    def _weights(self) -> th.Tensor:
        dim = int(np.prod(self.action_space.shape or ()))
        w = np.broadcast_to(np.asarray(self.temporal_smoothness, dtype=np.float32), (dim,))
        return th.as_tensor(w.copy())

    def _consecutive_pairs(self) -> np.ndarray:
        """Flat buffer indices i with (i, i + 1) consecutive steps of one episode of one env.

        The buffer is flattened env-major on its first `get()`: index = env * n_steps + t.
        """
        starts = np.asarray(self.rollout_buffer.episode_starts, dtype=bool)  # (n_steps, n_envs), unflattened
        n_steps, n_envs = starts.shape
        t = np.arange(n_steps - 1)
        pairs = [e * n_steps + t[~starts[1:, e]] for e in range(n_envs)]
        return np.concatenate(pairs)

    def smoothness_loss(self, pairs: np.ndarray, weights: th.Tensor) -> th.Tensor:
        """The smoothness term on a random minibatch of consecutive pairs (buffer already flattened)."""
        pick = pairs[th.randint(len(pairs), (min(self.batch_size, len(pairs)),)).numpy()]
        obs = self.rollout_buffer.observations
        both = th.as_tensor(np.concatenate([obs[pick], obs[pick + 1]]), device=self.device)
        features = self.policy.extract_features(both)  # one tensor: actor and critic share the extractor
        latent_pi = self.policy.mlp_extractor.forward_actor(features)  # type: ignore[arg-type]
        mean = self.policy.action_net(latent_pi)
        return temporal_penalty(mean[: len(pick)], mean[len(pick):], weights)

    def train(self) -> None:
        if self.num_timesteps <= getattr(self, "critic_warmup_steps", 0):  # models saved before it: absent
            actor = actor_parameters(self.policy)
            for p in actor:
                p.requires_grad_(False)
            try:
                super().train()  # the value loss alone moves anything; no smoothness term on a frozen actor
            finally:
                for p in actor:
                    p.requires_grad_(True)
            self.logger.record("train/critic_warmup", 1.0)
            return None
        weights = self._weights()
        if not bool((weights > 0).any()):
            return super().train()
        pairs = self._consecutive_pairs()
        if len(pairs) == 0:  # n_steps = 1, or every step starts an episode: nothing to smooth
            return super().train()
        optimizer = self.policy.optimizer
        plain_step = optimizer.step
        losses = []

        def step_with_smoothness(*args, **kwargs):
            # PPO's gradients are in .grad (already clipped); add the smoothness gradient, then step.
            loss = self.smoothness_loss(pairs, weights)
            loss.backward()
            th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
            losses.append(loss.item())
            return plain_step(*args, **kwargs)

        optimizer.step = step_with_smoothness  # type: ignore[method-assign]
        try:
            super().train()
        finally:
            del optimizer.step  # back to the class method; nothing of the patch is saved
        self.logger.record("train/smoothness_loss", float(np.mean(losses)) if losses else 0.0)
