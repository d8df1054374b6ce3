"""Learning statistics over seeds, as Agarwal et al. (2021, "Deep RL at the Edge of the Statistical
Precipice") advise: per configuration and task the interquartile mean (IQM) of the score with a
bootstrap 95% CI, the median and the share of seeds that succeed; over the eight tasks the IQM with a
stratified bootstrap (seeds resampled within each task), a performance profile and learning curves.

The score of a seed is its evaluation displacement as a fraction of the optimal policy's
(`metrics.json`'s eval.fraction_of_optimal, snake_dqn/oracle.py); a seed succeeds at >= 0.9.

    python -m snake_dqn.report study --runs results/ablation/runs --out results/ablation

Jobs are grouped by their config's `tag` (conf/variant/), robot and task. A job that failed (error.txt,
or a seed without a readable metrics.json) is listed with the reason and the file; the others stay.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf
from scipy import stats

from .io import atomic_write, write_json

TASK_ORDER = [
    (robot, task)
    for robot in ("wheeled", "swimmer")
    for task in ("forward", "backward", "rotate_left", "rotate_right")
]
SUCCESS = 0.9  #: a seed succeeds when it reaches this fraction of the optimal policy's displacement
BOOTSTRAP = 2000  #: bootstrap resamples
#: The reliable config's goal (issue "Learning that works"): on every task >= 90% of seeds succeed
#: and the median is >= 0.95.
GOAL_SHARE, GOAL_MEDIAN = 0.9, 0.95


@dataclass
class Cell:
    """One configuration on one robot x task: its seeds' final scores and learning curves."""

    tag: str
    robot: str
    task: str
    seeds: list[int] = field(default_factory=list)
    scores: list[float] = field(default_factory=list)
    steady: list[float] = field(default_factory=list)
    curves: list[list[float]] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    wall_seconds: float = math.nan
    failures: list[str] = field(default_factory=list)


def iqm(values) -> float:
    values = np.asarray(values, dtype=float)
    return float(stats.trim_mean(values, 0.25)) if len(values) else math.nan


def bootstrap_iqm(groups: list[np.ndarray], rng: np.random.Generator, n: int = BOOTSTRAP):
    """95% CI of the IQM of the pooled groups, each group (task) resampled on its own (stratified)."""
    groups = [np.asarray(g, dtype=float) for g in groups if len(g)]
    if not groups:
        return math.nan, math.nan
    draws = np.empty(n)
    for i in range(n):
        pooled = np.concatenate([g[rng.integers(0, len(g), len(g))] for g in groups])
        draws[i] = stats.trim_mean(pooled, 0.25)
    low, high = np.percentile(draws, [2.5, 97.5])
    return float(low), float(high)


def _read_metrics(path: Path) -> tuple[dict | None, str | None]:
    try:
        return json.loads(path.read_text()), None
    except (OSError, ValueError) as error:
        return None, f"{path}: unreadable ({type(error).__name__}: {error})"


def load_cells(runs: Path) -> tuple[dict[tuple, Cell], list[str]]:
    """Every job under `runs` (any depth), grouped by (tag, robot, task)."""
    cells: dict[tuple, Cell] = {}
    failures = []
    for config_path in sorted(Path(runs).glob("**/.hydra/config.yaml")):
        job = config_path.parent.parent
        cfg = OmegaConf.load(config_path)
        tag = str(cfg.get("tag") or job.name)
        key = (tag, str(cfg.robot.name), str(cfg.task.name))
        cell = cells.setdefault(key, Cell(*key))
        error = job / "error.txt"
        if error.is_file():
            cell.failures.append(f"{job}: {error.read_text().strip()}")
            continue
        metric_paths = sorted(job.glob("seed_*/metrics.json")) or sorted(job.glob("metrics.json"))
        if not metric_paths:
            cell.failures.append(f"{job}: no metrics.json (unfinished or killed)")
            continue
        for path in metric_paths:
            metrics, why = _read_metrics(path)
            if metrics is None:
                cell.failures.append(why)
                continue
            cell.seeds.append(int(metrics["seed"]))
            cell.scores.append(float(metrics["eval"]["fraction_of_optimal"]))
            cell.steady.append(float(metrics["eval"].get("steady_fraction", math.nan)))
            history = metrics.get("eval_history", [])
            cell.iterations = [int(e["iteration"]) for e in history]
            cell.curves.append([float(e["fraction_of_optimal"]) for e in history])
            cell.wall_seconds = float(metrics["wall_seconds"])
    for cell in cells.values():
        failures += cell.failures
    return cells, failures


def cell_row(cell: Cell, rng) -> dict:
    scores = np.asarray(cell.scores, dtype=float)
    low, high = bootstrap_iqm([scores], rng)
    return {
        "tag": cell.tag,
        "robot": cell.robot,
        "task": cell.task,
        "n_seeds": len(scores),
        "iqm": iqm(scores),
        "ci_low": low,
        "ci_high": high,
        "median": float(np.median(scores)) if len(scores) else math.nan,
        "share_success": float(np.mean(scores >= SUCCESS)) if len(scores) else math.nan,
        "steady_iqm": iqm([s for s in cell.steady if math.isfinite(s)]),
        "wall_seconds": cell.wall_seconds,
        "failed": "; ".join(cell.failures),
    }


