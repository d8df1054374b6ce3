"""The robustness page's two tables from a `make robustness` snapshot (robustness.csv).

    python experiments/robustness_tables.py docs/results/robustness

Prints the reliable gaits' IQM fraction under each perturbation the page names (a model mismatch
against the changed robot's own optimum), then the randomised training beside reliable on the exact
robot and under three perturbations, as the page shows them.
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

COLUMNS = [("swimmer", "forward"), ("swimmer", "rotate_left"), ("wheeled", "forward")]
#: (row label, perturbation, value, column of the csv)
RELIABLE_ROWS = [
    ("exact robot", "velocity_scale", 1.0, "iqm"),
    ("joints 10% slow (velocity_scale 0.9)", "velocity_scale", 0.9, "iqm"),
    ("velocity noise 0.2 a_max", "velocity_noise", 0.2, "iqm"),
    ("latency of one action", "latency", 1, "iqm"),
    ("heading noise 0.2 rad", "pose_noise", 0.2, "iqm"),
    ("drag ratio x1.5, of its own optimum", "drag_ratio_error", 0.5, "iqm_of_own_optimum"),
    ("links 20% longer, of their own optimum", "link_length_error", 0.2, "iqm_of_own_optimum"),
]
RANDOMIZED_ROWS = [
    ("exact robot", "velocity_scale", 1.0),
    ("joints 10% slow", "velocity_scale", 0.9),
    ("velocity noise 0.2 a_max", "velocity_noise", 0.2),
    ("heading noise 0.2 rad", "pose_noise", 0.2),
]
QUANTA = (math.radians(10), math.radians(20))


def load(study: Path) -> dict:
    rows = {}
    for r in csv.DictReader((study / "robustness.csv").open()):
        rows[(r["config"], r["robot"], r["task"], r["perturbation"], round(float(r["value"]), 6))] = r
    return rows


def value(rows, config, column, perturbation, x, field="iqm") -> str:
    r = rows.get((config, *column, perturbation, round(float(x), 6)))
    return "-" if r is None or r[field] in ("", "nan") else f"{float(r[field]):.2f}"


def reliable_table(rows) -> list[str]:
    head = "| IQM fraction (32 seeds) | " + " | ".join(f"{r} {t}" for r, t in COLUMNS) + " |"
    lines = [head, "|---|" + "---:|" * len(COLUMNS)]
    for label, perturbation, x, field in RELIABLE_ROWS:
        cells = [value(rows, "reliable", c, perturbation, x, field) for c in COLUMNS]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    steps = [" / ".join(value(rows, "reliable", c, "angle_quantum", q) for q in QUANTA) for c in COLUMNS]
    lines.insert(6, "| angles read in 10-degree steps / 20-degree steps | " + " | ".join(steps) + " |")
    return lines


def randomized_table(rows) -> list[str]:
    lines = ["| | " + " | ".join(f"{r} {t}" for r, t in COLUMNS) + " |", "|---|" + "---:|" * len(COLUMNS)]
    exact = [
        value(rows, cfg, c, "velocity_scale", 1.0) for cfg in ("reliable", "randomized") for c in COLUMNS
    ]
    lines.append("| reliable, exact robot | " + " | ".join(exact[:3]) + " |")
    lines.append("| randomized, exact robot | " + " | ".join(exact[3:]) + " |")
    for label, perturbation, x in RANDOMIZED_ROWS[1:]:
        cells = [
            f"{value(rows, 'reliable', c, perturbation, x)} / {value(rows, 'randomized', c, perturbation, x)}"
            for c in COLUMNS
        ]
        lines.append(f"| reliable / randomized, {label} | " + " | ".join(cells) + " |")
    return lines


if __name__ == "__main__":
    rows = load(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/results/robustness"))
    print("\n".join(reliable_table(rows)))
    print()
    print("\n".join(randomized_table(rows)))
