"""Reading a sweep: one Hydra job of a multirun is a directory with .hydra/config.yaml, and
metrics.json and rollout.csv per seed (seed_*/, or at the top for a one-seed job); a job without them
is failed, and a seed whose files do not read is left out with the file and the reason."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from ..envs import SnakeEnv
from ..run.config import env_kwargs


@dataclass
class SeedRun:
    seed: int
    metrics: dict
    rollout: dict[str, np.ndarray]


@dataclass
class Job:
    path: Path
    cfg: object | None
    seeds: list[SeedRun] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)  #: seeds left out: the file and why

    @property
    def failed(self) -> bool:
        return self.cfg is None or not self.seeds

    @property
    def error(self) -> str:
        path = self.path / "error.txt"
        return path.read_text().strip() if path.is_file() else "no metrics.json"

    def env(self) -> SnakeEnv:
        return SnakeEnv(**env_kwargs(self.cfg))


def read_rollout(path: Path) -> dict[str, np.ndarray]:
    with path.open() as f:
        rows = list(csv.DictReader(f))
    columns = {key: np.array([float(row[key]) for row in rows]) for key in rows[0]}
    joints = sorted(k for k in columns if k.startswith("alpha") and not k.startswith("alpha_dot"))
    return {
        "t": columns["t"],
        "x": columns["x"],
        "y": columns["y"],
        "theta": columns["theta"],
        "alpha": np.stack([columns[k] for k in joints], axis=1),
        "action": columns["action"].astype(int),
    }


def load_job(path: Path) -> Job:
    config = path / ".hydra" / "config.yaml"
    cfg = OmegaConf.load(config) if config.is_file() else None
    job = Job(path, cfg)
    seed_dirs = sorted(p for p in path.glob("seed_*") if p.is_dir())
    for directory in seed_dirs or [path]:
        metrics_path, rollout_path = directory / "metrics.json", directory / "rollout.csv"
        if not seed_dirs and not metrics_path.exists():
            break  # a one-seed job without results: the job itself failed (error.txt or killed)
        try:
            metrics = json.loads(metrics_path.read_text())
            rollout = read_rollout(rollout_path)
            job.seeds.append(SeedRun(metrics["seed"], metrics, rollout))
        except (OSError, ValueError, KeyError, IndexError) as error:
            job.problems.append(f"{directory}: left out, {type(error).__name__}: {error}")
    job.seeds.sort(key=lambda s: s.seed)
    return job


def load_jobs(runs: Path) -> list[Job]:
    """The jobs directly under `runs` (one multirun's sweep directory)."""
    return [load_job(p) for p in sorted(Path(runs).iterdir()) if p.is_dir() and (p / ".hydra").is_dir()]
