"""Perturbations of the robot: each one against what it should do to the exact env, bad values named,
and the same wrapper on the MuJoCo backend."""

import math

import numpy as np
import pytest

from snake_dqn.envs import SnakeVectorEnv
from snake_dqn.envs.perturb import Perturbation, PerturbedVectorEnv, make_perturbation, perturbed_kwargs
from snake_dqn.run.evaluation import policy_rollout

KWARGS = {"robot": "swimmer", "robot_kwargs": {"link_length": 4.0}, "task": "forward", "t_interval": 4.0}
START = {"alpha": np.zeros(2), "theta": 0.0}


def pair(perturbation, n=3):
    plain = SnakeVectorEnv(n, max_episode_steps=None, **KWARGS)
    wrapped = PerturbedVectorEnv(SnakeVectorEnv(n, max_episode_steps=None, **KWARGS), perturbation, seed=1)
    plain.reset(seed=0, options=START)
    wrapped.reset(seed=0, options=START)
    return plain, wrapped


def test_the_exact_perturbation_changes_nothing():
    plain, wrapped = pair(Perturbation())
    for actions in ([0, 3, 7], [5, 5, 1], [2, 6, 4]):
        a = plain.step(np.array(actions))
        b = wrapped.step(np.array(actions))
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])


def test_latency_executes_the_action_chosen_one_step_before():
    plain, wrapped = pair(Perturbation(latency=4.0))
    _, reward, _, _, info = wrapped.step(np.array([0, 3, 7]))
    np.testing.assert_array_equal(info["dx"], 0.0)  # nothing chosen before the first action: still
    np.testing.assert_array_equal(wrapped.alpha, 0.0)
    obs_wrapped = wrapped.step(np.array([5, 5, 1]))[0]
    obs_plain = plain.step(np.array([0, 3, 7]))[0]  # what the wrapped robot executed second
    np.testing.assert_array_equal(obs_wrapped, obs_plain)


def test_velocity_scale_and_noise_change_the_executed_velocities():
    plain, wrapped = pair(Perturbation(velocity_scale=0.5))
    wrapped.step(np.array([0, 3, 7]))
    expected = plain.robot.step(plain.pose, plain.alpha, 0.5 * plain.action_values[[0, 3, 7]], 4.0)
    np.testing.assert_allclose(wrapped.alpha, expected.alpha, atol=1e-12)
    np.testing.assert_allclose(wrapped.pose, expected.pose, atol=1e-12)
    _, noisy = pair(Perturbation(velocity_noise=0.2))
    noisy.step(np.array([0, 0, 0]))
    assert len({tuple(np.round(a, 9)) for a in noisy.alpha}) == 3  # each copy its own draw


def test_quantised_angles_and_pose_noise_are_what_the_policy_sees():
    quantum = math.radians(10)
    _, wrapped = pair(Perturbation(angle_quantum=quantum))
    wrapped.reset(seed=0, options={"alpha": np.array([0.33, -0.41]), "theta": 0.0})
    obs = wrapped.step(np.array([1, 2, 3]))[0]
    np.testing.assert_allclose(np.round(obs[:, :2] / quantum) * quantum, obs[:, :2], atol=1e-6)
    assert not np.allclose(obs[:, :2], wrapped.alpha)
    plain, noisy = pair(Perturbation(pose_noise=0.1))
    obs_plain, r_plain, *_ = plain.step(np.array([1, 2, 3]))
    obs_noisy, r_noisy, *_ = noisy.step(np.array([1, 2, 3]))
    np.testing.assert_array_equal(obs_plain[:, :2], obs_noisy[:, :2])
    assert not np.allclose(obs_plain[:, 2], obs_noisy[:, 2]) and not np.allclose(r_plain, r_noisy)


def test_a_longer_body_goes_further_by_the_same_gait():
    policy = lambda obs, env: np.array([1])  # noqa: E731  (one stroke, the same every time)
    exact = policy_rollout(policy, 1, KWARGS, 40.0)
    longer = policy_rollout(policy, 1, KWARGS, 40.0, perturbation=Perturbation(link_length_error=0.25))
    assert longer["x"][0, -1] == pytest.approx(1.25 * exact["x"][0, -1], rel=1e-9)


