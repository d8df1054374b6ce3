"""The learning page's two ablation tables from a study snapshot (aggregate.csv, cells.csv).

    python experiments/ablation_tables.py docs/results/ablation

Prints the over-all table (every configuration, best IQM first) and the per-task table (seeds at 0.9
of the optimum and the median, for Table 1, the released code, the single changes that move anything
and `reliable` with each of its changes taken back), as the docs page shows them.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

TASKS = [
    (r, t) for r in ("wheeled", "swimmer") for t in ("forward", "backward", "rotate_left", "rotate_right")
]
PER_TASK = [
    "table1", "table1_tuned", "released_code", "replay_ratio4", "reward_scale", "lr_1e-3", "gamma_0.9",
    "c2_1", "c3_0", "reliable", "reliable_no_gamma", "reliable_no_c2", "reliable_no_c3",
    "reliable_no_big_memory", "reliable_no_scaling", "reliable_no_adam", "reliable_no_reward_scale",
    "reliable_no_double", "reliable_no_big_batch", "reliable_no_replay_ratio",
]  # fmt: skip


def overall(study: Path) -> list[str]:
    lines = [
        "| config | tasks | runs | IQM [95% CI] | share >= 0.9 | worst task's share "
        "| tasks meeting the goal |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in csv.DictReader((study / "aggregate.csv").open()):
        ci = f"{float(r['iqm']):.2f} [{float(r['ci_low']):.2f}, {float(r['ci_high']):.2f}]"
        lines.append(
            f"| {r['tag']} | {r['tasks']} | {r['runs']} | {ci} | {float(r['share_success']):.2f} | "
            f"{float(r['worst_task_share']):.2f} | {r['goal_tasks']} |"
        )
    return lines


def per_task(study: Path) -> list[str]:
    cells = {(r["tag"], r["robot"], r["task"]): r for r in csv.DictReader((study / "cells.csv").open())}
    lines = ["| config | " + " | ".join(f"{r} {t}" for r, t in TASKS) + " |", "|---" * (len(TASKS) + 1) + "|"]
    for tag in PER_TASK:
        row = []
        for robot, task in TASKS:
            c = cells.get((tag, robot, task))
            if c is None or not int(c["n_seeds"]):
                row.append("-")
                continue
            n = int(c["n_seeds"])
            row.append(f"{round(float(c['share_success']) * n)}/{n} ({float(c['median']):.2f})")
        if any(x != "-" for x in row):
            lines.append(f"| {tag} | " + " | ".join(row) + " |")
    return lines


if __name__ == "__main__":
    study = Path(sys.argv[1] if len(sys.argv) > 1 else "docs/results/ablation")
    print("\n".join(overall(study)))
    print()
    print("\n".join(per_task(study)))
