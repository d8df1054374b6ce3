"""`python -m snake_dqn.report COMMAND --runs DIR --out DIR`, COMMAND one of table1, tinterval, grid, study,
sweep, efficiency, gaits, own, compare, conditions."""

from __future__ import annotations

import argparse
from pathlib import Path

from .conditions import conditions_report
from .efficiency import efficiency_report
from .engines import compare_report
from .gaits import gaits_report
from .grid import grid_report
from .jobs import load_jobs
from .own_task import own_task_report
from .study import study_report
from .table1 import table1_report
from .tinterval import tinterval_report


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m snake_dqn.report", description="Aggregate sweeps into the paper's table and figures."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    helps = {
        "study": "IQM, bootstrap CIs, success shares, profiles: any set of configs",
        "sweep": "any sweep: one row per job (its overrides, or its tag) x seed summary",
    }
    for name, title in (("study", "Ablation study"), ("sweep", "Sweep")):
        p = sub.add_parser(name, help=helps[name])
        p.add_argument("--runs", type=Path, required=True, help="a sweep directory (jobs at any depth)")
        p.add_argument("--out", type=Path, required=True, help="where to write tables and figures")
        p.add_argument("--title", default=title)
    for name, title in (
        ("gaits", "every job's best seed drawn: joint angles and the robot's body"),
        ("own", "each config against its own task's optimum (t_interval, weights, gamma as it trained)"),
        ("efficiency", "iterations to 0.9 per seed and the share of seeds at 0.9 at 500-5,000 iterations"),
    ):
        p = sub.add_parser(name, help=title)
        p.add_argument("--runs", type=Path, required=True, help="a sweep directory (jobs at any depth)")
        p.add_argument("--out", type=Path, required=True, help="where to write the table and the figure")
    p = sub.add_parser("compare", help="two configs cell by cell: shares, IQMs, Fisher's exact test")
    p.add_argument("--runs", type=Path, required=True, help="a sweep directory (jobs at any depth)")
    p.add_argument("--out", type=Path, required=True, help="where to write compare.md")
    p.add_argument("--a", required=True, help="the first config's tag")
    p.add_argument("--b", required=True, help="the second config's tag")
    p.add_argument("--name", default="compare", help="the output files' name (default: compare.md)")
    p = sub.add_parser("conditions", help="tasks x conditions: make robot-ready's table")
    p.add_argument("--runs", type=Path, required=True, help="the sweep of one job per task (any depth)")
    p.add_argument("--short", type=Path, default=None, help="the same configuration's 1,000-action runs")
    p.add_argument("--out", type=Path, required=True, help="where to write conditions.md and conditions.csv")
    p.add_argument("--title", default=None)
    for name in ("table1", "tinterval", "grid"):
        p = sub.add_parser(name)
        p.add_argument("--runs", type=Path, required=True, help="the multirun sweep directory")
        p.add_argument("--out", type=Path, required=True, help="where to write tables and figures")
        if name == "table1":
            p.add_argument(
                "--tinterval", type=Path, default=None, help="t_interval study runs (Fig. 5's gait)"
            )
    return parser


def main(argv: list[str] | None = None) -> None:
    args = _parser().parse_args(argv)
    if not args.runs.is_dir():
        raise SystemExit(f"--runs {args.runs} is not a directory")
    if args.command in ("study", "sweep", "efficiency"):
        if args.command == "efficiency":
            path, failed = efficiency_report(args.runs, args.out)
        else:
            path, failed = study_report(args.runs, args.out, args.title, name=args.command)
        print(f"wrote {path}")
        if failed:
            raise SystemExit(f"some jobs failed or were skipped: see {path}")
        return
    if args.command == "conditions":
        if args.short is not None and not args.short.is_dir():
            raise SystemExit(f"--short {args.short} is not a directory")
        try:
            path, problems = conditions_report(args.runs, args.out, args.short, args.title)
        except ValueError as error:
            raise SystemExit(f"error: {error}") from None
        print(f"wrote {path}")
        if problems:
            raise SystemExit(f"some seeds were left out: see {path}")
        return
    if args.command == "table1":
        path = table1_report(args.runs, args.out, args.tinterval)
    elif args.command == "gaits":
        path = gaits_report(args.runs, args.out)
    elif args.command == "compare":
        path = compare_report(args.runs, args.out, args.a, args.b, args.name)
    elif args.command == "own":
        path = own_task_report(args.runs, args.out)
    elif args.command == "tinterval":
        path = tinterval_report(args.runs, args.out)
    else:
        path = grid_report(args.runs, args.out)
    print(f"wrote {path}")
    if args.command == "table1" and any(
        job.failed or job.problems for job in load_jobs(args.runs) if job.cfg is not None
    ):
        raise SystemExit(f"some jobs or seeds failed or were left out: see {path}")
