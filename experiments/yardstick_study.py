"""What the optimal policy says about the learning problem (the evidence behind conf/variant/reliable.yaml).

    .venv/bin/python experiments/yardstick_study.py            # parts 1 and 2 (a few seconds)
    .venv/bin/python experiments/yardstick_study.py --fit      # also part 3 (a few minutes)

1. For discounts and reward weights a config might use: the fraction of the paper's optimum (gamma 0.99,
   Table 1's weights, §5.1's t_interval) that the optimal policy of the changed task reaches in the
   evaluation rollout. A learner can do no better than its own task's optimum.
2. The median action gap of Q* (best minus second-best action) as a share of Q*'s range: how precisely
   a network must fit Q* to rank the actions right.
3. Supervised regression of the 50/10 network (scaled inputs, Adam 1e-3, batch 8) onto Q* itself,
   16 seeds: the share of greedy policies at 0.9 of the optimum after 5,000 and 30,000 steps, an upper
   bound on what bootstrapped DQN can do with the same number of steps.
"""

from __future__ import annotations

import argparse

import numpy as np
import torch

from snake_dqn.analysis.oracle import Yardstick, optimal_q, optimal_rollout
from snake_dqn.dqn import Adam, FastQ, QNetwork
from snake_dqn.dqn.agent import input_scale
from snake_dqn.envs import SnakeVectorEnv
from snake_dqn.run.evaluation import greedy_rollout

TASKS = [
    (r, t) for r in ("wheeled", "swimmer") for t in ("forward", "backward", "rotate_left", "rotate_right")
]


def settings(robot: str, task: str) -> dict:
    return {
        "robot": robot,
        "task": task,
        "t_interval": 4.0 if robot == "swimmer" else 2.0,
        "robot_kwargs": {"link_length": 4.0 if robot == "swimmer" else 2.0},
    }


def duration(task: str) -> float:
    return 400.0 if task.startswith("rotate") else 200.0


def changed_task_optima() -> None:
    variants = [(0.99, 10.0, 1.0), (0.9, 10.0, 1.0), (0.9, 1.0, 1.0), (0.9, 1.0, 0.0), (0.95, 1.0, 0.0)]
    print("## 1. Fraction of the paper's optimum reached by the optimal policy of a changed task\n")
    print(
        "| robot | task | " + " | ".join(f"gamma {g}, c2 {c2:g}, c3 {c3:g}" for g, c2, c3 in variants) + " |"
    )
    print("|---|---|" + "---|" * len(variants))
    for robot, task in TASKS:
        base = settings(robot, task)
        stick = Yardstick(base, 0.99, duration(task))
        cells = []
        for gamma, c2, c3 in variants:
            rollout = optimal_rollout({**base, "c2": c2, "c3": c3}, duration(task), gamma)
            cells.append(f"{stick.fraction(stick.progress(rollout, 0)):.3f}")
        print(f"| {robot} | {task} | " + " | ".join(cells) + " |")


def action_gaps() -> None:
    print("\n## 2. Median action gap of Q* as a share of Q*'s range\n")
    print("| robot | task | gamma 0.99, Table 1 | gamma 0.9, c2 1, c3 0 |")
    print("|---|---|---|---|")
    for robot, task in TASKS:
        shares = []
        for gamma, extra in ((0.99, {}), (0.9, {"c2": 1.0, "c3": 0.0})):
            q = optimal_q({**settings(robot, task), **extra}, gamma).q
            top = np.sort(q, axis=-1)
            shares.append(np.median(top[..., -1] - top[..., -2]) / (q.max() - q.min()))
        print(f"| {robot} | {task} | {shares[0]:.2%} | {shares[1]:.2%} |")


def supervised_fit(robot: str, task: str, steps: int, n_seeds: int = 16, batch: int = 8) -> np.ndarray:
    """Fractions of the optimum reached by greedy policies of networks regressed onto Q* (gamma 0.99)."""
    kwargs = settings(robot, task)
    oracle = optimal_q(kwargs, 0.99)
    env = SnakeVectorEnv(1, **kwargs)
    scale = 1.0 / np.abs(oracle.q).max()
    network = QNetwork(
        3, torch.as_tensor(env.action_values), (50, 10), list(range(n_seeds)), input_scale(env, np.pi / 8)
    )
    fast = FastQ(network)
    optimizer = Adam(fast.flat, 1e-3)
    rng = np.random.default_rng(0)
    n = len(oracle.thetas)
    for _ in range(steps):
        s = rng.integers(0, len(oracle.states), (n_seeds, batch))
        theta = rng.uniform(-np.pi, np.pi, (n_seeds, batch))
        a = rng.integers(0, 8, (n_seeds, batch))
        target = oracle.q[s, np.round((theta + np.pi) / (2 * np.pi) * n).astype(int) % n, a] * scale
        obs = np.concatenate([oracle.states[s], theta[..., None]], axis=-1).astype(np.float32)
        q, inputs = fast.forward(fast.state_action(obs, a))
        optimizer.step(fast.backward(inputs, -2.0 * (target - q) / batch))
    stick = Yardstick(kwargs, 0.99, duration(task))
    rollout = greedy_rollout(fast, kwargs, duration(task))
    return np.array([stick.fraction(stick.progress(rollout, k)) for k in range(n_seeds)])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fit", action="store_true", help="also run part 3 (supervised regression onto Q*)")
    args = parser.parse_args()
    changed_task_optima()
    action_gaps()
    if args.fit:
        print("\n## 3. Supervised regression onto Q* (swimmer forward, gamma 0.99, 16 seeds)\n")
        print("| Adam steps (batch 8) | seeds at >= 0.9 | median fraction |")
        print("|---|---|---|")
        for steps in (5000, 30000):
            fractions = supervised_fit("swimmer", "forward", steps)
            print(f"| {steps} | {(fractions >= 0.9).sum()}/16 | {np.median(fractions):.3f} |")


if __name__ == "__main__":
    main()
