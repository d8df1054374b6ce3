"""The shares of a sweep's seeds at 0.9 of the optimum at each latency its runs were scored at, and
at iteration 1,000 of their evaluation history: a markdown table on stdout.

    python experiments/latency_shares.py RUNS_DIR [--level 0.9]

RUNS_DIR holds a sweep's job folders (any depth), each with seed_*/metrics.json whose `eval` has
`fraction_by_latency` (a run trained with task.latency_choices). Each cell: seeds at `level` of the
delay-free optimum from the start shape / seeds, (median fraction)."""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path


def job_rows(runs: Path, level: float) -> list[list[str]]:
    rows = []
    for job in sorted({p.parent.parent for p in runs.rglob("seed_*/metrics.json")}):
        seeds = [json.loads(p.read_text()) for p in sorted(job.glob("seed_*/metrics.json"))]
        latencies = sorted({k for m in seeds for k in m["eval"].get("fraction_by_latency", {})}, key=int)
        cells = []
        for k in latencies:
            values = [m["eval"]["fraction_by_latency"][k] for m in seeds]
            cells.append(f"{sum(v >= level for v in values)}/{len(values)} ({statistics.median(values):.2f})")
        early = [e["fraction_of_optimal"] for m in seeds for e in m["eval_history"] if e["iteration"] == 1000]
        cells.append(f"{sum(v >= level for v in early)}/{len(early)}" if early else "-")
        rows.append([str(job.relative_to(runs)), ", ".join(latencies), *cells])
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path)
    parser.add_argument("--level", type=float, default=0.9)
    args = parser.parse_args()
    rows = job_rows(args.runs, args.level)
    width = max(len(r) for r in rows)
    header = ["job", "latencies", *[f"latency {i}" for i in range(width - 3)], "at iteration 1,000"]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        print("| " + " | ".join(r) + " |")


if __name__ == "__main__":
    main()
