"""Learning statistics over seeds, as Agarwal et al. (2021, "Deep RL at the Edge of the Statistical
Precipice") advise: per configuration and task the interquartile mean (IQM) of the score with a
bootstrap 95% CI, the median and the share of seeds that succeed; over the eight tasks the IQM with a
stratified bootstrap (seeds resampled within each task), a performance profile and learning curves.

The score of a seed is its evaluation displacement as a fraction of the optimal policy's
(`metrics.json`'s eval.fraction_of_optimal, snake_dqn/analysis/oracle.py); a seed succeeds at >= 0.9.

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

from ..common.files import write_json
from ..common.statistics import SUCCESS, TASK_ORDER, bootstrap_iqm, iqm
from ..common.tables import fmt_fixed, markdown_table, write_dict_csv, write_markdown

#: The reliable config's goal: on every task >= 90% of seeds succeed and the median is >= 0.95.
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
    #: per seed, the smallest fraction over every start of the lattice (runs that measured it)
    all_starts: list[float] = field(default_factory=list)
    #: per seed, the smallest fraction over the lattice's starts and the random ones off it
    #: (runs with eval_off_lattice_starts)
    every_start: list[float] = field(default_factory=list)


def every_start_min(evaluation: dict) -> float | None:
    """A seed's worst start on and off the lattice: the smaller of metrics.json's
    eval.fraction_all_starts_min and eval.fraction_off_lattice_min (None when either is missing)."""
    lows = [evaluation.get("fraction_all_starts_min"), evaluation.get("fraction_off_lattice_min")]
    return None if None in lows else float(min(lows))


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
            if "fraction_all_starts_min" in metrics["eval"]:
                low = metrics["eval"]["fraction_all_starts_min"]
                cell.all_starts.append(math.nan if low is None else float(low))
            if "fraction_off_lattice_min" in metrics["eval"]:
                low = every_start_min(metrics["eval"])
                cell.every_start.append(math.nan if low is None else low)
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


AGGREGATE_HEADER = [
    "config",
    "tasks",
    "runs",
    "IQM",
    "CI low",
    "CI high",
    "share >= 0.9",
    "worst task's share",
    "tasks meeting the goal",
]
AGGREGATE_KEYS = [
    "tag",
    "tasks",
    "runs",
    "iqm",
    "ci_low",
    "ci_high",
    "share_success",
    "worst_task_share",
    "goal_tasks",
]


def _table(header, rows) -> str:
    return markdown_table(header, rows, 2, cell=fmt_fixed)


def _per_task_cell(r: dict | None) -> str:
    if r is None:
        return "-"
    if not r["n_seeds"]:
        return "failed"
    ci = f"[{r['ci_low']:.2f}, {r['ci_high']:.2f}]"
    return f"{r['iqm']:.2f} {ci} / {r['share_success']:.2f} / {r['median']:.2f}"


def _seed_rows(cells: dict) -> list[dict]:
    return [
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


def _every_start_section(cells: dict, tags: list[str], present: list[tuple], shown: dict) -> list[str]:
    """The share of seeds at >= 0.9 of the optimum from every start of the lattice (each start against
    its own optimum), per task: only for runs that measured it (eval.fraction_all_starts_min)."""
    if not any(c.all_starts for c in cells.values()):
        return []

    def share(key, field_name: str) -> str:
        cell = cells.get(key)
        if cell is None or not getattr(cell, field_name):
            return "-"
        low = np.asarray(getattr(cell, field_name), dtype=float)
        return f"{np.mean(low >= SUCCESS):.2f} ({np.nanmedian(low):.2f})"

    header = ["config"] + [f"{r} {t}" for r, t in present]
    rows = [
        [shown[tag]] + [share((tag, robot, task), "all_starts") for robot, task in present] for tag in tags
    ]
    text = [
        "",
        "## From every start: share of seeds >= 0.9 from all lattice starts (median of their worst start)",
        "",
        markdown_table(header, rows),
    ]
    if any(c.every_start for c in cells.values()):
        rows = [
            [shown[tag]] + [share((tag, robot, task), "every_start") for robot, task in present]
            for tag in tags
        ]
        text += [
            "",
            "## From every start, on and off the lattice: "
            "share of seeds >= 0.9 (median of their worst start)",
            "",
            "Every start of the lattice and the run's random starts off it (eval_off_lattice_starts),",
            "each against the optimum of the lattice reachable from it.",
            "",
            markdown_table(header, rows),
        ]
    return text


def study_report(
    runs: Path, out: Path, title: str = "Ablation study", name: str = "study"
) -> tuple[Path, bool]:
    """Tables (markdown, CSV, JSON) and figures of every configuration under `runs`; the markdown is
    `<name>.md` (`report sweep` writes sweep.md). Returns its path and whether anything failed."""
    from .figures import performance_profile, study_curves, varying_labels

    cells, failures = load_cells(runs)
    if not cells:
        raise ValueError(f"no Hydra jobs (.hydra/config.yaml) under {runs}")
    rng = np.random.default_rng(0)
    tags = sorted({k[0] for k in cells}, key=lambda t: min(i for i, k in enumerate(cells) if k[0] == t))
    rows = [cell_row(cells[k], rng) for k in cells]
    by_tag = {t: [cells[k] for k in cells if k[0] == t] for t in tags}
    aggregates = sorted((aggregate_row(t, by_tag[t], rng) for t in tags), key=lambda r: -r["iqm"])
    out.mkdir(parents=True, exist_ok=True)
    write_dict_csv(out / "cells.csv", rows)
    write_dict_csv(out / "aggregate.csv", aggregates)
    write_dict_csv(out / "seeds.csv", _seed_rows(cells))
    write_json(out / "study.json", {"cells": rows, "aggregate": aggregates, "failures": failures})
    present = [rt for rt in TASK_ORDER if any((t, *rt) in cells for t in tags)]
    index = {(r["tag"], r["robot"], r["task"]): r for r in rows}
    shown = varying_labels(tags)  # a sweep's job by the overrides that vary, as in the figures' legends
    per_task = [
        [shown[agg["tag"]]]
        + [_per_task_cell(index.get((agg["tag"], robot, task))) for robot, task in present]
        for agg in aggregates
    ]
    overall = [[shown[r["tag"]]] + [r[k] for k in AGGREGATE_KEYS[1:]] for r in aggregates]
    text = [
        f"# {title}",
        "",
        f"Runs: `{runs}`. Score: the final greedy evaluation's displacement as a",
        "fraction of the optimal policy's (same start, duration and measure); success: >= 0.9.",
        "",
        "## Over all tasks (IQM with stratified-bootstrap 95% CI)",
        "",
        _table(AGGREGATE_HEADER, overall),
        "",
        "## Per task: IQM [95% CI] / share of seeds >= 0.9 / median",
        "",
        _table(["config"] + [f"{r} {t}" for r, t in present], per_task),
        "",
        f"Seeds per cell: {', '.join(map(str, sorted({r['n_seeds'] for r in rows})))}.",
    ]
    text += _every_start_section(cells, [a["tag"] for a in aggregates], present, shown)
    if failures:
        text += ["", "## Failed or skipped", ""] + [f"- {f}" for f in failures]
    figures = [
        performance_profile({t: [c.scores for c in by_tag[t]] for t in tags}, out / "performance_profile"),
        study_curves(by_tag, out / "learning_curves"),
    ]
    text += ["", "Figures: " + ", ".join(f"`{p.name}`" for p in figures if p is not None)]
    return write_markdown(out / f"{name}.md", text), bool(failures)
