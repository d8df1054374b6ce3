"""The goal-conditioned navigation task: its observation and reward by hand, goals drawn on reaching,
a short training run and the courses."""

import numpy as np
import pytest

from snake_dqn.apps.goal_nav import main, run_courses, train_goal_policy
from snake_dqn.apps.navigate import random_courses
from snake_dqn.envs.goal import GOAL_FEATURES, GoalVectorEnv

KWARGS = {"robot": "wheeled", "robot_kwargs": {"link_length": 2.0}, "t_interval": 2.0, "c1": 10.0, "c2": 1.0}


def test_observation_and_reward_by_hand():
    env = GoalVectorEnv(2, None, goal_seed=[0, 1], **KWARGS)
    obs, _ = env.reset(seed=0, options={"alpha": env.robot.start_shape(), "theta": 0.0})
    body = env.body_length
    assert body == 6.0
    delta = env.goal - env.pose[:, :2]
    np.testing.assert_allclose(obs[:, 2], np.linalg.norm(delta, axis=1) / body, rtol=1e-6)
    np.testing.assert_allclose(obs[:, 3], np.arctan2(delta[:, 1], delta[:, 0]), rtol=1e-6)
    assert ((np.linalg.norm(delta, axis=1) >= 2 * body) & (np.linalg.norm(delta, axis=1) <= 4 * body)).all()
    before = np.linalg.norm(env.goal - env.pose[:, :2], axis=1)
    _, rewards, _, _, info = env.step(np.array([0, 5]))
    after = np.linalg.norm(env.goal - env.pose[:, :2], axis=1)
    np.testing.assert_allclose(rewards, 10.0 * (before - after) - 1.0 * (np.abs(before - after) < 1e-9))
    assert not info["reached"].any()


def test_the_goal_features_by_hand():
    """goal_features: the same goal as distance and bearing, as distance with the bearing's cosine and
    sine, or as its coordinates in the heading's frame (body lengths), each scaled to [-1, 1]."""
    envs = {f: GoalVectorEnv(2, None, goal_seed=[0, 1], goal_features=f, **KWARGS) for f in GOAL_FEATURES}
    obs = {
        f: env.reset(seed=0, options={"alpha": env.robot.start_shape(), "theta": 0.4})[0]
        for f, env in envs.items()
    }
    env = envs["xy"]
    delta = env.goal - env.pose[:, :2]
    c, s = np.cos(0.4), np.sin(0.4)
    forward, left = (delta[:, 0] * c + delta[:, 1] * s) / 6.0, (-delta[:, 0] * s + delta[:, 1] * c) / 6.0
    np.testing.assert_allclose(obs["xy"][:, 2:], np.stack([forward, left], axis=1), rtol=1e-5, atol=1e-6)
    distance, bearing = obs["bearing"][:, 2], obs["bearing"][:, 3]
    np.testing.assert_allclose(
        obs["cos_sin"][:, 2:], np.stack([distance, np.cos(bearing), np.sin(bearing)], 1), rtol=1e-5
    )
    joints = 1 / np.abs(envs["xy"].robot.joint_limits).max(axis=1)
    goal_scales = {"bearing": [1 / 8, 1 / np.pi], "cos_sin": [1 / 8, 1, 1], "xy": [1 / 8, 1 / 8]}
    for f, env in envs.items():
        n = 2 + len(GOAL_FEATURES[f][0])
        assert obs[f].shape == (2, n) and env.single_observation_space.contains(obs[f][0])
        assert env.observation_space.shape == (2, n)
        np.testing.assert_allclose(env.observation_scale, np.concatenate([joints, goal_scales[f]]))
    with pytest.raises(ValueError, match="goal_features='polar' is invalid"):
        GoalVectorEnv(1, None, goal_features="polar", **KWARGS)


