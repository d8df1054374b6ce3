"""Navigation from learned primitives (snake_dqn/apps/navigate.py): its input checks, the mechanics of the
switching loop, the study's files, on small real training runs."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from hydra_utils import QUICK, compose_train

from snake_dqn.apps.navigate import (
    NavigationError,
    _best_moving,
    load_primitives,
    main,
    navigate,
    navigation_study,
    random_courses,
)
from snake_dqn.robots import StepMemo
from snake_dqn.train import train


@pytest.fixture(scope="session")
def runs(shared_folder):
    """The three primitives, trained once for the whole session (every xdist worker reads the same
    folders; no test here writes into them)."""

    def make(root):
        for task in ("forward", "rotate_left", "rotate_right"):
            cfg = compose_train(["robot=wheeled", f"task={task}", "n_seeds=2", *QUICK])
            train(cfg, root / task)

    root = shared_folder("navigate_primitives", make)
    return {task: str(root / task) for task in ("forward", "rotate_left", "rotate_right")}


def ordered(runs):
    return [runs["forward"], runs["rotate_left"], runs["rotate_right"]]


def test_a_far_waypoint_ahead_is_the_forward_policy_alone(runs):
    """Straight ahead and far away, the switching rule never turns: the trail is the forward
    policy's own greedy rollout from the evaluation start."""
    primitives = load_primitives(ordered(runs))
    result = navigate(primitives, [[1e6, 0.0]], max_steps=40)
    assert result.turning_share[0] == 0 and result.steps[0] == 40 and not result.success[0]
    memo, robot, policy = StepMemo(primitives.robot), primitives.robot, primitives.forward
    pose, alpha = np.zeros((1, 3)), robot.start_shape()[None]
    for _ in range(40):  # the policy's argmax among moving actions, as the rule takes it
        env = primitives.env
        moves = env.robot.moving_actions(alpha, env.action_values, env.t_interval)
        action = _best_moving(policy, np.column_stack([alpha, pose[:, 2]]), moves)
        step = memo.step(pose, alpha, primitives.env.action_values[action], primitives.env.t_interval)
        pose, alpha = step.pose, step.alpha
    np.testing.assert_allclose(result.trails[0, -1], pose[0, :2])


def test_the_loop_keeps_its_books(runs):
    primitives = load_primitives(ordered(runs))
    body = primitives.body_length
    waypoints = np.array(
        [[[0.5 * body, 0.0], [0.5 * body, 0.2 * body]], [[40 * body, 0.0], [40 * body, 40 * body]]]
    )
    result = navigate(primitives, waypoints, max_steps=30)
    # Course 0: both waypoints lie within reach of the start; reached one per step.
    assert result.success[0] and result.reached[0] == 2 and result.steps[0] == 2
    assert not result.success[1] and result.reached[1] == 0 and result.steps[1] == 30
    assert result.trails.shape == (2, 31, 2)
    for k in range(2):
        travelled = np.linalg.norm(np.diff(result.trails[k, : result.steps[k] + 1], axis=0), axis=1).sum()
        np.testing.assert_allclose(result.path_length[k], travelled)
    np.testing.assert_allclose(result.time, result.steps * primitives.env.t_interval)
    np.testing.assert_allclose(result.course_length[0], 0.7 * body)


def test_the_study_writes_its_table_csv_and_figure(runs, tmp_path):
    primitives = load_primitives(ordered(runs))
    # 20 actions a course: the animation (one frame drawn per action) is most of the study's time
    stats = navigation_study(primitives, tmp_path / "nav", courses=3, seed=1, max_steps=20)
    rows = list(csv.DictReader((tmp_path / "nav" / "courses.csv").open()))
    assert len(rows) == 3 and {r["success"] for r in rows} <= {"0", "1"}
    assert stats["courses"] == 3 and stats["success_rate"] == np.mean([int(r["success"]) for r in rows])
    assert "| 3 |" in (tmp_path / "nav" / "navigate.md").read_text()
    assert json.loads((tmp_path / "nav" / "navigate.json").read_text())["robot"] == "wheeled"
    assert (tmp_path / "nav" / "navigate_courses.png").stat().st_size > 10_000
    from PIL import Image

    with Image.open(tmp_path / "nav" / "navigate_course.gif") as gif:  # course 0, one frame per action
        assert gif.n_frames == 21
    np.testing.assert_array_equal(random_courses(3, 6.0, seed=1), random_courses(3, 6.0, seed=1))


