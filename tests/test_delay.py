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
    options.append("agent.mask_null_actions=true")  # the mask where the action runs (aware)
    batch = train(compose_train([*options, "seeds=[3,4]"]), tmp_path / "batch")
    single = train(compose_train([*options, "seed=4"]), tmp_path / "single")
    np.testing.assert_allclose(batch[1]["episode_returns"], single[0]["episode_returns"], rtol=1e-9)
    assert batch[1]["eval"]["dx"] == pytest.approx(single[0]["eval"]["dx"], abs=1e-9)
    again = evaluate_run(tmp_path / "single", 40.0, gait_figure=False)[0]  # the saved run, delayed again
    assert again["dx"] == pytest.approx(single[0]["eval"]["dx"], abs=1e-9)
    # load_policy masks as the run trained: at the joint state where the action will run
    from snake_dqn import load_policy

    policy = load_policy(tmp_path / "single")
    delayed = DelayedVectorEnv(SnakeVectorEnv(1, max_episode_steps=None, **KWARGS), 1)
    obs, _ = delayed.reset(seed=2)
    differs = 0
    for action in np.random.default_rng(5).integers(len(delayed.action_values), size=40):
        allowed, now = delayed.action_masks(obs)[0], delayed.env.action_masks()[0]
        q = policy.q_values(obs[0])[0]
        expected = int(np.argmax(np.where(allowed, q, -np.inf)))
        assert policy(obs[0]) == expected
        differs += int(expected != int(np.argmax(np.where(now, q, -np.inf))))
        obs, *_ = delayed.step(np.array([action]))
    assert differs  # the walk met states where masking at the current state would choose otherwise


@pytest.mark.parametrize(
    "overrides,message",
    [
        (["task.latency=-1"], "task.latency=-1 is invalid: a whole number of actions >= 0"),
        (["task.latency=1", "agent.symmetry=[time_reversal]"], "agent.symmetry=['time_reversal'] is invalid"),
        (
            ["task.latency=2", "task.latency_aware=false", "agent.mask_null_actions=true"],
            "agent.mask_null_actions=True is invalid: with task.latency it needs task.latency_aware=true",
        ),
    ],
)
def test_bad_latency_settings_name_key_and_value(overrides, message):
    with pytest.raises(ConfigError) as error:
        validate(compose_train(["robot=swimmer", "task=forward", *overrides]))
    assert message in str(error.value)
    with pytest.raises(ValueError, match="task.latency=1.5 is invalid"):
        DelayedVectorEnv(SnakeVectorEnv(1, **KWARGS), 1.5)


@pytest.mark.parametrize("k", [1, 2])
def test_a_heading_relabel_under_latency_is_the_delayed_envs_own_step_from_the_rotated_pose(k, rng):
    from snake_dqn.envs.symmetry import Augmenter, heading_shifts

    _, delayed = pair(k)
    augmenter = Augmenter([], delayed, delayed.reward_fn, reward_scale=1.0, headings=3)
    obs = delayed._observe(np.concatenate([delayed.alpha, delayed.pose[:, 2:]], axis=1))
    for _ in range(5):  # a random walk: each step's relabels against a delayed env started turned
        start_pose, start_alpha, start_pending = (
            delayed.pose.copy(),
            delayed.alpha.copy(),
            delayed.pending.copy(),
        )
        actions = rng.integers(len(delayed.action_values), size=3)
        next_obs, _, _, _, info = delayed.step(actions)
        for phi, (o, a, r, o2, mask) in zip(
            heading_shifts(3), augmenter.images(obs, actions, next_obs, info)
        ):
            _, turned = pair(k)
            rotation = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
            # the robot's state is the inner env's, the queue of pending actions the wrapper's
            turned.env.pose = np.column_stack(
                [start_pose[:, :2] @ rotation.T, np.angle(np.exp(1j * (start_pose[:, 2] + phi)))]
            )
            turned.env.alpha, turned.pending = start_alpha.copy(), start_pending.copy()
            expected_obs = turned._observe(np.concatenate([turned.alpha, turned.pose[:, 2:]], axis=1))
            expected_next, expected_r, *_ = turned.step(actions)
            np.testing.assert_allclose(
                o, expected_obs, atol=1e-6
            )  # pending actions unchanged, heading turned
            np.testing.assert_allclose(o2, expected_next, atol=1e-6)
            np.testing.assert_allclose(r, expected_r, atol=1e-9)
            assert mask.all() and (a == actions).all()
        obs = next_obs


