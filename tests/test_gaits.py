"""Gait analysis: cycle extraction, the Stokes cross-check (Eq. 6) and the best-gait search."""

import itertools

import numpy as np
import pytest

from snake_dqn.analysis.gaits import (
    best_gait,
    cycle_geometry,
    find_cycle,
    mean_step_reward,
    score_motion,
    se2_power,
)
from snake_dqn.envs import RewardConfig, action_grid
from snake_dqn.robots import Swimmer, WheeledSnake, se2_compose

Q = np.pi / 8


def test_se2_power_is_repeated_composition():
    g = np.array([0.3, -0.2, 0.7])
    repeated = np.zeros(3)
    for _ in range(5):
        repeated = se2_compose(repeated, g)
    np.testing.assert_allclose(se2_power(g, 5), repeated, atol=1e-12)
    np.testing.assert_allclose(se2_power(np.array([0.3, -0.2, 0.0]), 5), [1.5, -1.0, 0.0])


def test_find_cycle_on_a_rollout_that_settles():
    loop = [[0, 0], [1, 0], [1, 1], [0, 1]]
    alphas = np.array([[5, 5], [3, 2]] + loop * 6, dtype=float)
    actions = np.array([-1, 7] + [0, 1, 2, 3] * 6)
    start, period = find_cycle(alphas, actions)
    assert period == 4 and start == 2
    assert find_cycle(np.arange(20.0)[:, None] * [1, 1], np.zeros(20)) is None


def test_diamond_loops_geometry_and_directions():
    robot = Swimmer()
    diamond = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]) * Q  # from (-pi/2, 0): clockwise
    cw = cycle_geometry(robot, np.array([-np.pi / 2, 0.0]), diamond, 4.0)
    ccw = cycle_geometry(robot, np.array([-np.pi / 2, 0.0]), -diamond[::-1], 4.0)
    assert cw.direction == "cw" and ccw.direction == "ccw" and cw.period == 4
    assert cw.area == pytest.approx(-2 * (np.pi / 2) ** 2)
    # Eq. 6 is exact for rotation; the x estimate has the sign of the simulated motion.
    np.testing.assert_allclose(cw.motion[2], cw.stokes[2], atol=1e-10)
    assert np.sign(cw.stokes[0]) == -np.sign(ccw.stokes[0]) != 0
    back_and_forth = cycle_geometry(robot, np.zeros(2), np.array([[1, 1], [-1, -1]]) * Q, 4.0)
    assert back_and_forth.direction == "none"
    np.testing.assert_allclose(back_and_forth.motion, 0, atol=1e-12)
    with pytest.raises(ValueError, match="loop"):
        cycle_geometry(robot, np.zeros(2), np.array([[1, 1]]) * Q, 4.0)


@pytest.mark.parametrize(
    "robot,t_interval,task",
    [(Swimmer(), 4.0, "forward"), (Swimmer(), 4.0, "rotate_left"), (WheeledSnake(), 2.0, "backward")],
    ids=["swimmer-forward", "swimmer-rotate_left", "wheeled-backward"],
)
def test_best_gait_beats_every_closed_walk_up_to_five_actions(robot, t_interval, task):
    """Brute force, independent of the search: every action sequence of length <= 5 from every point of
    the joint lattice (steps of a_max t_interval from the lower limits), composed from robot.step's
    per-action motions; the closed ones can score no more than the best gait."""
    best, _ = best_gait(robot, task, t_interval)
    values = action_grid(2, Q, Q)
    reward = RewardConfig(task)
    duration = 400.0 if reward.rotation else 200.0
    axes = [np.arange(lo, hi + 1e-9, Q * t_interval) for lo, hi in robot.joint_limits]
    states = np.array(list(itertools.product(*axes)))
    step = robot.step(np.zeros(3), states[:, None, :], values[None, :, :], t_interval)
    motion = np.concatenate([step.pose[..., :2], step.dtheta[..., None]], axis=-1)
    key = {tuple(np.round(s, 9)): i for i, s in enumerate(states)}
    target = np.array([[key[tuple(np.round(a, 9))] for a in row] for row in step.alpha])
    top = -np.inf
    for length in range(1, 6):
        sequences = np.array(list(itertools.product(range(len(values)), repeat=length)))
        for first in range(len(states)):
            node = np.full(len(sequences), first)
            g = np.zeros((len(sequences), 3))
            for k in range(length):
                g = se2_compose(g, motion[node, sequences[:, k]])
                node = target[node, sequences[:, k]]
            closed = node == first
            top = max(
                top, score_motion(g[closed], reward, length * t_interval, duration).max(initial=-np.inf)
            )
    assert best.score >= top - 1e-12
    assert best.score > 0


