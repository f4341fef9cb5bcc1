"""An SB3 agent's deterministic actor, exported to arrays and evaluated row by row in compiled code.

Why: SB3's `predict` runs a torch GEMM over the whole batch, whose kernels (and so the last bits of
each action) depend on the batch size and on the CPU. Batched evaluation (`evaluation_batch`) runs
many episodes as copies of one batch, and a copy's episode must not depend on which other copies
share it. Here each observation row goes through the MLP on its own, in a fixed order of operations
(float64 accumulation over the float32 weights, each layer's output rounded to float32 as torch
stores it), so a copy's action is the same at batch size 1 and N, on every CPU.

Exported: the observation normalization of `agents.AgentPolicy`, the actor's Linear/Tanh/ReLU
layers, and the output transform of `predict` for each shipped algorithm:
- PPO / SmoothPPO (diagonal Gaussian): the mean, clipped to the action space;
- SAC / TQC (squashed Gaussian): tanh of the mean, then SB3's `unscale_action`;
- TD3: the deterministic actor (ending in tanh), then `unscale_action`.
An actor with any other layer or distribution is not exported (`export_actor` raises
`NotExportable`) and runs through its own `predict`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

# activation codes of the compiled layers
IDENTITY, TANH, RELU = 0, 1, 2
# largest |compiled - SB3 predict| accepted at load (actions in [-1, 1]). Measured on the shipped agents
# (`agents.AgentPolicy.batch_policy`'s 64 check observations): PPO 0.9e-7 to 1.8e-7 (one or two float32
# ulps), SAC 6.6e-7, TQC 4.8e-7, TD3 5.0e-6 (a ReLU network of larger weights); PPO episodes then agree
# with SB3's path within 1e-6 relative energy, off-policy closed loops only until they separate
# (tests/test_evaluation_batch.py).
MAX_ACTION_DIFFERENCE = 1e-5


class NotExportable(ValueError):
    """The model's actor has a layer or output the compiled actor does not implement."""


@dataclass(frozen=True)
class ExportedActor:
    """Arrays of one deterministic actor (`export_actor`); `predict` has SB3's signature.

    :param weights: per layer, (inputs, outputs): torch's float32 weight transposed, held as float64
    :param biases: per layer, (outputs,): the float32 bias, held as float64
    :param activations: per layer, IDENTITY / TANH / RELU after the affine map
    :param output: "clip" (Gaussian mean clipped to [low, high]) or "unscale" (a squashed action)
    :param low: the action space's lower bound (float32)
    :param high: the action space's upper bound (float32)
    :param obs_mean: observation normalization mean (float64), or None
    :param obs_var: observation normalization variance (float64), or None
    :param clip_obs: normalized observations are clipped to +-clip_obs
    :param epsilon: added to the variance
    """

    weights: tuple[np.ndarray, ...]
    biases: tuple[np.ndarray, ...]
    activations: tuple[int, ...]
    output: str
    low: np.ndarray
    high: np.ndarray
    obs_mean: np.ndarray | None = None
    obs_var: np.ndarray | None = None
    clip_obs: float = 10.0
    epsilon: float = 1e-8

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """`AgentPolicy.normalize`, element by element (float32 out)."""
        if self.obs_mean is None:
            return np.asarray(obs, dtype=np.float32)
        assert self.obs_var is not None
        o = (np.asarray(obs, dtype=np.float64) - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(o, -self.clip_obs, self.clip_obs).astype(np.float32)

    def actions(self, obs: np.ndarray) -> np.ndarray:
        """(N, action_dim) float32 deterministic actions of raw observations (N, obs_dim)."""
        x = np.ascontiguousarray(self.normalize(np.atleast_2d(obs)))
        for w, b, act in zip(self.weights, self.biases, self.activations):
            x = _layer(x, w, b, act)
        if self.output == "clip":
            return np.clip(x, self.low, self.high)
        # SB3's unscale_action, in float32 as it computes it
        return self.low + (np.float32(0.5) * (x + np.float32(1.0)) * (self.high - self.low))

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, None]:
        """SB3's `predict` (deterministic only: the compiled actor has no sampling)."""
        if not deterministic:
            raise ValueError("ExportedActor.predict: only deterministic actions are exported")
        obs = np.asarray(observation)
        out = self.actions(obs)
        return (out[0] if obs.ndim == 1 else out), None


@njit(cache=True)
def _layer(x, w, b, act):
    """One affine layer and activation, each row on its own: y[r, j] = f(b[j] + sum_k x[r, k] w[k, j]),
    the sum in float64 in the order k = 0, 1, ... (vectorized across j, which keeps that order)."""
    rows, n_in = x.shape
    n_out = w.shape[1]
    out = np.empty((rows, n_out), dtype=np.float32)
    acc = np.empty(n_out)
    for r in range(rows):
        for j in range(n_out):
            acc[j] = b[j]
        for k in range(n_in):
            xk = np.float64(x[r, k])
            for j in range(n_out):
                acc[j] += xk * w[k, j]
        for j in range(n_out):
            v = np.float32(acc[j])  # torch stores the affine output in float32 before the activation
            if act == TANH:
                v = np.float32(np.tanh(np.float64(v)))
            elif act == RELU:
                v = v if v > 0 else np.float32(0.0)
            out[r, j] = v
    return out


