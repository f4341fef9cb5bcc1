"""The batch's step choice (vts_rl/envs/step_choice.py): the faster of two steps by measurement; both
steps give the same bytes (tests/test_env.py), so the choice is only about time."""

import time

import numpy as np

from vts_rl.envs.step_choice import EXPLORE_EVERY, StepChoice


def _calls(slow_s, fast_s):
    log = []

    def slow():
        log.append("slow")
        time.sleep(slow_s)

    def fast():
        log.append("fast")
        time.sleep(fast_s)

    return log, slow, fast


def test_the_faster_step_is_chosen_whichever_it_is_and_the_other_is_still_looked_at():
    for parallel_is_fast in (True, False):
        log, slow, fast = _calls(2e-3, 2e-4)
        choice = StepChoice(serial=slow if parallel_is_fast else fast, parallel=fast if parallel_is_fast else slow)
        for _ in range(3 * EXPLORE_EVERY):
            choice()
        assert choice.chosen == (1 if parallel_is_fast else 0)
        late = log[EXPLORE_EVERY:]
        assert late.count("fast") > 0.9 * len(late) and late.count("slow") > 0  # mostly fast, still looking


def test_a_vector_batch_steps_the_same_bytes_whichever_step_it_chose():
    import gymnasium as gym

    import vts_rl  # noqa: F401
    from vts_rl.baselines import find_batch

    runs = []
    for forced in (0, 1, None):
        env = gym.make_vec("vts_rl/VTS-v0", num_envs=64, vectorization_mode="vector_entry_point")
        choice = find_batch(env)._step
        if forced is not None:
            choice.steps = (choice.steps[forced],) * 2
        env.reset(seed=3)
        rng = np.random.default_rng(0)
        obs = [env.step(rng.uniform(-1, 1, (64, 2)).astype(np.float32))[0] for _ in range(EXPLORE_EVERY + 40)]
        runs.append(np.array(obs))
    assert np.array_equal(runs[0], runs[1]) and np.array_equal(runs[0], runs[2])
