"""The exact reconstruction step against an independent DOP853 integration (issue: |error| <= 1e-9)."""

import numpy as np
import pytest
from reference import reference_step, reference_steps

from snake_dqn.envs import action_grid
from snake_dqn.robots import StepMemo, Swimmer, WheeledSnake, wrap_angle

WIDE = ((-np.pi / 2, np.pi / 2), (-np.pi / 2, np.pi / 2))


def random_steps(robot, rng, n):
    lower, upper = robot.joint_limits[:, 0], robot.joint_limits[:, 1]
    alpha = rng.uniform(lower, upper, size=(n, robot.n_joints))
    alpha_dot = rng.choice([-2, -1, -0.5, 0, 0.5, 1, 2], size=(n, robot.n_joints)) * np.pi / 8
    alpha_dot[np.all(alpha_dot == 0, axis=1), 0] = np.pi / 8
    duration = rng.uniform(0.05, 8.0, size=n)
    pose = rng.uniform(-5, 5, size=(n, 3))
    return pose, alpha, alpha_dot, duration


@pytest.mark.parametrize(
    "robot,n",
    [(WheeledSnake(), 700), (Swimmer(), 500), (Swimmer(n_links=5, link_length=1.0), 120)],
    ids=["wheeled", "swimmer", "swimmer5"],
)
def test_step_matches_dop853_reference(robot, n, rng):
    pose, alpha, alpha_dot, duration = random_steps(robot, rng, n)
    result = robot.step(pose, alpha, alpha_dot, duration)
    accepted = np.flatnonzero(~result.rejected)
    if isinstance(robot, WheeledSnake):
        assert 500 <= len(accepted) < n  # some paths do come near the singular corner
        closest = robot.path_singularity_distance(alpha[accepted], result.alpha[accepted])
        assert np.min(closest) < 0.15  # and some accepted ones pass close to the margin
    else:
        assert not result.rejected.any()  # the swimmer has no singular path: every step is checked
    assert result.at_limit[accepted].any(axis=1).sum() > len(accepted) // 4
    # every accepted step against the batch reference (one DOP853 system for all of them)
    ref_pose, ref_alpha = reference_steps(
        robot, pose[accepted], alpha[accepted], alpha_dot[accepted], duration[accepted]
    )
    error = np.abs(result.pose[accepted] - ref_pose)
    error[:, 2] = np.abs(wrap_angle(result.pose[accepted, 2] - ref_pose[:, 2]))  # theta: mod 2 pi
    assert max(error.max(), np.abs(result.alpha[accepted] - ref_alpha).max()) <= 1e-9
    # the unwrapped turn (the rotation tasks' reward) and which joints ended at a limit
    np.testing.assert_allclose(result.dtheta[accepted], ref_pose[:, 2] - pose[accepted, 2], rtol=0, atol=1e-9)
    limits = robot.joint_limits
    pinned = (np.abs(ref_alpha - limits[:, 0]) < 1e-12) | (np.abs(ref_alpha - limits[:, 1]) < 1e-12)
    np.testing.assert_array_equal(result.at_limit[accepted], pinned)
    # and the batch reference against the one-step reference (its joint limits found by DOP853's
    # events) on a few steps: two that end with two joints at a limit, two with one, two with none
    count = result.at_limit[accepted].sum(axis=1)
    picks = [np.flatnonzero(count >= 2)[:2], np.flatnonzero(count == 1)[:2], np.flatnonzero(count == 0)[:2]]
    assert all(len(p) == 2 for p in picks)
    for j in np.concatenate(picks):
        i = accepted[j]
        one_pose, one_alpha = reference_step(robot, pose[i], alpha[i], alpha_dot[i], duration[i])
        difference = one_pose - ref_pose[j]
        difference[2] = wrap_angle(difference[2])
        assert np.abs(difference).max() <= 1e-10
        assert np.abs(one_alpha - ref_alpha[j]).max() <= 1e-10


def test_batch_equals_single(rng):
    robot = Swimmer()
    pose, alpha, alpha_dot, duration = random_steps(robot, rng, 16)
    batch = robot.step(pose, alpha, alpha_dot, duration)
    for i in range(16):
        single = robot.step(pose[i], alpha[i], alpha_dot[i], duration[i])
        np.testing.assert_allclose(single.pose, batch.pose[i], rtol=0, atol=1e-13)
        np.testing.assert_array_equal(single.alpha, batch.alpha[i])
        assert single.pose.shape == (3,) and single.rejected.shape == ()


def test_joint_limit_splits_the_step():
    robot = Swimmer()
    result = robot.step(np.zeros(3), np.array([1.2, -0.2]), np.array([np.pi / 8, -np.pi / 8]), 4.0)
    np.testing.assert_allclose(result.alpha, [np.pi / 2, -np.pi / 2])
    assert result.at_limit.tolist() == [True, True]
    pinned = robot.step(np.zeros(3), np.array([np.pi / 2, 0.3]), np.array([np.pi / 8, 0.0]), 4.0)
    assert pinned.at_limit.tolist() == [True, False]
    np.testing.assert_array_equal(pinned.pose, np.zeros(3))  # nothing moved, so nothing happened


