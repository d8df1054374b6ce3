"""The loop's shortcuts against what they replace (issue 34): the same draws, the same stored
transitions, the same masks. Equality only; the timing lives in experiments/bench.py."""

import numpy as np
import pytest
from hydra_utils import compose_train
from omegaconf import OmegaConf

from snake_dqn.dqn import DQNAgent
from snake_dqn.dqn.replay import ReplayMemory
from snake_dqn.envs import SnakeVectorEnv


def agent_for(overrides, n_seeds=3):
    cfg = compose_train(overrides)
    env = SnakeVectorEnv(n_seeds, max_episode_steps=None, robot="swimmer")
    return DQNAgent(OmegaConf.to_object(cfg.agent), env, list(range(n_seeds))), env


def old_act(agent, obs, epsilon):
    """DQNAgent.act as it was (before 73caef4): all seeds' uniforms, then the random actions."""
    allowed = agent._env.action_masks(obs) if agent.cfg.mask_null_actions else None
    greedy = agent.q.greedy(obs, allowed)
    n = len(agent.q.action_values)
    explore = np.array([rng.random() < epsilon for rng in agent.explore_rngs])
    if allowed is None:
        random = [rng.integers(n) if e else -1 for rng, e in zip(agent.explore_rngs, explore)]
    else:
        choices = [np.flatnonzero(row) for row in allowed]
        random = [
            c[rng.integers(len(c))] if e else -1 for rng, e, c in zip(agent.explore_rngs, explore, choices)
        ]
    return np.where(explore, np.array(random), greedy)


@pytest.mark.parametrize("masked", [False, True])
def test_epsilon_greedy_draws_as_before(masked):
    overrides = ["agent.mask_null_actions=true"] if masked else []
    (new, env), (old, _) = agent_for(overrides), agent_for(overrides)
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    for i in range(200):
        epsilon = (0.0, 0.3, 1.0)[i % 3]
        a, b = new.act(obs, epsilon), old_act(old, obs, epsilon)
        np.testing.assert_array_equal(a, b)
        assert a.dtype == b.dtype == np.int64
        obs, *_ = env.step(rng.integers(8, size=3))
    for a, b in zip(new.explore_rngs, old.explore_rngs):
        assert a.bit_generator.state == b.bit_generator.state


def test_the_mask_of_s_prime_serves_the_next_action_and_a_changed_observation_is_masked_anew():
    agent, env = agent_for(["agent.mask_null_actions=true"])
    calls = []
    masks_of = env.action_masks

    def counted(obs=None):
        calls.append(1)
        return masks_of(obs)

    env.action_masks = counted
    obs, _ = env.reset(seed=1)
    for _ in range(20):
        actions = agent.act(obs, 0.5)
        next_obs, rewards, _, _, info = env.step(actions)
        agent.observe(obs, actions, rewards, next_obs, info)
        obs = next_obs
    assert len(calls) == 21  # one mask per observation: the first s, then each s'
    corner = obs.copy()
    corner[:, :2] = np.float32(np.pi / 2)  # in place: the cached mask no longer applies
    obs[:] = corner
    np.testing.assert_array_equal(agent.allowed(obs), masks_of(corner))
    assert len(calls) == 22


@pytest.mark.parametrize("with_masks", [False, True])
def test_the_replay_memory_stores_every_seed_as_it_stores_some(with_masks):
    k, n_actions = 3, 8
    every, some = (ReplayMemory(5, 3, [0, 1, 2], n_actions if with_masks else None) for _ in range(2))
    rng = np.random.default_rng(2)
    for i in range(12):  # wraps around the capacity of 5
        obs, next_obs = rng.normal(size=(2, k, 3)).astype(np.float32)
        actions, rewards = rng.integers(8, size=k), rng.normal(size=k)
        discounts = 0.99 if i % 2 else rng.uniform(size=k)
        masks = rng.random((k, n_actions)) < 0.5 if with_masks else None
        every.add(obs, actions, rewards, next_obs, discounts, next_masks=masks)
        some.add(obs, actions, rewards, next_obs, discounts, mask=np.ones(k, bool), next_masks=masks)
    for name in every.tensors:
        np.testing.assert_array_equal(every.tensors[name].numpy(), some.tensors[name].numpy(), err_msg=name)
    np.testing.assert_array_equal(every.position, some.position)
    np.testing.assert_array_equal(every.size, some.size)
    if with_masks:
        with pytest.raises(ValueError, match="next_masks"):
            every.add(obs, actions, rewards, next_obs)