def test_the_bearing_potential_adds_gamma_phi_next_minus_phi_by_hand():
    """bearing_potential w: the reward is the unshaped one plus c1 (gamma Phi(s') - Phi(s)), Phi = w x
    body length x cos(bearing), the bearing from the poses by hand; Phi(s') at the goal the agent sees
    next, a new one when the step reached the old."""
    plain = GoalVectorEnv(2, None, goal_seed=[0, 1], **KWARGS)
    shaped = GoalVectorEnv(2, None, goal_seed=[0, 1], bearing_potential=0.5, gamma=0.8, **KWARGS)
    for env in (plain, shaped):
        env.reset(seed=0, options={"alpha": env.robot.start_shape(), "theta": 0.3})
    shaped.goal[1] = shaped.pose[1, :2] + 0.1  # within a body length: reached, a new goal drawn
    plain.goal[1] = shaped.goal[1]

    def phi(env):
        delta = env.goal - env.pose[:, :2]
        return 0.5 * 6.0 * np.cos(np.arctan2(delta[:, 1], delta[:, 0]) - env.pose[:, 2])

    before = phi(shaped)
    _, unshaped, _, _, _ = plain.step(np.array([0, 5]))
    _, rewards, _, _, info = shaped.step(np.array([0, 5]))
    assert info["reached"].tolist() == [False, True]
    np.testing.assert_allclose(rewards, unshaped + 10.0 * (0.8 * phi(shaped) - before), rtol=1e-12)
    assert np.abs(rewards - unshaped).min() > 1e-3  # the shaping did change both
    with pytest.raises(ValueError, match="needs the agent's gamma"):
        GoalVectorEnv(1, None, bearing_potential=0.5, **KWARGS)


def test_a_goal_reached_is_replaced_by_a_new_leg():
    env = GoalVectorEnv(1, None, **KWARGS)
    env.reset(seed=0, options={"alpha": env.robot.start_shape(), "theta": 0.0})
    env.goal = env.pose[:, :2] + 0.1  # within a body length: the next step reaches it
    _, _, _, _, info = env.step(np.array([0]))
    assert info["reached"][0]
    distance = np.linalg.norm(env.goal - env.pose[:, :2], axis=1)[0]
    assert 2 * env.body_length <= distance <= 4 * env.body_length


def test_a_short_training_runs_the_courses():
    agent, kwargs = train_goal_policy("wheeled", [0, 1], 200)
    waypoints = random_courses(3, 6.0, seed=0)
    result = run_courses(agent, 1, kwargs, waypoints, max_steps=20, goal_features="bearing")
    with pytest.raises(
        ValueError, match="goal_features='cos_sin' gives 5 numbers; the policy was trained on 4"
    ):
        run_courses(agent, 1, kwargs, waypoints, max_steps=20, goal_features="cos_sin")
    assert result["success"].shape == (3,) and (result["reached"] <= 5).all()
    np.testing.assert_array_equal(result["success"], result["reached"] == 5)  # a course is its 5 waypoints
    # a course not finished ran all its 20 actions of 2 s; every course's robot moved
    np.testing.assert_array_equal(result["time"][~result["success"]], 40.0)
    assert (result["path_over_course"] > 0).all()


def test_bad_input_names_key_and_value(capsys):
    with pytest.raises(SystemExit):
        main(["robot=snake", "out=/tmp/x"])
    assert "robot='snake' is invalid" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["robot=wheeled", "out=/tmp/x", "iterations=0"])
    assert "iterations=0 is invalid: must be a positive integer" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["robot=wheeled", "out=/tmp/x", "bearing_potential=-1"])
    assert "bearing_potential=-1 is invalid: a number from 0 to below 1000" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["robot=wheeled", "out=/tmp/x", "variant=no_such_config"])
    assert (
        "variant='no_such_config' is invalid: no conf/variant/no_such_config.yaml" in capsys.readouterr().err
    )
    with pytest.raises(SystemExit):
        main(["robot=wheeled", "out=/tmp/x", "goal_features=polar"])
    assert "goal_features='polar' is invalid: one of bearing, cos_sin, xy" in capsys.readouterr().err


@pytest.mark.parametrize("fresh", [True, False], ids=["wheeled-fresh_process", "swimmer-in_process"])
def test_the_command_runs_end_to_end(tmp_path, fresh):
    """make goal-nav's command line end to end on a tiny budget. The wheeled robot in its own
    interpreter (the config schema must be registered by the command itself, not by an earlier
    import of a test); the swimmer through the same main() in this process."""
    import json
    import subprocess
    import sys

    robot = "wheeled" if fresh else "swimmer"
    out = tmp_path / "goal"
    args = [f"robot={robot}", "variant=goal_nav", "goal_features=cos_sin", f"out={out}", "seeds=2"]
    args += ["iterations=600", "courses=2"]
    if fresh:
        done = subprocess.run(
            [sys.executable, "-m", "snake_dqn.apps.goal_nav", *args, "max_steps=20"],
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert done.returncode == 0, done.stderr[-2000:]
    else:
        main([*args, "max_steps=20"])
    summary = json.loads((out / "goal_nav.json").read_text())
    assert summary["robot"] == robot and summary["variant"] == "goal_nav" and len(summary["per_seed"]) == 2
    assert summary["goal_features"] == "cos_sin"
    assert "`+variant=goal_nav`" in (out / "goal_nav.md").read_text()
