"""The reports' shared output helpers: markdown tables and files, CSV of dict rows. Every file is
written to a temporary name and renamed (snake_dqn.common.files), so no report is left half-written."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from .files import atomic_write


def fmt(value, digits: int = 3) -> str:
    """A table cell: `digits` significant digits (the Table 1 reports)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    if isinstance(value, float):
        return f"{value:.{digits}g}" if abs(value) >= 1e-3 or value == 0 else f"{value:.1e}"
    return str(value)


def fmt_fixed(value, digits: int = 2) -> str:
    """A table cell: `digits` decimals (the study reports, whose scores are fractions)."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def markdown_table(header: list[str], rows: list[list], digits: int = 3, cell=fmt) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(c, digits) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def write_markdown(path: Path, lines: list[str]) -> Path:
    text = "\n".join(lines) + "\n"
    atomic_write(path, lambda tmp: tmp.write_text(text))
    return path


def write_dict_csv(path: Path, rows: list[dict]) -> None:
    """Rows of dicts as CSV, the first row's keys as the header; nothing is written for no rows."""
    if not rows:
        return
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    atomic_write(path, lambda tmp: tmp.write_text(buffer.getvalue()))
