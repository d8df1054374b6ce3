"""Copy each snapshot table into the docs pages that show it.

    python experiments/sync_docs.py [--check]

A page shows a snapshot's table under a marker line

    <!-- table: results/table1/table1.md#Evaluation displacement -->

(a file under docs/ and the heading the table follows there; `#2` after the heading takes its second
table). This script replaces the markdown table right after each marker with the snapshot's, so a
page's tables are always the committed snapshot's. With --check it changes nothing and exits 1 when a
page differs from its snapshots (tests/test_docs.py runs it).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"
MARKER = re.compile(r"^<!-- table: (?P<file>[^#]+)#(?P<heading>.+?)(?:#(?P<nth>\d+))? -->$")


def tables_after(text: str, heading: str) -> list[list[str]]:
    """The markdown tables (lists of lines) of the section under `heading` in `text`."""
    lines = text.splitlines()
    starts = [
        i for i, line in enumerate(lines) if re.match(r"^#+ ", line) and line.lstrip("# ").strip() == heading
    ]
    if not starts:
        raise ValueError(f"no heading {heading!r}")
    tables, current = [], []
    for line in lines[starts[0] + 1 :]:
        if re.match(r"^#+ ", line):
            break
        if line.startswith("|"):
            current.append(line)
        elif current:
            tables.append(current)
            current = []
    if current:
        tables.append(current)
    return tables


def synced(page: Path) -> str:
    """The page with every marked table replaced by its snapshot's."""
    lines = page.read_text().splitlines()
    out, i = [], 0
    while i < len(lines):
        out.append(lines[i])
        match = MARKER.match(lines[i])
        i += 1
        if not match:
            continue
        source = DOCS / match["file"]
        tables = tables_after(source.read_text(), match["heading"])
        nth = int(match["nth"] or 1)
        if len(tables) < nth:
            raise ValueError(f"{page.name}: {match['file']} has no table {nth} under {match['heading']!r}")
        while i < len(lines) and lines[i].startswith("|"):  # the page's old copy
            i += 1
        out.extend(tables[nth - 1])
    return "\n".join(out) + "\n"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--check", action="store_true", help="change nothing; exit 1 if a page is out of date"
    )
    args = parser.parse_args()
    stale = []
    for page in sorted(DOCS.glob("*.md")):
        new = synced(page)
        if new != page.read_text():
            stale.append(page.name)
            if not args.check:
                page.write_text(new)
    verb = "out of date" if args.check else "updated"
    print(f"{verb}: {', '.join(stale)}" if stale else "every page shows its snapshots' tables")
    return 1 if stale and args.check else 0


if __name__ == "__main__":
    sys.exit(main())
