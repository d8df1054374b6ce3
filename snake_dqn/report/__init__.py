"""Aggregate sweeps into the paper's table and figures, one module per report:

    python -m snake_dqn.report table1 --runs results/table1/runs --tinterval results/tinterval/runs \
        --out results/table1                                             # table1.py
    python -m snake_dqn.report tinterval --runs results/tinterval/runs --out results/tinterval
    python -m snake_dqn.report grid --runs results/grid/runs --out results/grid           # grid.py
    python -m snake_dqn.report study --runs results/ablation/runs --out results/ablation  # study.py

Shared parts: jobs.py (reading a sweep), analysis.py (a job's seeds, loops and yardsticks),
statistics.py (Student-t means, IQM and bootstrap CIs), tables.py (markdown and CSV), figures.py.
A job directory is one Hydra job of a multirun (its .hydra/config.yaml, and metrics.json and
rollout.csv per seed); a job without them is reported as failed.
"""

from .cli import main
from .grid import grid_report
from .study import study_report
from .table1 import table1_report
from .tinterval import tinterval_report

__all__ = ["grid_report", "main", "study_report", "table1_report", "tinterval_report"]
