"""Batched evaluation (vts_rl.evaluation_batch) against the single-env loop it replaces.

- Model-based baselines: every episode of a batch is byte-identical to `evaluation.run_episode` on a
  single env with the same reference and seed, in every scenario and at ladder levels.
- A copy that ends is masked: its records stop where it terminated, the others run on unchanged.
- Agents act through their compiled actor (vts_rl.compiled_actor): the same bytes at batch size 1 and
  N; within 1e-5 of SB3's predict per action; PPO episodes within 1e-6 rad of today's path over whole
  episodes; off-policy closed loops are chaotic (a 1e-7 change of an action moves a 4 Hz episode's
  energy by tens of percent), so their episodes agree to 1e-6 rad only until they separate (checked
  over the first 20 steps).
"""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from vts_rl.agents import AgentPolicy, load_agent
from vts_rl.baselines import FeedbackLinearizationPolicy
from vts_rl.benchmark.ladders import level_kwargs
from vts_rl.compiled_actor import MAX_ACTION_DIFFERENCE, check_against_predict, export_actor
from vts_rl.evaluation import run_episode
from vts_rl.evaluation_batch import run_batch

ROOT = Path(__file__).resolve().parents[1]
REFS = [{"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0},
        {"kind": "gait", "joint": "knee", "cadence_hz": 1.0, "amplitude_deg": 10.0},
        {"kind": "chirp", "f_start_hz": 4.0, "f_end_hz": 0.4, "duration_s": 3.0, "amplitude_deg": 10.0},
        {"kind": "multisine", "amplitudes_deg": [7.0, 3.0], "frequencies_hz": [0.4, 1.9], "phases_rad": [0.0, 1.0]},
        {"kind": "steps", "frequencies_hz": [1.5, 2.5, 2.0], "hold_s": 1.0, "amplitude_deg": 10.0}]
STEPS = 300


def _pairs(refs=REFS, seeds=(0, 1)):
    return [r for r in refs for _ in seeds], [s for _ in refs for s in seeds]


def _single(env_id, ref, seed, make_policy, kwargs, steps=STEPS):
    env = gym.make(env_id, reference=ref, max_episode_steps=steps, **kwargs)
    try:
        return run_episode(env, make_policy(env), seed=seed)
    finally:
        env.close()


def _assert_identical(a, b):
    assert a.steps == b.steps and a.terminated == b.terminated and a.truncated == b.truncated
    for key in a.info:
        assert np.array_equal(a.info[key], b.info[key]), key
    for field in ("time_s", "reward", "reference_rad", "link_angle_rad", "drive_angle_rad"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field


@pytest.mark.parametrize("kwargs", [{"scenario": "nominal"}, {"scenario": "friction"}, {"scenario": "mismatch"},
                                    {"scenario": "noise"}, level_kwargs("delay", 2),
                                    level_kwargs("torque_limit_nm", 40.0)], ids=str)
@pytest.mark.parametrize("stiffness", ["antiresonance", "oracle", 300.0])
def test_baseline_episodes_in_a_batch_are_the_single_env_episodes_byte_for_byte(kwargs, stiffness):
    refs, seeds = _pairs()

    def make_policy(env):
        return FeedbackLinearizationPolicy(env, stiffness=stiffness)

    batch = run_batch("vts_rl/VTS-v0", refs, seeds, make_policy, STEPS, kwargs)
    for ref, seed, ep in zip(refs, seeds, batch):
        _assert_identical(_single("vts_rl/VTS-v0", ref, seed, make_policy, kwargs), ep)


class PushAway:
    """A predict-only policy (any object with SB3's predict), row by row: a torque that grows with the
    link angle, so episodes terminate at times that differ by reference."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.atleast_2d(observation)
        action = np.stack([np.clip(0.05 + 3.0 * obs[:, 0], -1, 1), np.zeros(len(obs))], axis=1).astype(np.float32)
        return (action[0] if np.ndim(observation) == 1 else action), state


def test_a_copy_that_terminates_is_masked_and_the_others_run_on():
    refs, seeds = _pairs(seeds=(3,))
    batch = run_batch("vts_rl/VTS-v0", refs, seeds, lambda env: PushAway(), STEPS, {})
    assert any(ep.terminated and ep.steps < STEPS for ep in batch)
    assert len({ep.steps for ep in batch}) > 1  # ended at different steps
    for ref, seed, ep in zip(refs, seeds, batch):
        _assert_identical(_single("vts_rl/VTS-v0", ref, seed, lambda env: PushAway(), {}), ep)


AGENTS = ["ppo_vts", "ppo_stiffness", "ppo_residual", "sac_stiffness", "td3_stiffness", "tqc_stiffness"]


@pytest.fixture(scope="module")
def agents():
    return {name: load_agent(ROOT / "agents" / name) for name in AGENTS}


def _without_normalization(agent):
    """The same network fed raw observations: the export's path for a model trained without VecNormalize."""
    return AgentPolicy(agent.name + "_raw", agent.model, env_id=agent.env_id, algo=agent.algo)


@pytest.mark.parametrize("name", AGENTS)
@pytest.mark.parametrize("normalized", [True, False])
def test_an_agents_compiled_actor_is_batch_invariant_and_its_actions_are_predicts(agents, name, normalized):
    agent = agents[name] if normalized else _without_normalization(agents[name])
    assert (agent.obs_rms is not None) == normalized
    refs, seeds = _pairs()
    policy = agent.batch_policy()
    assert policy is not agent and agent.export_difference <= MAX_ACTION_DIFFERENCE
    batch = run_batch(agent.env_id, refs, seeds, lambda env: policy, STEPS, {"scenario": "noise"})
    for j in (0, 3, 7):
        alone = run_batch(agent.env_id, [refs[j]], [seeds[j]], lambda env: policy, STEPS, {"scenario": "noise"})[0]
        _assert_identical(alone, batch[j])
    # along SB3's own closed loop, each action within MAX_ACTION_DIFFERENCE of predict's
    env = gym.make(agent.env_id, reference=REFS[1], max_episode_steps=200)
    obs, _ = env.reset(seed=0)
    seen = [obs]
    for _ in range(199):
        obs, *_ = env.step(agent.predict(obs)[0])
        seen.append(obs)
    assert check_against_predict(export_actor(agent), agent, np.array(seen)) <= MAX_ACTION_DIFFERENCE
    # episodes against today's path (SB3 predict at batch size 1, single env)
    for j in (0, 2, 5):
        today = _single(agent.env_id, refs[j], seeds[j], lambda env: agent, {"scenario": "noise"})
        gap = np.abs(today.link_angle_rad - batch[j].link_angle_rad)
        if agent.algo == "ppo":
            assert today.steps == batch[j].steps and gap.max() < 1e-6
        else:  # chaotic closed loops: equal until they separate
            assert gap[:20].max() < 1e-6


def test_export_refuses_what_it_does_not_implement(agents):
    import torch.nn as nn

    from vts_rl.compiled_actor import NotExportable

    agent = agents["ppo_stiffness"]
    net = agent.model.policy.mlp_extractor.policy_net
    original = net[1]
    net[1] = nn.GELU()
    try:
        with pytest.raises(NotExportable, match="GELU"):
            export_actor(agent)
    finally:
        net[1] = original