def aggregate_row(tag: str, cells: list[Cell], rng) -> dict:
    groups = [np.asarray(c.scores, dtype=float) for c in cells if c.scores]
    pooled = np.concatenate(groups) if groups else np.array([])
    low, high = bootstrap_iqm(groups, rng)
    shares = [float(np.mean(g >= SUCCESS)) for g in groups]
    return {
        "tag": tag,
        "tasks": len(groups),
        "runs": len(pooled),
        "iqm": iqm(pooled),
        "ci_low": low,
        "ci_high": high,
        "share_success": float(np.mean(pooled >= SUCCESS)) if len(pooled) else math.nan,
        "worst_task_share": min(shares) if shares else math.nan,
        "goal_tasks": int(
            sum(bool(np.mean(g >= SUCCESS) >= GOAL_SHARE and np.median(g) >= GOAL_MEDIAN) for g in groups)
        ),
    }


def _fmt(value, digits=2) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def _table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_fmt(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def _write_csv(path: Path, rows: list[dict]) -> None:
    import csv
    import io

    if not rows:
        return
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    atomic_write(path, lambda tmp: tmp.write_text(buffer.getvalue()))


def study_report(runs: Path, out: Path, title: str = "Ablation study") -> tuple[Path, bool]:
    """Tables (markdown, CSV, JSON) and figures of every configuration under `runs`. Returns the
    markdown's path and whether anything failed."""
    from .figures import performance_profile, study_curves

    cells, failures = load_cells(runs)
    if not cells:
        raise ValueError(f"no Hydra jobs (.hydra/config.yaml) under {runs}")
    rng = np.random.default_rng(0)
    tags = sorted({k[0] for k in cells}, key=lambda t: min(i for i, k in enumerate(cells) if k[0] == t))
    rows = [cell_row(cells[k], rng) for k in cells]
    by_tag = {t: [cells[k] for k in cells if k[0] == t] for t in tags}
    aggregates = sorted((aggregate_row(t, by_tag[t], rng) for t in tags), key=lambda r: -r["iqm"])
    seeds = [
        {
            "tag": c.tag,
            "robot": c.robot,
            "task": c.task,
            "seed": s,
            "fraction_of_optimal": f,
            "steady_fraction": st,
        }
        for c in cells.values()
        for s, f, st in zip(c.seeds, c.scores, c.steady)
    ]
    out.mkdir(parents=True, exist_ok=True)
    _write_csv(out / "cells.csv", rows)
    _write_csv(out / "aggregate.csv", aggregates)
    _write_csv(out / "seeds.csv", seeds)
    write_json(out / "study.json", {"cells": rows, "aggregate": aggregates, "failures": failures})
    present = [rt for rt in TASK_ORDER if any((t, *rt) in cells for t in tags)]
    text = [
        f"# {title}",
        "",
        f"Runs: `{runs}`. Score: the final greedy evaluation's displacement as a",
        "fraction of the optimal policy's (same start, duration and measure); success: >= 0.9.",
        "",
    ]
    text += ["## Over all tasks (IQM with stratified-bootstrap 95% CI)", ""]
    text.append(
        _table(
            [
                "config",
                "tasks",
                "runs",
                "IQM",
                "CI low",
                "CI high",
                "share >= 0.9",
                "worst task's share",
                "tasks meeting the goal",
            ],
            [
                [
                    r["tag"],
                    r["tasks"],
                    r["runs"],
                    r["iqm"],
                    r["ci_low"],
                    r["ci_high"],
                    r["share_success"],
                    r["worst_task_share"],
                    r["goal_tasks"],
                ]
                for r in aggregates
            ],
        )
    )
    text += ["", "## Per task: IQM [95% CI] / share of seeds >= 0.9 / median", ""]
    index = {(r["tag"], r["robot"], r["task"]): r for r in rows}
    body = []
    for agg in aggregates:
        line = [agg["tag"]]
        for robot, task in present:
            r = index.get((agg["tag"], robot, task))
            if r is None:
                line.append("-")
            elif not r["n_seeds"]:
                line.append("failed")
            else:
                line.append(
                    f"{r['iqm']:.2f} [{r['ci_low']:.2f}, {r['ci_high']:.2f}] / {r['share_success']:.2f}"
                    f" / {r['median']:.2f}"
                )
        body.append(line)
    text.append(_table(["config"] + [f"{r} {t}" for r, t in present], body))
    seeds_per_cell = sorted({r["n_seeds"] for r in rows})
    text += ["", f"Seeds per cell: {', '.join(map(str, seeds_per_cell))}."]
    if failures:
        text += ["", "## Failed or skipped", ""] + [f"- {f}" for f in failures]
    figures = [
        performance_profile({t: [c.scores for c in by_tag[t]] for t in tags}, out / "performance_profile"),
        study_curves(by_tag, out / "learning_curves"),
    ]
    text += ["", "Figures: " + ", ".join(f"`{p.name}`" for p in figures if p is not None)]
    atomic_write(out / "study.md", lambda tmp: tmp.write_text("\n".join(text) + "\n"))
    return out / "study.md", bool(failures)
