"""Sample efficiency: how many iterations, each an action of the robot, a seed
needs to reach 0.9 of the optimal policy. Read off the evaluations made during training (the run's
`eval_every`; `+experiment=sample_efficient` evaluates every 50 iterations), per robot x task:

- each seed's iterations to 0.9: its first evaluation at >= 0.9 of the optimum (never: it did not);
- the share of seeds at >= 0.9 at 500, 1,000, 2,000 and 5,000 iterations (the evaluation made at
  that iteration; "-" where the runs did not evaluate there);
- the curve of that share against iterations.

    python -m snake_dqn.report efficiency --runs results/sample_efficient/runs --out results/sample_efficient

The goal: >= 90% of seeds at 0.9 within 1,000 iterations on every task.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..common.files import write_json
from ..common.statistics import SUCCESS, TASK_ORDER
from ..common.tables import markdown_table, write_dict_csv, write_markdown
from .study import Cell, load_cells

CHECKPOINTS = (500, 1000, 2000, 5000)  #: iterations at which the share of seeds is tabled
GOAL_ITERATIONS, GOAL_SHARE = 1000, 0.9  #: >= 90% of seeds at 0.9 within 1,000 iterations


def iterations_to(iterations: list[int], curve: list[float], level: float = SUCCESS) -> float:
    """The first evaluated iteration at which `curve` reaches `level`; inf if it never does."""
    for iteration, value in zip(iterations, curve):
        if value >= level:
            return float(iteration)
    return math.inf


def share_at(cell: Cell, iteration: int) -> float:
    """The share of the cell's seeds whose evaluation at `iteration` is >= 0.9; nan if the runs
    made no evaluation there."""
    if iteration not in cell.iterations:
        return math.nan
    at = cell.iterations.index(iteration)
    values = [curve[at] for curve in cell.curves if len(curve) > at]
    return float(np.mean(np.asarray(values) >= SUCCESS)) if values else math.nan


def cell_efficiency(cell: Cell) -> dict:
    """One robot x task of one config: iterations to 0.9 per seed, their median, the shares."""
    reached = [iterations_to(cell.iterations, curve) for curve in cell.curves]
    finite = [r for r in reached if math.isfinite(r)]
    row = {
        "tag": cell.tag,
        "robot": cell.robot,
        "task": cell.task,
        "n_seeds": len(reached),
        "median_iterations_to_0.9": float(np.median(reached)) if reached else math.nan,
        "never": len(reached) - len(finite),
        "evaluated_every": int(np.diff(cell.iterations).min()) if len(cell.iterations) > 1 else 0,
    }
    for checkpoint in CHECKPOINTS:
        row[f"share_at_{checkpoint}"] = share_at(cell, checkpoint)
    goal = row[f"share_at_{GOAL_ITERATIONS}"]
    row["goal"] = "-" if math.isnan(goal) else ("met" if goal >= GOAL_SHARE else "not met")
    return row


def _text(value) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return "-"
        return "never" if math.isinf(value) else f"{value:.2f}" if value <= 1 else f"{value:.0f}"
    return str(value)


def _ordered(cells: dict) -> list[Cell]:
    tags = list(dict.fromkeys(k[0] for k in cells))
    return [cells[(t, r, k)] for t in tags for r, k in TASK_ORDER if (t, r, k) in cells]


def efficiency_report(runs: Path, out: Path) -> tuple[Path, bool]:
    """efficiency.md, efficiency.csv, efficiency_seeds.csv, efficiency.json and the share curves.
    Returns the markdown's path and whether any job failed."""
    from .figures import share_curves

    cells, failures = load_cells(runs)
    if not cells:
        raise ValueError(f"no Hydra jobs (.hydra/config.yaml) under {runs}")
    ordered = _ordered(cells)
    rows = [cell_efficiency(c) for c in ordered if c.curves]
    seeds = [
        {
            "tag": c.tag,
            "robot": c.robot,
            "task": c.task,
            "seed": s,
            "iterations_to_0.9": iterations_to(c.iterations, v),
        }
        for c in ordered
        for s, v in zip(c.seeds, c.curves)
    ]
    out.mkdir(parents=True, exist_ok=True)
    write_dict_csv(out / "efficiency.csv", rows)
    write_dict_csv(out / "efficiency_seeds.csv", seeds)
    write_json(out / "efficiency.json", {"cells": rows, "failures": failures})
    header = ["config", "robot", "task", "seeds", "median iterations to 0.9", "never"]
    header += [f"share at {c:,}" for c in CHECKPOINTS] + [f"goal (>= 90% at {GOAL_ITERATIONS:,})"]
    keys = ["tag", "robot", "task", "n_seeds", "median_iterations_to_0.9", "never"]
    keys += [f"share_at_{c}" for c in CHECKPOINTS] + ["goal"]
    every = sorted({r["evaluated_every"] for r in rows})
    text = [
        "# Sample efficiency: iterations (robot actions) to 0.9 of the optimal policy",
        "",
        f"Runs: `{runs}`. From the evaluations during training (every {', '.join(map(str, every))}"
        " iterations); a seed's iterations to 0.9 is its first evaluation at >= 0.9 of the optimum.",
        "",
        markdown_table(header, [[_text(r[k]) for k in keys] for r in rows]),
        "",
        f"Tasks meeting the goal: {sum(r['goal'] == 'met' for r in rows)} of {len(rows)}.",
    ]
    if failures:
        text += ["", "## Failed or skipped", ""] + [f"- {f}" for f in failures]
    figure = share_curves(ordered, out / "efficiency_curves", SUCCESS, GOAL_ITERATIONS)
    if figure is not None:
        text += ["", f"Figure: `{figure.name}` (share of seeds at >= 0.9 against iterations, per task)."]
    return write_markdown(out / "efficiency.md", text), bool(failures)
