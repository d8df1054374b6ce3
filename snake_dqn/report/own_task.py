"""A configuration that changes the task (t_interval, reward weights, discount) is still scored
against the paper's optimum; this report adds what its own task allows, so a reader can tell a
learner that fails from a task whose best gait is slow.

    python -m snake_dqn.report own --runs results/released_code/runs --out results/released_code

Per (tag, robot, task): the optimal policy of the run's own MDP (its t_interval, weights and gamma,
the same evaluation rollout) as a fraction of the paper's optimum, and the seeds that reach 0.9 of
that own optimum (score / own >= 0.9).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from ..analysis.oracle import Yardstick, optimal_rollout
from ..common.statistics import SUCCESS, TASK_ORDER
from ..common.tables import markdown_table, write_markdown
from ..run.config import env_kwargs
from .study import load_cells


def own_optimum(cfg) -> float:
    """The run's own task's optimal evaluation progress as a fraction of the paper's task's (the
    yardstick every run is scored by)."""
    kwargs, duration, gamma = env_kwargs(cfg), float(cfg.task.eval_duration), float(cfg.agent.gamma)
    yardstick = Yardstick(kwargs, gamma, duration)
    return yardstick.fraction(yardstick.progress(optimal_rollout(kwargs, duration, gamma), 0))


def _configs(runs: Path) -> dict[tuple, object]:
    """One job's config per (tag, robot, task)."""
    configs = {}
    for path in sorted(Path(runs).glob("**/.hydra/config.yaml")):
        cfg = OmegaConf.load(path)
        key = (str(cfg.get("tag") or path.parent.parent.name), str(cfg.robot.name), str(cfg.task.name))
        configs.setdefault(key, cfg)
    return configs


HEADER = [
    "config",
    "robot",
    "task",
    "seeds",
    "median fraction of the paper's optimum",
    "own task's optimum, as a fraction of the paper's",
    "seeds at 0.9 of the own optimum",
]


def own_task_rows(runs: Path) -> list[list]:
    cells, _ = load_cells(runs)
    configs = _configs(runs)
    order = {pair: i for i, pair in enumerate(TASK_ORDER)}
    rows = []
    for key in sorted(cells, key=lambda k: (k[0], order.get(k[1:], len(order)))):
        cell = cells[key]
        if not cell.scores:
            continue
        own = own_optimum(configs[key])
        scores = np.asarray(cell.scores)
        reached = int(np.sum(scores >= SUCCESS * own)) if own > 0 else 0
        rows.append([*key, len(scores), float(np.median(scores)), own, f"{reached}/{len(scores)}"])
    return rows


def own_task_report(runs: Path, out: Path) -> Path:
    rows = own_task_rows(runs)
    out.mkdir(parents=True, exist_ok=True)
    text = ["# Each configuration against its own task's optimum", "", __doc__.split("\n\n", 2)[2].strip()]
    text += [
        "",
        f"`python -m snake_dqn.report own --runs {runs} --out {out}`",
        "",
        markdown_table(HEADER, rows),
    ]
    return write_markdown(out / "own_task.md", text)
