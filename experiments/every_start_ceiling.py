"""How well the task a configuration trains on can do from every start, per task: the every-start
yardstick applied to that task's own optimal policy instead of a network.

    .venv/bin/python experiments/every_start_ceiling.py [--out results/reliable/every_start_ceiling.md]

For each of +experiment=reliable's eight jobs, the optimal policy of the job's own MDP (its gamma,
reward weights and t_interval: what a perfect learner of that config would converge to) is rolled
out greedily from every joint state of the lattice (theta 0) and scored, as a run's final evaluation
is (`Yardstick.every_start`), against the optimal policy of the paper's task from that same start.
Its smallest fraction is the most any seed of the config can reach from every start; a value below
0.9 means the goal cannot be met by learning better, only by changing the task the config trains on.
"""

from __future__ import annotations

import numpy as np

from snake_dqn.analysis.oracle import Yardstick, optimal_rollout
from snake_dqn.common.files import table_command
from snake_dqn.run.config import compose_train_config, env_kwargs

PAIRS = [
    f"{r}-{t}" for r in ("wheeled", "swimmer") for t in ("forward", "backward", "rotate_left", "rotate_right")
]


def own_optimum_every_start(pair: str) -> dict:
    """The pair's own optimal policy from every lattice start: min and mean fraction of the paper's
    optimum from the same start, and the worst start."""
    cfg = compose_train_config([f"+pair={pair}"])
    duration, gamma = float(cfg.task.eval_duration), float(cfg.agent.gamma)
    kwargs = env_kwargs(cfg)
    stick = Yardstick(kwargs, gamma, duration)
    result = stick.every_start(lambda start: optimal_rollout(kwargs, duration, gamma, start))
    worst = int(np.nanargmin(result["fractions"][0]))
    return {
        "min": float(result["min"][0]),
        "mean": float(result["mean"][0]),
        "worst_start": tuple(round(float(a), 3) for a in result["starts"][worst]),
        "starts": len(result["starts"]),
    }


def table() -> str:
    lines = [
        "| robot | task | starts | own optimum's worst start (fraction of the paper's optimum) "
        "| its mean over the starts | the worst start's joint angles |",
        "|---|---|---:|---:|---:|---|",
    ]
    for pair in PAIRS:
        robot, task = pair.split("-", 1)
        r = own_optimum_every_start(pair)
        angles = ", ".join(f"{a:.2f}" for a in r["worst_start"])
        lines.append(f"| {robot} | {task} | {r['starts']} | {r['min']:.3f} | {r['mean']:.3f} | ({angles}) |")
    return "\n".join(lines) + "\n"


def main() -> None:
    table_command(
        __doc__,
        lambda: (
            "# The configuration's own optimum from every start\n\n"
            "Each job's own optimal policy (its gamma, weights, t_interval) from every lattice start, "
            "against the paper's optimum from the same start (experiments/every_start_ceiling.py):\n\n"
            + table()
        ),
    )


if __name__ == "__main__":
    main()
