"""One configuration in every condition a robot meets: the table of `make robot-ready`.

Each task's trained runs (one job per task, many seeds) are scored, per seed, in each condition,
every fraction against the optimal policy of the exact robot without latency from the same start:

- the start shape: the final evaluation (`eval.fraction_of_optimal`);
- every lattice start: the seed's worst start of the lattice (`eval.fraction_all_starts_min`);
- every start on and off the lattice: the worse of that and `eval.fraction_off_lattice_min` (the
  run's `eval_off_lattice_starts` random starts);
- latency k: the final evaluation at k actions of latency (`eval.fraction_by_latency`);
- the randomised robot: `python -m snake_dqn.evaluate run_dir=JOB robot=randomized`'s
  `eval_<duration>s_randomized/metrics.json` in each seed's folder;
- within 1,000 actions: the final evaluation of a run that stopped at 1,000 (`--short`, a sweep of
  the same configuration with `agent.episodes=2`), not a point of a longer run's curve.

A cell is the share of seeds at 0.9 or more, the median seed and the worst seed; a condition the
runs did not measure is "-". The goal in each: at least 90% of seeds at 0.9.

    python -m snake_dqn.report conditions --runs results/robot_ready/runs \\
        --short results/robot_ready/runs_1000 --out results/robot_ready
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from ..common.statistics import SUCCESS, TASK_ORDER
from ..common.tables import markdown_table, write_dict_csv, write_markdown
from .study import every_start_min

GOAL_SHARE = 0.9  #: the share of seeds at 0.9 each condition asks for

#: (column, what it reads from the "eval" of a seed's final metrics.json; None: not measured)
CONDITIONS = (
    ("start shape", lambda e: e.get("fraction_of_optimal")),
    ("every lattice start", lambda e: e.get("fraction_all_starts_min")),
    ("every start, on and off the lattice", every_start_min),
    ("latency 1", lambda e: (e.get("fraction_by_latency") or {}).get("1")),
    ("latency 2", lambda e: (e.get("fraction_by_latency") or {}).get("2")),
)
RANDOMIZED, SHORT = "randomised robot", "within 1,000 actions (a 1,000-action run)"
COLUMNS = [name for name, _ in CONDITIONS] + [RANDOMIZED, SHORT]


#: the folder of `python -m snake_dqn.evaluate`'s result in a condition, in each seed's folder: the
#: randomised robot, and a latency a run did not score itself (a run trained without one, delay-unaware)
EVALUATED = {"latency 1": "_latency1", "latency 2": "_latency2", RANDOMIZED: "_randomized"}


def _evaluated(folder: Path, duration: float, suffix: str | None) -> float | None:
    """fraction_of_optimal of the evaluation at the task's own duration in
    folder/eval_<duration>s<suffix>/ (evaluate's folder for that condition), None without one."""
    if suffix is None:
        return None
    metrics = _read(folder / f"eval_{duration:g}s{suffix}" / "metrics.json")
    value = None if metrics is None else metrics.get("fraction_of_optimal")
    return None if value is None else float(value)


def _jobs(runs: Path) -> dict[tuple[str, str, str], Path]:
    """(tag, robot, task) -> its job's folder, for every job under `runs` (at any depth)."""
    jobs = {}
    for config_path in sorted(Path(runs).glob("**/.hydra/config.yaml")):
        cfg = OmegaConf.load(config_path)
        job = config_path.parent.parent
        jobs[(str(cfg.get("tag") or job.name), str(cfg.robot.name), str(cfg.task.name))] = job
    return jobs


def _seed_dirs(job: Path) -> list[Path]:
    return sorted((p for p in job.glob("seed_*") if p.is_dir()), key=lambda p: int(p.name[5:])) or [job]


def _read(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def seed_scores(job: Path, short_job: Path | None) -> tuple[dict[str, list], list[str]]:
    """Each column's per-seed fractions for one task, and what was left out: a seed without a
    readable metrics.json, or a condition some of the job's seeds were scored in and others not."""
    scores: dict[str, list] = {name: [] for name in COLUMNS}
    problems = []
    duration = float(OmegaConf.load(job / ".hydra" / "config.yaml").task.eval_duration)
    seeds = 0
    for folder in _seed_dirs(job):
        metrics = _read(folder / "metrics.json")
        if metrics is None:
            problems.append(f"{folder}: no readable metrics.json")
            continue
        seeds += 1
        for name, read in CONDITIONS:
            value = read(metrics.get("eval") or {})
            if value is None:  # scored afterwards: python -m snake_dqn.evaluate in that condition
                value = _evaluated(folder, duration, EVALUATED.get(name))
            if value is not None:
                scores[name].append(float(value))
        value = _evaluated(folder, duration, EVALUATED[RANDOMIZED])
        if value is not None:
            scores[RANDOMIZED].append(value)
    if short_job is not None:
        for folder in _seed_dirs(short_job):
            metrics = _read(folder / "metrics.json")
            value = None if metrics is None else (metrics.get("eval") or {}).get("fraction_of_optimal")
            if value is None:
                problems.append(f"{folder}: no readable metrics.json with eval.fraction_of_optimal")
            else:
                scores[SHORT].append(float(value))
    for name in COLUMNS[:-1]:
        if 0 < len(scores[name]) < seeds:
            problems.append(f"{job}: {name}: {seeds - len(scores[name])} of {seeds} seeds not scored")
    return scores, problems


def cell_summary(values: list[float]) -> dict:
    """The share of seeds at 0.9, the median, the worst and the count (nan when none)."""
    if not values:
        return {"seeds": 0, "share": math.nan, "median": math.nan, "worst": math.nan}
    v = np.asarray(values, dtype=float)
    return {
        "seeds": len(v),
        "share": float(np.mean(v >= SUCCESS)),
        "median": float(np.median(v)),
        "worst": float(v.min()),
    }


def _cell_text(s: dict, seeds: int) -> str:
    """share / median / worst, the share in bold where it meets the goal, and the count of seeds
    where it is not the task's (`seeds`)."""
    if not s["seeds"]:
        return "-"
    met = "**" if s["share"] >= GOAL_SHARE else ""
    count = f" ({s['seeds']} seeds)" if s["seeds"] != seeds else ""
    return f"{met}{s['share']:.2f}{met} / {s['median']:.2f} / {s['worst']:.2f}{count}"


def conditions_report(runs: Path, out: Path, short: Path | None = None, title: str | None = None):
    """Write conditions.md and conditions.csv into `out`; returns (path, problems)."""
    jobs = _jobs(runs)
    short_jobs = _jobs(short) if short is not None else {}
    if not jobs:
        raise ValueError(f"--runs {runs} holds no job (no .hydra/config.yaml under it)")
    rank = {key: i for i, key in enumerate(TASK_ORDER)}
    order = sorted(jobs, key=lambda key: (key[0], rank.get(key[1:], len(rank)), key[1:]))
    tags = {key[0] for key in order}
    rows, csv_rows, problems = [], [], []
    met, measured = dict.fromkeys(COLUMNS, 0), dict.fromkeys(COLUMNS, 0)
    for tag, robot, task in order:
        scores, left_out = seed_scores(jobs[(tag, robot, task)], short_jobs.get((tag, robot, task)))
        problems += left_out
        summaries = {name: cell_summary(scores[name]) for name in COLUMNS}
        label = f"{robot} {task}" if len(tags) == 1 else f"{tag}: {robot} {task}"
        seeds = summaries[COLUMNS[0]]["seeds"]
        rows.append([label, *(_cell_text(summaries[name], seeds) for name in COLUMNS)])
        for name, s in summaries.items():
            measured[name] += int(s["seeds"] > 0)
            met[name] += int(s["seeds"] > 0 and s["share"] >= GOAL_SHARE)
            csv_rows.append({"tag": tag, "robot": robot, "task": task, "condition": name, **s})
    counts = [f"{met[n]} of {measured[n]}" if measured[n] else "-" for n in COLUMNS]
    rows.append(["tasks meeting the goal" if len(tags) == 1 else "jobs meeting the goal", *counts])
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_dict_csv(out / "conditions.csv", csv_rows)
    lines = [
        f"# {title or 'One configuration in every condition'}",
        "",
        f"Runs: `{runs}`" + (f"; the 1,000-action runs: `{short}`" if short is not None else "") + ".",
        "Each cell: the share of seeds at 0.9 or more of the optimal policy (in bold where it meets",
        "the goal of 90%) / the median seed / the worst seed. Every fraction is against the optimal",
        "policy of the exact robot without latency, from the same start; in the every-start columns",
        'a seed\'s value is its worst start. "-": not scored in that condition (python -m',
        "snake_dqn.evaluate run_dir=JOB task.latency=K or robot=randomized scores a job in one).",
        "",
        markdown_table(["task", *COLUMNS], rows),
    ]
    if problems:
        lines += ["", "## Left out", "", *(f"- {p}" for p in problems)]
    return write_markdown(out / "conditions.md", lines), problems