def test_path_through_singularity_is_rejected_even_when_its_ends_are_far():
    robot = WheeledSnake(joint_limits=WIDE)
    start, velocity = np.array([-0.6, 0.6]), np.array([np.pi / 8, -np.pi / 8])
    result = robot.step(np.array([1.0, 2.0, 0.5]), start, velocity, 4.0)
    end = start + velocity * 4.0
    assert robot.singularity_distance(start) > 0.8 and robot.singularity_distance(end) > 0.8
    assert result.rejected
    np.testing.assert_array_equal(result.pose, [1.0, 2.0, 0.5])
    np.testing.assert_array_equal(result.alpha, start)
    assert result.dtheta == 0 and not result.at_limit.any()


def test_default_box_rejects_the_corner_and_accepts_the_released_start():
    robot = WheeledSnake()
    start = np.array([-np.pi / 4, np.pi / 4])
    assert robot.step(np.zeros(3), start, np.array([np.pi / 8, -np.pi / 8]), 2.0).rejected
    moved = robot.step(np.zeros(3), start, np.array([np.pi / 8, np.pi / 8]), 2.0)
    assert not moved.rejected and np.all(np.isfinite(moved.pose))


def test_theta_wrapped_and_dtheta_unwrapped():
    robot = Swimmer()
    pose = np.array([0.0, 0.0, np.pi - 1e-3])
    result = robot.step(pose, np.array([-1.0, 1.0]), np.array([np.pi / 8, np.pi / 8]), 4.0)
    assert -np.pi < result.pose[2] <= np.pi
    np.testing.assert_allclose(wrap_angle(pose[2] + result.dtheta), result.pose[2], atol=1e-14)
    assert wrap_angle(np.array([-np.pi, np.pi, 3 * np.pi])).tolist() == [np.pi, np.pi, np.pi]


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"alpha": [np.nan, 0.0]}, "alpha"),
        ({"alpha": [0.0, 0.0, 0.0]}, "alpha"),
        ({"alpha": [2.0, 0.0]}, "alpha"),
        ({"pose": [0.0, np.inf, 0.0]}, "pose"),
        ({"pose": [0.0, 0.0]}, "pose"),
        ({"alpha_dot": [0.1]}, "alpha_dot"),
        ({"alpha_dot": [np.nan, 0.1]}, "alpha_dot"),
        ({"duration": 0.0}, "duration"),
        ({"duration": -1.0}, "duration"),
    ],
)
def test_bad_step_input_names_the_parameter(kwargs, match):
    args = {"pose": np.zeros(3), "alpha": np.zeros(2), "alpha_dot": np.array([0.1, 0.1]), "duration": 1.0}
    args.update({k: np.asarray(v) for k, v in kwargs.items()})
    with pytest.raises(ValueError, match=match):
        Swimmer().step(**args)


@pytest.mark.parametrize("robot", [Swimmer(), WheeledSnake()], ids=["swimmer", "wheeled"])
def test_remembered_steps_equal_computed_steps_bit_for_bit(robot, rng):
    """StepMemo: the first visit computes and stores, later ones compose the stored relative motion
    onto a new pose; every field equals KinematicRobot.step's for that step alone exactly, rejected
    steps included (and the batched step's to the last bit or so: its matrix products may round
    differently with the batch's size)."""
    memo = StepMemo(robot)
    values = action_grid(2, np.pi / 8, np.pi / 8)
    k = 64
    lower, upper = robot.joint_limits[:, 0], robot.joint_limits[:, 1]
    alpha = np.tile(robot.start_shape(), (k, 1))
    alpha[:8] = rng.uniform(lower, upper, size=(8, 2))  # off the lattice
    pose = rng.uniform(-3, 3, size=(k, 3))
    for _ in range(12):  # a random walk: the lattice states repeat, the off-lattice ones drift
        velocity = values[rng.integers(len(values), size=k)]
        got = memo.step(pose, alpha, velocity, 4.0)
        alone = [robot.step(pose[i : i + 1], alpha[i : i + 1], velocity[i : i + 1], 4.0) for i in range(k)]
        for field in ("pose", "alpha", "dtheta", "rejected", "at_limit"):
            want_field = np.concatenate([getattr(one, field) for one in alone])
            np.testing.assert_array_equal(getattr(got, field), want_field, err_msg=field)
            assert getattr(got, field).dtype == want_field.dtype
        batched = robot.step(pose, alpha, velocity, 4.0)
        np.testing.assert_allclose(got.pose, batched.pose, rtol=1e-14, atol=1e-14)
        np.testing.assert_array_equal(got.rejected, batched.rejected)
        pose, alpha = got.pose, got.alpha
    assert memo.hits > memo.misses > 0


def test_the_memo_is_bounded_and_falls_back_for_other_shapes(rng):
    robot = Swimmer()
    memo = StepMemo(robot, max_entries=5)
    alpha = rng.uniform(-1, 1, size=(4, 2))
    velocity = np.full((4, 2), np.pi / 8)
    for _ in range(3):
        memo.step(np.zeros((4, 3)), alpha + rng.uniform(-0.1, 0.1, size=(4, 2)), velocity, 1.0)
        assert len(memo) <= 5
    single = memo.step(np.zeros(3), alpha[0], velocity[0], 1.0)  # a 0-d batch: computed directly
    np.testing.assert_array_equal(single.pose, robot.step(np.zeros(3), alpha[0], velocity[0], 1.0).pose)
    with pytest.raises(ValueError, match="max_entries"):
        StepMemo(robot, max_entries=0)
    with pytest.raises(ValueError, match="duration"):
        memo.step(np.zeros((4, 3)), alpha, velocity, -1.0)
