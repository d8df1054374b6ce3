"""The t_interval study (§5.2, Fig. 5): how fast swimmer forward learns against the seconds per action.

python -m snake_dqn.report tinterval --runs results/tinterval/runs --out results/tinterval
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..common.files import write_csv
from ..common.statistics import mean_ci
from ..common.tables import fmt, markdown_table, write_markdown
from .analysis import progress_of
from .jobs import load_jobs

HEADER = [
    "t_interval (s)",
    "seeds reaching 90% of the best run",
    "median iterations to it",
    "per seed",
    "final dx mean",
    "95% CI ±",
    "final fraction of the optimal policy >= 0.9",
    "job wall time (s)",
]


def _row(job, reward, target: float) -> list:
    reached = [
        next((e["iteration"] for e in run.metrics["eval_history"] if progress_of(reward, e) >= target), None)
        for run in job.seeds
    ]
    hits = [r for r in reached if r is not None]
    mean, half = mean_ci([progress_of(reward, s.metrics["eval"]) for s in job.seeds])
    return [
        job.cfg.robot.t_interval,
        f"{len(hits)}/{len(reached)}",
        int(np.median(hits)) if hits else None,
        ", ".join(fmt(r) for r in reached),
        mean,
        half,
        f"{sum(s.metrics['eval']['fraction_of_optimal'] >= 0.9 for s in job.seeds)}/{len(job.seeds)}",
        job.seeds[0].metrics["wall_seconds"],
    ]


def tinterval_report(runs: Path, out: Path) -> Path:
    from . import figures

    jobs = sorted((j for j in load_jobs(runs) if not j.failed), key=lambda j: j.cfg.robot.t_interval)
    if not jobs:
        raise SystemExit(f"no finished jobs in {runs}")
    reward = jobs[0].env().reward_fn
    best_any = max(progress_of(reward, e) for j in jobs for s in j.seeds for e in s.metrics["eval_history"])
    target = 0.9 * best_any
    rows, curves = [], {}
    for job in jobs:
        rows.append(_row(job, reward, target))
        iterations = np.array([e["iteration"] for e in job.seeds[0].metrics["eval_history"]])
        values = np.array([[progress_of(reward, e) for e in s.metrics["eval_history"]] for s in job.seeds])
        curves[f"t_interval = {job.cfg.robot.t_interval:g} s"] = (iterations, values)
    out.mkdir(parents=True, exist_ok=True)
    made = figures.learning_curves(
        curves,
        target,
        "evaluation dx over 200 s",
        out / "tinterval_curves",
        "swimmer forward: learning speed against t_interval",
    )
    text = [
        "# t_interval study (§5.2, Fig. 5)",
        "",
        f"Runs: `{runs}`. Best evaluation displacement any run reached: {best_any:.4g}; target 90% of it = "
        f"{target:.4g}. Iterations: the first periodic evaluation at or above the target.",
        "",
        'Two measures stand side by side here. "Seeds reaching 90% of the best run" is the paper\'s '
        "Fig. 5 measure: relative to the best displacement any run of this study reached, at any "
        'evaluation. "Final fraction of the optimal policy >= 0.9" is the success measure of the '
        "rest of the package (train.log, metrics.json's eval.fraction_of_optimal, the study tables): "
        "the final evaluation against the optimal policy of the task. The first is looser, so it "
        "counts more seeds.",
        "",
        markdown_table(HEADER, rows),
        "",
        f"Figure: `{made[0].name}`",
    ]
    write_markdown(out / "tinterval.md", text)
    write_csv(out / "tinterval.csv", HEADER, rows)
    return out / "tinterval.md"
