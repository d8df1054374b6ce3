"""The robustness page's two tables from a `make robustness` snapshot (robustness.csv).

    python experiments/robustness_tables.py docs/results/robustness

Prints the reliable gaits' IQM fraction under each perturbation the page names (a model mismatch
against the changed robot's own optimum), then the randomised training beside reliable on the exact
robot and under three perturbations, as the page shows them; then, for each other configuration of
the snapshot, at how many points of the robustness curves its IQM is at or above reliable's.
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

from snake_dqn.apps.robustness import MODEL_MISMATCH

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


#: the configurations compared point by point with reliable, where the snapshot has them
OTHERS = ("randomized", "robot_ready", "randomized_ready")


def curve_points(rows, config, column) -> dict:
    """{(perturbation, value): IQM} of one configuration on one task (the own-optimum fields where the
    curve is read against the changed robot's optimum, as on the page)."""
    points = {}
    for (cfg, robot, task, perturbation, x), r in rows.items():
        if cfg == config and (robot, task) == column:
            field = "iqm_of_own_optimum" if perturbation in MODEL_MISMATCH else "iqm"
            if r[field] not in ("", "nan"):
                points[(perturbation, x)] = float(r[field])
    return points


def at_or_above_table(rows) -> list[str]:
    """Per configuration and task: the points of the curves where its IQM >= reliable's - 0.005 (the
    tables' rounding), of the points both have, with its largest shortfall."""
    present = [c for c in OTHERS if any(k[0] == c for k in rows)]
    lines = [
        "| at or above reliable's curve: points (largest shortfall) | "
        + " | ".join(f"{r} {t}" for r, t in COLUMNS)
        + " |",
        "|---|" + "---:|" * len(COLUMNS),
    ]
    for config in present:
        cells = []
        for column in COLUMNS:
            mine, base = curve_points(rows, config, column), curve_points(rows, "reliable", column)
            shared = sorted(set(mine) & set(base))
            gaps = [base[p] - mine[p] for p in shared]
            above = sum(g <= 0.005 for g in gaps)
            cells.append(f"{above} of {len(shared)} ({max(0.0, max(gaps, default=0.0)):.2f})")
        lines.append(f"| {config} | " + " | ".join(cells) + " |")
    return lines


if __name__ == "__main__":
    rows = load(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/results/robustness"))
    print("\n".join(reliable_table(rows)))
    print()
    print("\n".join(randomized_table(rows)))
    print()
    print("\n".join(at_or_above_table(rows)))