@pytest.mark.parametrize(
    "values, message",
    [
        ({"velocity_noise": -0.1}, "perturbation.velocity_noise=-0.1 is invalid: must be >= 0"),
        ({"latency": 3.0}, "perturbation.latency=3.0 is invalid: must be a multiple of t_interval=4.0"),
        ({"velocity_scale": 0.0}, "perturbation.velocity_scale=0.0 is invalid: must be positive"),
        ({"link_length_error": -1.0}, "perturbation.link_length_error=-1.0 is invalid: must be > -1"),
        ({"noise": 1.0}, "perturbation.noise=1.0 is not a perturbation"),
    ],
)
def test_bad_perturbations_name_key_and_value(values, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        PerturbedVectorEnv(SnakeVectorEnv(1, **KWARGS), make_perturbation(values))


def test_the_wheeled_robot_has_no_drag_ratio():
    with pytest.raises(
        ValueError, match="drag_ratio_error=0.5 is invalid: the wheeled robot has no drag ratio"
    ):
        perturbed_kwargs({"robot": "wheeled", "robot_kwargs": {}}, Perturbation(drag_ratio_error=0.5))


@pytest.mark.parametrize("robot", ["swimmer", "wheeled"])
def test_the_same_wrapper_perturbs_the_mujoco_robots(robot):
    pytest.importorskip("mujoco")
    from snake_dqn.physics.env import MujocoVectorEnv

    t_interval = {"swimmer": 4.0, "wheeled": 2.0}[robot]
    kwargs = {**KWARGS, "robot": robot, "t_interval": t_interval}
    env = PerturbedVectorEnv(
        MujocoVectorEnv(2, max_episode_steps=None, **kwargs), Perturbation(latency=t_interval)
    )
    start = {"alpha": np.array([-np.pi / 4, np.pi / 4]), "theta": 0.0} if robot == "wheeled" else START
    env.reset(seed=0, options=start)
    _, _, _, _, info = env.step(np.array([0, 7]))
    np.testing.assert_allclose(info["dx"], 0.0, atol=1e-9)
    _, _, _, _, info = env.step(np.array([0, 7]))
    assert np.abs(info["dx"]).min() > 0.05  # now the first actions run


def _short(extra):
    return [
        "robot=swimmer",
        "task=forward",
        "agent.episodes=2",
        "agent.iterations_per_episode=40",
        "eval_every=40",
        "write_gait_figure=false",
        "task.eval_duration=40",
        *extra,
    ]


def test_training_on_a_randomised_robot_keeps_seed_k_equal_to_the_single_run(tmp_path):
    from hydra_utils import compose_train

    from snake_dqn.train import train

    options = ["+variant=randomized", "+robot.perturbation.latency=4.0"]
    batch = train(compose_train(_short(["seeds=[4,5]", *options])), tmp_path / "batch")
    single = train(compose_train(_short(["seed=5", *options])), tmp_path / "single")
    exact = train(compose_train(_short(["seed=5", "+variant=reliable"])), tmp_path / "exact")
    np.testing.assert_allclose(batch[1]["episode_returns"], single[0]["episode_returns"], rtol=1e-9)
    assert batch[1]["eval"]["dx"] == pytest.approx(single[0]["eval"]["dx"], abs=1e-9)
    assert not np.allclose(single[0]["episode_returns"], exact[0]["episode_returns"])  # it was perturbed


@pytest.mark.parametrize(
    "override, message",
    [
        ("+robot.randomize.latency=[0,4]", "robot.randomize.latency=[0, 4] is invalid: randomisable are"),
        ("+robot.randomize.velocity_scale=[1.2,0.8]", "is invalid: must be [low, high] with low <= high"),
        (
            "+robot.randomize.velocity_noise=[-1,0.2]",
            "robot.randomize.velocity_noise=[-1, 0.2] is invalid: -1.0 must",
        ),
        ("+robot.perturbation.latency=1.0", "robot.perturbation.latency=1.0 is invalid: must be a multiple"),
    ],
)
def test_bad_training_perturbations_name_key_and_value(override, message):
    from hydra_utils import compose_train

    from snake_dqn.run.config import ConfigError, validate

    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace("]", r"\]")):
        validate(compose_train(_short([override])))


def test_the_robustness_study_measures_every_perturbation_and_writes_its_table(tmp_path):
    import csv

    from hydra_utils import compose_train

    from snake_dqn.apps.robustness import SWEEPS, main
    from snake_dqn.run.evaluation import evaluate_run
    from snake_dqn.train import train

    run = tmp_path / "run"
    train(compose_train(_short(["seeds=[0,1]", "checkpoint_every=100", "task.eval_duration=40"])), run)
    main([f"run_dirs=[{run}]", f"out={tmp_path / 'out'}"])
    rows = list(csv.DictReader((tmp_path / "out" / "robustness.csv").open()))
    # the swimmer: every perturbation of SWEEPS, every value, each row the run's two seeds
    assert [(r["perturbation"], float(r["value"])) for r in rows] == [
        (name, float(v)) for name, values in SWEEPS.items() for v in values
    ]
    assert {r["seeds"] for r in rows} == {"2"}
    # the first value of each sweep is the exact robot: the evaluation's own fractions, every time
    exact = [r["fractions"] for r in rows if float(r["value"]) == float(SWEEPS[r["perturbation"]][0])]
    own = ";".join(f"{r['fraction_of_optimal']:.4g}" for r in evaluate_run(run, 40.0, gait_figure=False))
    assert set(exact) == {own}
    assert len({r["fractions"] for r in rows}) > 5  # the perturbations change what the gait does
    text = (tmp_path / "out" / "robustness.md").read_text()
    assert text.startswith("# Robustness of the learned gaits") and "| velocity_scale |" in text
    assert (tmp_path / "out" / "robustness.png").stat().st_size > 10_000