def _moves_when_it_runs(delayed, k_of_copy) -> np.ndarray:
    """(K, n_actions): for every action, a copy of `delayed` (its state) steps it and then holds
    nothing back: whether the joints move on the step where that action runs (k steps later for a
    copy of latency k), found by stepping the exact delayed env itself."""
    state, n_actions = delayed.get_state(), len(delayed.action_values)
    moved = np.zeros((delayed.num_envs, n_actions), dtype=bool)
    for a in range(n_actions):
        delayed.set_state(state)
        before = {}
        for t in range(int(k_of_copy.max()) + 1):
            for c in np.flatnonzero(k_of_copy == t):
                before[c] = delayed.alpha[c].copy()
            delayed.step(np.full(delayed.num_envs, a if t == 0 else 0))
            for c in np.flatnonzero(k_of_copy == t):
                moved[c, a] = np.abs(delayed.alpha[c] - before[c]).max() > 1e-9
    delayed.set_state(state)
    return moved


@pytest.mark.parametrize("robot", ["swimmer", "wheeled"])
@pytest.mark.parametrize("latency", [1, 2, "varied"])
def test_the_mask_under_latency_is_of_the_joint_state_where_the_action_runs(robot, latency, rng):
    """`DelayedVectorEnv.action_masks`, from the env's own pending actions and from the observation
    alone, against the delayed env stepped forward: on a random walk that pins joints at their
    limits (and, for the wheeled robot, meets the singularity guard)."""
    kwargs = {**KWARGS, "robot": robot} if robot == "swimmer" else {"robot": robot, "task": "forward"}
    n = 6
    if latency == "varied":
        ks = np.array([0, 1, 2, 2, 1, 0])
        delayed = DelayedVectorEnv(SnakeVectorEnv(n, max_episode_steps=None, **kwargs), 0, True, 2)
        obs, _ = delayed.reset(seed=1, options={"latency": ks})
    else:
        ks = np.full(n, latency)
        delayed = DelayedVectorEnv(SnakeVectorEnv(n, max_episode_steps=None, **kwargs), latency)
        obs, _ = delayed.reset(seed=1)
    pinned = guarded = 0
    robot = delayed.env.robot
    for _ in range(25):
        truth = _moves_when_it_runs(delayed, ks)
        np.testing.assert_array_equal(delayed.action_masks(), truth)
        np.testing.assert_array_equal(delayed.action_masks(obs), truth)
        pinned += int((~truth).sum())
        if robot.singularity_margin > 0:  # actions the guard stops where they run, not a limit
            width = delayed.slots * robot.n_joints
            base = delayed.env.single_observation_space.shape[0]
            pending = np.asarray(obs[:, base : base + width], float).reshape(n, delayed.slots, -1)
            where = delayed.execution_alpha(obs[:, : robot.n_joints], pending)
            path = robot.joint_path(where[:, None, :], delayed.action_values[None], delayed.t_interval)
            guarded += int(robot.path_rejected(path).sum())
        obs, *_ = delayed.step(rng.integers(len(delayed.action_values), size=n))
    assert pinned > 0  # the walk met actions that would not move: the mask is not all True
    assert robot.singularity_margin == 0 or guarded > 0  # and, on the wheeled robot, the guard


def test_a_delay_unaware_env_masks_at_the_state_its_observation_shows(rng):
    _, unaware = pair(1, aware=False)
    obs, _ = unaware.reset(seed=0)
    for _ in range(10):
        now = unaware.env.action_masks()
        np.testing.assert_array_equal(unaware.action_masks(), now)
        np.testing.assert_array_equal(unaware.action_masks(obs), now)
        obs, *_ = unaware.step(rng.integers(len(unaware.action_values), size=3))
