"""The Gymnasium environments of §4.1: spaces, rewards (Eqs. 8-10), registration, batching."""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import snake_dqn  # noqa: F401  (registers the environments)
from snake_dqn.envs import TASKS, SnakeEnv, SnakeVectorEnv, action_grid, make_vector_env
from snake_dqn.robots import WheeledSnake

ENV_IDS = ["snake_dqn/WheeledSnake-v0", "snake_dqn/Swimmer-v0"]


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("task", TASKS)
def test_gymnasium_env_checker(env_id, task):
    env = gym.make(env_id, task=task, render_mode="rgb_array")
    check_env(env.unwrapped)
    assert env.spec.max_episode_steps == 500


def test_registered_settings():
    wheeled, swimmer = (gym.make(env_id).unwrapped for env_id in ENV_IDS)
    assert wheeled.t_interval == 2.0 and swimmer.t_interval == 4.0
    assert (wheeled.reward_fn.c1, wheeled.reward_fn.c2, wheeled.reward_fn.c3) == (10.0, 10.0, 1.0)
    assert wheeled.robot.link_length == 2.0 and swimmer.robot.link_length == 4.0


def test_paper_action_grid_has_eight_actions_without_zero():
    values = action_grid(2, np.pi / 8, np.pi / 8)
    expected = {(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)} - {(0, 0)}
    assert len(values) == 8
    assert {tuple(np.round(v / (np.pi / 8)).astype(int)) for v in values} == expected
    assert len(action_grid(2, np.pi / 4, np.pi / 8)) == 24
    assert len(action_grid(4, np.pi / 8, np.pi / 8)) == 80
    env = SnakeEnv(a_max=np.pi / 4, a_interval=np.pi / 8)
    assert env.action_space.n == 24 and np.all(np.any(env.action_values != 0, axis=1))


def test_truncated_after_T_and_never_terminated():
    env = gym.make("snake_dqn/Swimmer-v0")
    env.reset(seed=3)
    for i in range(500):
        _, _, terminated, truncated, info = env.step(i % 8)
        assert not terminated
        assert truncated == (i == 499)
    assert info["time"] == 2000.0


def _step_from(env, alpha, theta, action):
    env.reset(seed=0, options={"alpha": alpha, "theta": theta})
    return env.step(action)


def test_forward_reward_by_hand():
    env = SnakeEnv(robot="swimmer", task="forward", t_interval=4.0)
    alpha, theta, action = np.array([-0.5, 0.3]), 0.2, 7
    result = env.robot.step(np.array([0.0, 0.0, theta]), alpha, env.action_values[action], 4.0)
    _, reward, _, _, info = _step_from(env, alpha, theta, action)
    new_theta = result.pose[2]
    r_theta = 1.0 if abs(new_theta) <= np.pi / 4 else np.pi / 4 - abs(new_theta)
    assert reward == pytest.approx(10 * result.pose[0] + 1 * r_theta, abs=1e-12)
    assert info["dx"] == pytest.approx(result.pose[0])
    backward = SnakeEnv(robot="swimmer", task="backward")
    _, reward_back, _, _, _ = _step_from(backward, alpha, theta, action)
    assert reward_back == pytest.approx(-10 * result.pose[0] + r_theta, abs=1e-12)


def test_r_theta_penalty_outside_the_quarter_turn():
    env = SnakeEnv(robot="swimmer", task="forward")
    theta = 2.5  # after the step |theta_new| > pi/4: linear penalty pi/4 - |theta_new|
    _, reward, _, _, info = _step_from(env, np.zeros(2), theta, 7)
    assert abs(info["theta"]) > np.pi / 4
    assert reward == pytest.approx(10 * info["dx"] + (np.pi / 4 - abs(info["theta"])))


def test_rotation_reward_by_hand_and_mirror():
    left = SnakeEnv(robot="swimmer", task="rotate_left")
    right = SnakeEnv(robot="swimmer", task="rotate_right")
    alpha = np.array([0.4, -0.2])
    _, r_left, _, _, info = _step_from(left, alpha, 3.0, 5)
    _, r_right, _, _, _ = _step_from(right, alpha, 3.0, 5)
    assert r_left == pytest.approx(10 * info["dtheta"]) and r_right == pytest.approx(-10 * info["dtheta"])
    assert info["theta_unwrapped"] == pytest.approx(3.0 + info["dtheta"])  # not wrapped