def test_mujoco_steps_measure_the_pose_and_return_the_commanded_joints():
    """navigate's MuJoCo stepper: the measured pose is the MuJoCo vector env's, step for step, and the
    joints it returns are the servos' commands, the kinematic joint path's end."""
    from snake_dqn.physics.env import MujocoSteps, MujocoVectorEnv

    kwargs = {"robot": "swimmer", "robot_kwargs": {"link_length": 4.0}, "task": "forward", "t_interval": 4.0}
    env = MujocoVectorEnv(3, max_episode_steps=None, **kwargs)
    env.reset(seed=0, options={"alpha": env.robot.start_shape(), "theta": 0.0})
    steps = MujocoSteps(env.robot, 3)
    pose, alpha, limits = np.zeros((3, 3)), np.tile(env.robot.start_shape(), (3, 1)), env.robot.joint_limits
    for i in range(4):
        actions = np.array([0, 2, 5])[(np.arange(3) + i) % 3]
        velocity = env.action_values[actions]
        result = steps.step(pose, alpha, velocity, env.t_interval)
        env.step(actions)
        np.testing.assert_allclose(result.pose, env.pose, atol=1e-12)
        expected = np.clip(alpha + velocity * env.t_interval, limits[:, 0], limits[:, 1])
        np.testing.assert_allclose(result.alpha, expected, atol=1e-12)
        assert np.abs(env.alpha - result.alpha).max() > 0  # the measured joints lag their command
        pose, alpha = result.pose, result.alpha


def test_the_study_runs_on_the_mujoco_robot(runs, tmp_path):
    primitives = load_primitives(ordered(runs))
    stats = navigation_study(primitives, tmp_path / "mj", courses=2, seed=1, max_steps=20, backend="mujoco")
    saved = json.loads((tmp_path / "mj" / "navigate.json").read_text())
    assert saved["backend"] == "mujoco" and saved["courses"] == stats["courses"] == 2
    assert "in MuJoCo" in (tmp_path / "mj" / "navigate.md").read_text()
    kinematic = navigation_study(primitives, tmp_path / "k", courses=2, seed=1, max_steps=20)
    assert json.loads((tmp_path / "k" / "navigate.json").read_text())["backend"] == "kinematic"
    assert kinematic["courses"] == 2


def test_bad_input_is_one_line_naming_it(runs, tmp_path, capsys):
    with pytest.raises(NavigationError, match="must list 3 runs"):
        load_primitives([runs["forward"], runs["rotate_left"]])
    with pytest.raises(NavigationError, match="the rotate_left primitive is a 'forward' run"):
        load_primitives([runs["forward"], runs["forward"], runs["rotate_right"]])
    with pytest.raises(NavigationError, match="is not a directory"):
        load_primitives([runs["forward"], str(tmp_path / "nowhere"), runs["rotate_right"]])
    primitives = load_primitives(ordered(runs))
    with pytest.raises(NavigationError, match="finite"):
        navigate(primitives, [[np.nan, 1.0]])
    with pytest.raises(NavigationError, match="settle"):
        navigate(primitives, [[1.0, 1.0]], tolerance=0.2, settle=0.3, max_steps=5)
    run_dirs = "run_dirs=[" + ",".join(ordered(runs)) + "]"
    for argv, message in [
        ([run_dirs, "courses=0"], "courses=0 is invalid"),
        ([run_dirs, "out=x", "backend=gazebo"], "backend='gazebo' is invalid"),
        ([run_dirs, "speed=3"], "speed=3 is not a key"),
        ([run_dirs, "waypoints=[[1,inf]]"], "finite"),
        ([run_dirs], "give waypoints"),
        (["run_dirs=[a,b,c]", "out=x"], "'a' is not a directory"),
    ]:
        with pytest.raises(SystemExit):
            main(argv)
        err = capsys.readouterr().err.strip()
        assert err.startswith("error:") and message in err and "\n" not in err, err
    main(["--help"])
    assert "run_dirs" in capsys.readouterr().out


def test_one_course_from_the_command_line(runs, capsys):
    run_dirs = "run_dirs=[" + ",".join(ordered(runs)) + "]"
    main([run_dirs, "waypoints=[[2.0,0.0]]"])
    out = json.loads(capsys.readouterr().out)
    assert out["success"] and out["waypoints_reached"] == 1
