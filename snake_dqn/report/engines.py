"""Two configurations side by side, cell by cell: each robot x task's share of seeds at 0.9 of the
optimal policy and IQM, with Fisher's exact test on the shares. The engines study's check that the
fast engine learns what the torch engine (the reference) learns:

    python -m snake_dqn.report compare --runs results/engines/runs --out results/engines \
        --a reliable --b reliable_torch
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy import stats

from ..common.files import write_json
from ..common.statistics import SUCCESS, TASK_ORDER, iqm
from ..common.tables import markdown_table, write_markdown
from .study import load_cells

HEADER = ["robot", "task", "seeds", "A share >= 0.9", "B share >= 0.9", "Fisher p", "A IQM", "B IQM"]


def compare_report(runs: Path, out: Path, a: str, b: str, name: str = "compare") -> Path:
    """<name>.md and <name>.json: configuration `a` against `b` on every task both ran."""
    cells, failures = load_cells(runs)
    rows = []
    for robot, task in TASK_ORDER:
        first, second = cells.get((a, robot, task)), cells.get((b, robot, task))
        if first is None or second is None or not first.scores or not second.scores:
            continue
        x, y = np.asarray(first.scores), np.asarray(second.scores)
        hits = [int((x >= SUCCESS).sum()), int((y >= SUCCESS).sum())]
        table = [[hits[0], len(x) - hits[0]], [hits[1], len(y) - hits[1]]]
        rows.append(
            {
                "robot": robot,
                "task": task,
                "seeds": f"{len(x)} / {len(y)}",
                "a_share": hits[0] / len(x),
                "b_share": hits[1] / len(y),
                "fisher_p": float(stats.fisher_exact(table)[1]),
                "a_iqm": iqm(x),
                "b_iqm": iqm(y),
            }
        )
    if not rows:
        raise SystemExit(f"no task has both {a!r} and {b!r} under {runs}")
    below = [r for r in rows if r["fisher_p"] < 0.05]
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / f"{name}.json", {"a": a, "b": b, "cells": rows, "failures": failures})
    text = [
        f"# {a} (A) against {b} (B)",
        "",
        f"Runs: `{runs}`. Per task the share of seeds at >= {SUCCESS} of the optimal policy and the IQM of",
        "the fraction; Fisher's exact test on the two shares (two-sided).",
        "",
        markdown_table(HEADER, [list(r.values()) for r in rows], 3),
        "",
        f"Cells at p < 0.05: {len(below)} of {len(rows)}"
        + (f" ({', '.join(r['robot'] + ' ' + r['task'] for r in below)})." if below else "."),
    ]
    if failures:
        text += ["", "Failed or skipped:", ""] + [f"- {f}" for f in failures]
    return write_markdown(out / f"{name}.md", text)
