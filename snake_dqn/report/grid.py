"""A hyperparameter sweep ranked by mean evaluation progress over seeds (§4.4's grid).

python -m snake_dqn.report grid --runs results/grid/runs --out results/grid
"""

from __future__ import annotations

import math
from pathlib import Path

from ..common.files import write_csv, write_json
from ..common.statistics import mean_ci
from ..common.tables import fmt, markdown_table, write_markdown
from .analysis import progress_of
from .jobs import load_jobs

HEADER = ["rank", "overrides", "mean progress", "95% CI ±", "per seed"]


def grid_report(runs: Path, out: Path) -> Path:
    """Rank the jobs of a hyperparameter sweep by mean evaluation progress over seeds."""
    rows = []
    for job in load_jobs(runs):
        if job.failed:
            rows.append([job.path.name, None, None, f"failed: {job.error}"])
            continue
        reward = job.env().reward_fn
        values = [progress_of(reward, s.metrics["eval"]) for s in job.seeds]
        mean, half = mean_ci(values)
        rows.append([job.path.name, mean, half, ", ".join(fmt(v) for v in values)])
    rows.sort(key=lambda r: math.inf if r[1] is None else -r[1])  # failed jobs last
    ranked = [[i + 1, *row] for i, row in enumerate(rows)]
    out.mkdir(parents=True, exist_ok=True)
    text = [
        "# Hyperparameter grid (§4.4)",
        "",
        f"Runs: `{runs}`, ranked by mean evaluation displacement.",
        "",
        markdown_table(HEADER, ranked),
    ]
    write_markdown(out / "grid.md", text)
    write_csv(out / "grid.csv", HEADER, ranked)
    write_json(out / "grid.json", [dict(zip(HEADER, r)) for r in ranked])
    return out / "grid.md"
