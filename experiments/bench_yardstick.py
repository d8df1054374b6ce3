"""Time the yardstick's solve (`snake_dqn.analysis.oracle.solve`) started from coarser theta grids
against the same policy iteration on the full grid alone, side by side, on the eight tasks the
yardstick measures against (the paper's: §5.1's t_interval, 2 s wheeled and 4 s swimmer, and Table
1's reward weights) at two discounts, 0.9 and 0.99: sixteen solves. Every figure printed is
measured in this run: CPU seconds per solve (the best of `--repeats`), their ratio, and the largest
difference between the two Q* tables (the same MDP's optimum: it should be at rounding level).

    python experiments/bench_yardstick.py [--repeats N]
"""

from __future__ import annotations

import argparse
import platform
import time
from functools import partial

import numpy as np

from snake_dqn.analysis.gaits import lattice
from snake_dqn.analysis.oracle import reference_kwargs, solve
from snake_dqn.envs import SnakeEnv

TASKS = ("forward", "backward", "rotate_left", "rotate_right")


def best_time(function, repeats: int):
    """The smallest CPU time of `repeats` calls, and the last call's result."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        result = function()
        times.append(time.process_time() - start)
    return min(times), result


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="calls per method and task; the best is kept")
    args = parser.parse_args(argv)
    print(f"# yardstick solve, {platform.processor() or platform.machine()}, best of {args.repeats}\n")
    print("| robot | task | gamma | grid alone (CPU s) | from coarser grids (CPU s) | speed-up | max dQ* |")
    print("|---|---|---:|---:|---:|---:|---:|")
    totals = np.zeros(2)
    for robot in ("wheeled", "swimmer"):
        for task in TASKS:
            env = SnakeEnv(**reference_kwargs({"robot": robot, "task": task}))
            start = env.robot.start_shape()
            _, next_state, motion = lattice(env.robot, env.action_values, env.t_interval, start)
            for gamma in (0.9, 0.99):
                task_solve = partial(solve, next_state, motion, env.reward_fn, gamma)
                alone, (_, q_alone) = best_time(partial(task_solve, coarse_steps=()), args.repeats)
                coarse, (_, q_coarse) = best_time(task_solve, args.repeats)
                totals += alone, coarse
                difference = np.abs(q_alone - q_coarse).max()
                row = f"| {robot} | {task} | {gamma} | {alone:.3f} | {coarse:.3f} | {alone / coarse:.1f}x"
                print(f"{row} | {difference:.1e} |")
    alone, coarse = totals
    print(f"\nall 16 solves: {alone:.2f} s alone, {coarse:.2f} s from coarser grids ({alone / coarse:.1f}x)")


if __name__ == "__main__":
    main()
