"""The learned gaits of a sweep drawn: for every job its best seed's joint angles and the robot along
its evaluation rollout (any number of links), beside that seed's fraction of the optimal policy.

    python -m snake_dqn.report gaits --runs results/nlink/runs --out results/nlink
"""

from __future__ import annotations

from pathlib import Path

from ..common.tables import markdown_table, write_markdown
from .jobs import load_job

HEADER = ["job", "links", "task", "seeds", "best seed", "its fraction of the optimal policy"]


def _jobs(runs: Path) -> list:
    """Every finished job under `runs` (any depth), in path order."""
    jobs = [load_job(p.parent.parent) for p in sorted(Path(runs).glob("**/.hydra/config.yaml"))]
    return [j for j in jobs if not j.failed]


def gaits_report(runs: Path, out: Path) -> Path:
    from . import figures

    jobs = _jobs(runs)
    if not jobs:
        raise SystemExit(f"no finished jobs under {runs}")
    panels, rows = [], []
    for job in jobs:
        best = max(job.seeds, key=lambda s: s.metrics["eval"]["fraction_of_optimal"])
        fraction = best.metrics["eval"]["fraction_of_optimal"]
        robot = job.env().robot
        name = job.path.relative_to(runs).as_posix()
        title = f"{robot.n_links} links, {job.cfg.task.name} (seed {best.seed}, {fraction:.2f})"
        panels.append((title, robot, best.rollout))
        rows.append([name, robot.n_links, job.cfg.task.name, len(job.seeds), best.seed, fraction])
    out.mkdir(parents=True, exist_ok=True)
    made = figures.body_gaits(panels, out / "gaits")
    text = [
        "# Learned gaits",
        "",
        f"Runs: `{runs}`. Per job its best seed (by the evaluation's fraction of the optimal policy's",
        "displacement); the figure draws its joint angles over the first 16 actions and the robot along",
        "the whole evaluation rollout (later poses darker).",
        "",
        markdown_table(HEADER, rows),
        "",
        f"Figure: `{made[0].name}`",
    ]
    return write_markdown(out / "gaits.md", text)