def test_best_gait_symmetry_and_oscillations():
    robot = WheeledSnake()
    forward, oscillations = best_gait(robot, "forward", 2.0)
    backward, _ = best_gait(robot, "backward", 2.0)
    left, _ = best_gait(robot, "rotate_left", 2.0)
    right, _ = best_gait(robot, "rotate_right", 2.0)
    assert forward.score == pytest.approx(backward.score) and left.score == pytest.approx(right.score)
    np.testing.assert_allclose(left.motion[2], -right.motion[2])
    assert len(oscillations) > 0
    # A zero-displacement oscillation earns exactly c3 R_theta = 1 per step while theta stays in the band.
    reward = RewardConfig("forward")
    rewards = [mean_step_reward(robot, reward, o.start, o.velocities, 2.0, 200.0) for o in oscillations]
    assert max(rewards) == pytest.approx(1.0)
    assert mean_step_reward(robot, reward, forward.start, forward.velocities, 2.0, 200.0) > 1.0


def test_best_gait_refuses_a_search_too_large_to_finish(monkeypatch):
    import snake_dqn.analysis.gaits as gaits

    # a tenth of the default bound: the same refusal, after a tenth of its seconds of search
    monkeypatch.setattr(gaits, "MAX_SEARCH_PATHS", gaits.MAX_SEARCH_PATHS // 10)
    with pytest.raises(
        ValueError, match="max_length=10 on a lattice of 81 joint states needs more than 200000"
    ):
        best_gait(Swimmer(), "forward", t_interval=1.0)
    small, _ = best_gait(Swimmer(), "forward", t_interval=1.0, max_length=4)
    assert small.score > 0 and len(small.actions) <= 4


def test_signed_area_is_the_shoelace_area_positive_counter_clockwise():
    from snake_dqn.robots.geometry import signed_area

    square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    assert signed_area(square) == pytest.approx(2.0)
    assert signed_area(square[::-1]) == pytest.approx(-2.0)
    triangle = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]])
    np.testing.assert_allclose(signed_area(np.stack([square, square[::-1]])), [2.0, -2.0])  # batched
    assert signed_area(triangle) == pytest.approx(6.0)
    assert signed_area(np.roll(triangle, 1, axis=0)) == pytest.approx(6.0)  # any starting vertex


def test_simple_cycles_finds_each_cycle_once_and_stops_a_search_too_large():
    from snake_dqn.analysis.gaits import simple_cycles

    # 3 states, 2 actions: action 0 goes round 0 -> 1 -> 2 -> 0, action 1 stays
    next_state = np.array([[1, 0], [2, 1], [0, 2]])
    found = sorted((start, tuple(actions)) for start, actions in simple_cycles(next_state, max_length=3))
    assert found == [(0, (0, 0, 0)), (0, (1,)), (1, (1,)), (2, (1,))]
    assert sorted(simple_cycles(next_state, max_length=2)) == [(0, [1]), (1, [1]), (2, [1])]
    with pytest.raises(ValueError, match="max_length=3 on a lattice of 3 joint states"):
        simple_cycles(next_state, max_length=3, max_paths=2)