def _sequential(modules: list) -> list[tuple[np.ndarray, np.ndarray, int]]:
    """[(W^T, b, activation)] of a flat list of Linear / Tanh / ReLU modules."""
    import torch.nn as nn

    layers: list[tuple[np.ndarray, np.ndarray, int]] = []
    for m in modules:
        if isinstance(m, nn.Linear):
            w = m.weight.detach().cpu().numpy().astype(np.float32)
            b = (m.bias.detach().cpu().numpy() if m.bias is not None else np.zeros(w.shape[0])).astype(np.float32)
            layers.append((np.ascontiguousarray(w.T.astype(np.float64)), b.astype(np.float64), IDENTITY))
        elif isinstance(m, (nn.Tanh, nn.ReLU)) and layers and layers[-1][2] == IDENTITY:
            w, b, _ = layers[-1]
            layers[-1] = (w, b, TANH if isinstance(m, nn.Tanh) else RELU)
        elif isinstance(m, nn.Flatten):
            continue
        else:
            raise NotExportable(f"layer {type(m).__name__} is not exported")
    return layers


def _flat(module: Any) -> list:
    import torch.nn as nn

    if isinstance(module, nn.Sequential):
        return [m for child in module for m in _flat(child)]
    return [module]


def _actor_layers(model: Any) -> tuple[list, str]:
    """The actor's layers and its output transform, by the policy's structure."""
    from stable_baselines3.common.distributions import DiagGaussianDistribution, SquashedDiagGaussianDistribution

    policy = model.policy
    extractor = getattr(policy, "features_extractor", None)
    if getattr(policy, "actor", None) is not None:  # SAC, TD3, TQC
        actor = policy.actor
        if type(actor.features_extractor).__name__ != "FlattenExtractor":
            raise NotExportable(f"features extractor {type(actor.features_extractor).__name__}")
        if hasattr(actor, "latent_pi"):  # SAC / TQC: tanh of the mean
            if getattr(actor, "use_sde", False) or not isinstance(actor.action_dist, SquashedDiagGaussianDistribution):
                raise NotExportable("actor with gSDE or an unsquashed distribution")
            layers = _sequential(_flat(actor.latent_pi) + _flat(actor.mu))
            w, b, _ = layers[-1]
            layers[-1] = (w, b, TANH)
            return layers, "unscale"
        return _sequential(_flat(actor.mu)), "unscale"  # TD3: mu ends in Tanh
    if type(extractor).__name__ != "FlattenExtractor" or not policy.share_features_extractor:
        raise NotExportable("on-policy model without one shared flatten extractor")
    if not isinstance(policy.action_dist, DiagGaussianDistribution) or policy.squash_output:
        raise NotExportable(f"distribution {type(policy.action_dist).__name__}")
    return _sequential(_flat(policy.mlp_extractor.policy_net) + _flat(policy.action_net)), "clip"


def export_actor(agent: Any) -> ExportedActor:
    """The compiled deterministic actor of an `agents.AgentPolicy` (SB3 model and normalization).

    :param agent: an `AgentPolicy` (its `model`, `obs_rms`, `clip_obs`, `epsilon`)
    :raises NotExportable: the actor has a layer or output not implemented here
    """
    layers, output = _actor_layers(agent.model)
    space = agent.model.action_space
    rms = agent.obs_rms
    return ExportedActor(tuple(w for w, _, _ in layers), tuple(b for _, b, _ in layers),
                         tuple(a for _, _, a in layers), output, np.asarray(space.low, dtype=np.float32),
                         np.asarray(space.high, dtype=np.float32),
                         None if rms is None else np.asarray(rms.mean, dtype=np.float64),
                         None if rms is None else np.asarray(rms.var, dtype=np.float64),
                         float(agent.clip_obs), float(agent.epsilon))


def check_against_predict(actor: ExportedActor, agent: Any, observations: np.ndarray) -> float:
    """Largest |compiled - SB3 predict| over `observations` (N, obs_dim), each predicted at batch size 1;
    raises `NotExportable` above MAX_ACTION_DIFFERENCE (the export would not be this agent)."""
    ours = actor.actions(observations)
    theirs = np.stack([np.asarray(agent.predict(o, deterministic=True)[0], dtype=np.float32).reshape(-1)
                       for o in observations])
    diff = float(np.max(np.abs(ours.astype(np.float64) - theirs)))
    if not diff <= MAX_ACTION_DIFFERENCE:
        raise NotExportable(f"compiled actor differs from predict by {diff:.3g} (> {MAX_ACTION_DIFFERENCE:g})")
    return diff
