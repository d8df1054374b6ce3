"""Latency as a task (task.latency=k): the delayed env against the exact one, the aware observation,
its training and evaluation, and bad input named."""

import numpy as np
import pytest
from hydra_utils import QUICK, compose_train

from snake_dqn.envs import SnakeVectorEnv
from snake_dqn.envs.delay import HOLD, DelayedVectorEnv
from snake_dqn.envs.perturb import Perturbation, PerturbedVectorEnv
from snake_dqn.run.config import ConfigError, validate

KWARGS = {"robot": "swimmer", "robot_kwargs": {"link_length": 4.0}, "task": "forward", "t_interval": 4.0}
START = {"alpha": np.zeros(2), "theta": 0.0}


def pair(k, n=3, aware=True, max_steps=None):
    plain = SnakeVectorEnv(n, max_episode_steps=max_steps, **KWARGS)
    delayed = DelayedVectorEnv(SnakeVectorEnv(n, max_episode_steps=max_steps, **KWARGS), k, aware)
    plain.reset(seed=0, options=START)
    delayed.reset(seed=0, options=START)
    return plain, delayed


@pytest.mark.parametrize("k", [1, 2])
def test_the_action_chosen_at_t_runs_at_t_plus_k_and_the_first_k_hold_still(k):
    plain, delayed = pair(k)
    chosen = [np.array(a) for a in ([0, 3, 7], [5, 5, 1], [2, 6, 4], [1, 0, 3], [7, 2, 2])]
    for t, actions in enumerate(chosen):
        obs, reward, _, _, info = delayed.step(actions)
        if t < k:  # nothing chosen k steps before: the joints hold still
            np.testing.assert_array_equal(info["executed"], HOLD)
            np.testing.assert_array_equal(delayed.alpha, 0.0)
            np.testing.assert_array_equal(info["dx"], 0.0)
            continue
        np.testing.assert_array_equal(info["executed"], chosen[t - k])
        plain_obs, plain_reward, *_ = plain.step(chosen[t - k])  # the exact env, run on time
        np.testing.assert_array_equal(obs[:, :3], plain_obs)
        np.testing.assert_array_equal(reward, plain_reward)
        # the observation ends with the k pending actions' joint velocities, oldest first
        pending = np.stack([delayed.action_values[chosen[t - j]] for j in range(k - 1, -1, -1)], axis=1)
        np.testing.assert_allclose(obs[:, 3:], pending.reshape(3, -1).astype(np.float32))


def test_an_unaware_observation_is_the_robots_and_an_autoreset_holds_again():
    _, unaware = pair(1, aware=False)
    obs, *_ = unaware.step(np.array([0, 1, 2]))
    assert obs.shape == (3, 3) and unaware.single_observation_space.shape == (3,)
    _, delayed = pair(1, n=2, max_steps=3)
    assert delayed.single_observation_space.shape == (5,)
    for actions in ([0, 1], [2, 3], [4, 5], [6, 7]):  # the 4th step is the autoreset of both copies
        obs, _, _, truncated, info = delayed.step(np.array(actions))
    np.testing.assert_array_equal(info["executed"], HOLD)
    np.testing.assert_array_equal(obs[:, 3:], 0.0)  # nothing pending after a reset
    _, _, _, _, info = delayed.step(np.array([1, 1]))
    np.testing.assert_array_equal(info["executed"], HOLD)  # the action chosen at the reset step is dropped


def test_the_delay_composes_with_a_perturbation_of_the_joints():
    base = SnakeVectorEnv(1, max_episode_steps=None, **KWARGS)
    delayed = DelayedVectorEnv(PerturbedVectorEnv(base, Perturbation(velocity_scale=0.5)), 1)
    delayed.reset(seed=0, options=START)
    delayed.step(np.array([7]))
    np.testing.assert_array_equal(delayed.alpha, 0.0)  # held: nothing chosen before
    delayed.step(np.array([0]))
    expected = 0.5 * delayed.action_values[7] * 4.0  # half speed over t_interval 4 s
    np.testing.assert_allclose(delayed.alpha[0], expected, atol=1e-9)


def test_a_latency_run_trains_evaluates_and_keeps_seed_k_equal_to_its_one_seed_run(tmp_path):
    from snake_dqn.run.evaluation import evaluate_run
    from snake_dqn.train import train

    options = [*QUICK, "robot=swimmer", "task=forward", "task.latency=1", "+variant=reliable"]
    batch = train(compose_train([*options, "seeds=[3,4]"]), tmp_path / "batch")
    single = train(compose_train([*options, "seed=4"]), tmp_path / "single")
    np.testing.assert_allclose(batch[1]["episode_returns"], single[0]["episode_returns"], rtol=1e-9)
    assert batch[1]["eval"]["dx"] == pytest.approx(single[0]["eval"]["dx"], abs=1e-9)
    again = evaluate_run(tmp_path / "single", 40.0, gait_figure=False)[0]  # the saved run, delayed again
    assert again["dx"] == pytest.approx(single[0]["eval"]["dx"], abs=1e-9)


@pytest.mark.parametrize(
    "overrides,message",
    [
        (["task.latency=-1"], "task.latency=-1 is invalid: a whole number of actions >= 0"),
        (["task.latency=1", "agent.symmetry=[time_reversal]"], "agent.symmetry=['time_reversal'] is invalid"),
        (["task.latency=2", "agent.mask_null_actions=true"], "agent.mask_null_actions=True is invalid"),
    ],
)
def test_bad_latency_settings_name_key_and_value(overrides, message):
    with pytest.raises(ConfigError) as error:
        validate(compose_train(["robot=swimmer", "task=forward", *overrides]))
    assert message in str(error.value)
    with pytest.raises(ValueError, match="task.latency=1.5 is invalid"):
        DelayedVectorEnv(SnakeVectorEnv(1, **KWARGS), 1.5)
