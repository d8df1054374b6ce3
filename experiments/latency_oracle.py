"""The most any policy can reach under a latency of k actions, per task (`make latency`'s ceiling).

    .venv/bin/python experiments/latency_oracle.py [--out results/latency/oracle.md]

For each of +experiment=reliable's eight jobs, the optimal policy of the delay MDP
(snake_dqn.analysis.oracle.delayed_optimal_action: Q* at the state the pending actions lead to) is
rolled out through the delayed env for the job's evaluation and scored, as a run is, against the
delay-free optimal policy over the same evaluation. It loses the k actions at the episode's start,
during which the pending slots hold the joints still; a learner with the pending actions observed
can reach it, one without them can not in general.
"""

from __future__ import annotations

from snake_dqn.analysis.oracle import Yardstick, delayed_optimal_rollout
from snake_dqn.common.files import table_command
from snake_dqn.run.config import compose_train_config, env_kwargs

PAIRS = [
    f"{r}-{t}" for r in ("wheeled", "swimmer") for t in ("forward", "backward", "rotate_left", "rotate_right")
]
LATENCIES = (1, 2)


def ceiling(pair: str, latency: int) -> tuple[float, int]:
    """The delay MDP's optimum as a fraction of the delay-free one, and the evaluation's actions."""
    cfg = compose_train_config([f"+pair={pair}"])
    duration = float(cfg.task.eval_duration)
    stick = Yardstick(env_kwargs(cfg), float(cfg.agent.gamma), duration)
    rollout = delayed_optimal_rollout(stick.reference, duration, latency)
    return stick.progress(rollout, 0) / stick.optimal_progress, len(rollout["t"]) - 1


def table() -> str:
    lines = [
        "| robot | task | actions in the evaluation | "
        + " | ".join(f"delay MDP's optimum, k = {k}" for k in LATENCIES)
        + " |",
        "|---|---|---:|" + "---:|" * len(LATENCIES),
    ]
    for pair in PAIRS:
        robot, task = pair.split("-", 1)
        cells = [ceiling(pair, k) for k in LATENCIES]
        lines.append(
            f"| {robot} | {task} | {cells[0][1]} | " + " | ".join(f"{f:.3f}" for f, _ in cells) + " |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    table_command(
        __doc__,
        lambda: (
            "# The delay MDP's optimum\n\n"
            "The delay MDP's optimal policy, as a fraction of the delay-free optimum over the same "
            "evaluation (experiments/latency_oracle.py):\n\n" + table()
        ),
    )


if __name__ == "__main__":
    main()
