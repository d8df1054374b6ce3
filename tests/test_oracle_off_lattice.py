"""The off-lattice yardstick against a computation written without snake_dqn.analysis.oracle
(experiments/off_lattice_check.py): the reference from a random start is the discounted optimum of
the joint states reachable from it, and no higher than the most progress any action sequence makes."""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np
import pytest

from snake_dqn.analysis.oracle import PAPER_GAMMA, Yardstick, optimal_rollout
from snake_dqn.envs import SnakeEnv
from snake_dqn.run.config import compose_train_config, env_kwargs

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
import off_lattice_check  # noqa: E402


def _stick(pair: str) -> tuple[Yardstick, float]:
    cfg = compose_train_config([f"+ready={pair}"])
    duration = float(cfg.task.eval_duration)
    return Yardstick(env_kwargs(cfg), float(cfg.agent.gamma), duration), duration


def test_the_reachable_joint_states_are_the_start_shifted_by_whole_actions_or_pinned_at_a_limit():
    stick, _ = _stick("swimmer-backward")
    env = SnakeEnv(**stick.reference)
    start = stick.off_lattice_starts(1)[0]
    states, nxt, motion = off_lattice_check.reachable(env.robot, env.action_values, env.t_interval, start)
    step = env.t_interval * np.abs(env.action_values).max()  # pi/2: one action moves a joint this far
    lower, upper = env.robot.joint_limits[:, 0], env.robot.joint_limits[:, 1]
    for joint in range(env.robot.n_joints):
        for value in states[:, joint]:  # alpha0 + k step, or a limit + k step
            anchors = [start[joint], lower[joint], upper[joint]]
            assert min(abs((value - a) / step - round((value - a) / step)) for a in anchors) < 1e-9
    assert len(states) == 25 and nxt.shape == (25, 8) and motion.shape == (25, 8, 3)
    # from the start shape the search finds the package's lattice: 9 swimmer states
    assert len(off_lattice_check.reachable(env.robot, env.action_values, env.t_interval, np.zeros(2))[0]) == 9


@pytest.mark.parametrize("task", ["forward", "rotate_left"])
def test_the_hull_optimum_is_the_best_of_every_action_sequence(task):
    # three actions of the swimmer from a random start: all 8^3 sequences replayed through the env
    stick, _ = _stick(f"swimmer-{task}")
    start = stick.off_lattice_starts(1)[0]
    best, actions, replayed = off_lattice_check.independent_optimum(stick.reference, 12.0, start)
    brute = max(
        off_lattice_check.replay(stick.reference, start, seq) for seq in itertools.product(range(8), repeat=3)
    )
    assert len(actions) == 3 and replayed == pytest.approx(best, abs=1e-12)
    assert best == pytest.approx(brute, abs=1e-12)


@pytest.mark.parametrize(
    ("pair", "n"), [("swimmer-rotate_left", 2), ("wheeled-rotate_right", 2), ("swimmer-backward", 1)]
)
def test_the_off_lattice_reference_is_the_independent_discounted_optimum_and_below_the_most(pair, n):
    # robot_ready's starts (the first n): the reference the held-out runs were scored against
    stick, duration = _stick(pair)
    for start in stick.off_lattice_starts(n):
        package = stick.progress(optimal_rollout(stick.reference, duration, PAPER_GAMMA, start), 0)
        same = off_lattice_check.discounted_progress(stick.reference, duration, start, PAPER_GAMMA, 2048)
        most, _, replayed = off_lattice_check.independent_optimum(stick.reference, duration, start)
        assert package == pytest.approx(same, rel=1e-6)
        assert replayed == pytest.approx(most, rel=1e-12)  # the maximum is attained
        assert package <= most + 1e-9