def test_rejected_step_pays_the_zero_displacement_penalty():
    env = SnakeEnv(robot="wheeled", task="forward", t_interval=2.0)
    start = np.array([-np.pi / 4, np.pi / 4])
    action = int(np.flatnonzero(np.all(np.isclose(env.action_values, [np.pi / 8, -np.pi / 8]), axis=1))[0])
    obs, reward, _, _, info = _step_from(env, start, 0.0, action)
    assert info["rejected"] and info["dx"] == 0
    assert reward == pytest.approx(-10 + 1)  # c1*0 - c2*P0 + c3*R_theta(0)
    np.testing.assert_allclose(obs, [*start, 0.0], rtol=1e-6)


def test_pinned_joint_pays_the_zero_displacement_penalty():
    env = SnakeEnv(robot="swimmer", task="rotate_left")
    action = int(np.flatnonzero(np.all(np.isclose(env.action_values, [np.pi / 8, 0]), axis=1))[0])
    _, reward, _, _, info = _step_from(env, np.array([np.pi / 2, 0.1]), 0.0, action)
    assert info["at_limit"].tolist() == [True, False] and info["dtheta"] == 0
    assert reward == -10


def test_reset_draws_from_the_joint_box_outside_the_margin():
    env = SnakeEnv(robot=WheeledSnake(singularity_margin=0.3), task="forward")
    draws = np.array([env.reset(seed=s)[0] for s in range(200)])
    assert np.all(draws[:, 0] <= 0) and np.all(draws[:, 1] >= 0) and np.all(draws[:, 2] == 0)
    assert np.all(env.robot.singularity_distance(draws[:, :2].astype(float)) >= 0.3 - 1e-6)
    a, _ = env.reset(seed=7)
    b, _ = env.reset(seed=7)
    np.testing.assert_array_equal(a, b)
    randomized = SnakeEnv(randomize_theta=True)
    assert len({float(randomized.reset(seed=s)[0][2]) for s in range(5)}) == 5


def test_observe_theta_false_gives_joint_angles_only():
    env = SnakeEnv(observe_theta=False)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (2,) and env.observation_space.shape == (2,)
    check_env(env)


def test_render_draws_an_image():
    env = SnakeEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.step(0)
    frame = env.render()
    assert frame.shape == (400, 400, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 3  # links, path and background


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_batched_equals_single_envs(env_id):
    k, steps = 4, 1100  # past two truncations, so autoreset is covered
    vector = make_vector_env(k, env_id, task="rotate_left")
    reference = gym.vector.SyncVectorEnv([lambda: gym.make(env_id, task="rotate_left") for _ in range(k)])
    obs_v, _ = vector.reset(seed=11)
    obs_r, _ = reference.reset(seed=11)
    np.testing.assert_array_equal(obs_v, obs_r)
    actions = np.random.default_rng(0).integers(0, 8, size=(steps, k))
    for a in actions:
        obs_v, rew_v, term_v, trunc_v, info_v = vector.step(a)
        obs_r, rew_r, term_r, trunc_r, info_r = reference.step(a)
        np.testing.assert_allclose(obs_v, obs_r, rtol=0, atol=1e-6)
        np.testing.assert_allclose(rew_v, rew_r, rtol=0, atol=1e-9)
        np.testing.assert_array_equal(trunc_v, trunc_r)
        np.testing.assert_array_equal(term_v, term_r)
        np.testing.assert_allclose(info_v["x"], info_r["x"], atol=1e-9)
        np.testing.assert_array_equal(info_v["rejected"], info_r["rejected"])


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"task": "sideways"}, "task"),
        ({"robot": "hexapod"}, "robot"),
        ({"a_interval": 0.0}, "a_interval"),
        ({"a_interval": -0.1}, "a_interval"),
        ({"a_max": 0.5, "a_interval": 0.3}, "whole multiple"),
        ({"t_interval": 0.0}, "t_interval"),
        ({"c2": -1.0}, "c2"),
        ({"render_mode": "human"}, "render_mode"),
    ],
)
def test_bad_configuration_names_the_value(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SnakeEnv(**kwargs)


def test_bad_actions_and_reset_options():
    env = SnakeEnv()
    env.reset(seed=0)
    for action in (8, -1, 2.5):
        with pytest.raises(ValueError, match="action"):
            env.step(action)
    with pytest.raises(ValueError, match="alpha"):
        env.reset(options={"alpha": [3.0, 0.0]})
    with pytest.raises(ValueError, match="unknown"):
        env.reset(options={"x": 1.0})
    with pytest.raises(ValueError, match="singularity"):
        SnakeEnv(robot="wheeled").reset(options={"alpha": [0.0, 0.0]})
    vector = SnakeVectorEnv(2)
    vector.reset(seed=0)
    with pytest.raises(ValueError, match="actions"):
        vector.step(np.array([0, 9]))


def test_the_docs_gymnasium_example_runs():
    page = (Path(__file__).resolve().parents[1] / "docs" / "environments.md").read_text()
    example = page.split("```python\n", 1)[1].split("```", 1)[0]
    namespace = {}
    exec(compile(example, "docs/environments.md", "exec"), namespace)
    assert namespace["obs"].shape == (3,) and "dx" in namespace["info"]


@pytest.mark.parametrize(
    "robot, kwargs, t_interval",
    [("wheeled", {}, 2.0), ("swimmer", {}, 4.0), ("swimmer", {"n_links": 4}, 4.0), ("wheeled", {}, 1.0)],
)
def test_action_masks_are_the_actions_that_move_the_joints(robot, kwargs, t_interval):
    """On the lattice the training visits and at random joint states, an action is masked exactly when
    the env's own step leaves the joint state unchanged; float32 observations give the same mask."""
    env = SnakeVectorEnv(1, max_episode_steps=None, robot=robot, robot_kwargs=kwargs, t_interval=t_interval)
    r, values = env.robot, env.action_values
    found = {tuple(np.round(r.start_shape(), 9)): r.start_shape()}
    frontier = [r.start_shape()]
    while frontier:  # the joint states reachable from the start shape
        ends = r.step(
            np.zeros((len(values), 3)), np.tile(frontier.pop(), (len(values), 1)), values, t_interval
        )
        for end in ends.alpha:
            if tuple(np.round(end, 9)) not in found:
                found[tuple(np.round(end, 9))] = end
                frontier.append(end)
    low, high = r.joint_limits[:, 0], r.joint_limits[:, 1]
    states = np.concatenate(
        [np.array(list(found.values())), np.random.default_rng(0).uniform(low, high, (50, r.n_joints))]
    )
    moved = np.stack(
        [
            np.any(
                r.step(np.zeros((len(values), 3)), np.tile(s, (len(values), 1)), values, t_interval).alpha
                != s,
                axis=1,
            )
            for s in states
        ]
    )
    assert not moved.all() and moved.any(axis=1).all()  # some actions are null, never all of them
    np.testing.assert_array_equal(r.moving_actions(states, values, t_interval), moved)
    np.testing.assert_array_equal(r.moving_actions(states.astype(np.float32), values, t_interval), moved)
    single = SnakeEnv(robot=robot, robot_kwargs=kwargs, t_interval=t_interval)
    for s, row in zip(states[:10], moved[:10]):
        single.reset(options={"alpha": s, "theta": 0.0})
        env.reset(options={"alpha": s, "theta": 0.0})
        np.testing.assert_array_equal(single.action_masks(), row)
        np.testing.assert_array_equal(env.action_masks()[0], row)


def test_the_gym_env_remembers_steps_and_each_equals_the_computed_step_to_the_bit():
    """SnakeEnv (the registered env SB3 and other clients step) goes through a StepMemo: a
    (joint state, action) seen before is one SE(2) composition, with the exact step's own numbers."""
    for robot in ("wheeled", "swimmer"):
        env = SnakeEnv(robot=robot, task="forward")
        env.reset(seed=3)
        rng = np.random.default_rng(0)
        for _ in range(200):
            action = int(rng.integers(env.action_space.n))
            pose, alpha = env.pose.copy(), env.alpha.copy()
            computed = env.robot.step(pose, alpha, env.action_values[action], env.t_interval)
            env.step(action)
            assert np.array_equal(env.pose, computed.pose) and np.array_equal(env.alpha, computed.alpha)
        assert env.step_memo.hits > 100 and len(env.step_memo) < 100
