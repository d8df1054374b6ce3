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


def job_rows(runs: Path, level: float) -> tuple[list[str], list[list[str]]]:
    """The latencies scored in any job, and a row per job: its name, a cell per latency ("-" where
    the job did not score it) and the share at iteration 1,000."""
    jobs = {}
    for job in sorted({p.parent.parent for p in runs.rglob("seed_*/metrics.json")}):
        jobs[job] = [json.loads(p.read_text()) for p in sorted(job.glob("seed_*/metrics.json"))]
    scored = {k for seeds in jobs.values() for m in seeds for k in m["eval"].get("fraction_by_latency", {})}
    latencies = sorted(scored, key=int)
    rows = []
    for job, seeds in jobs.items():
        cells = []
        for k in latencies:
            values = [m["eval"].get("fraction_by_latency", {}).get(k) for m in seeds]
            values = [v for v in values if v is not None]
            ok = sum(v >= level for v in values)
            cells.append(f"{ok}/{len(values)} ({statistics.median(values):.2f})" if values else "-")
        early = [e["fraction_of_optimal"] for m in seeds for e in m["eval_history"] if e["iteration"] == 1000]
        cells.append(f"{sum(v >= level for v in early)}/{len(early)}" if early else "-")
        rows.append([str(job.relative_to(runs)), *cells])
    return latencies, rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path)
    parser.add_argument("--level", type=float, default=0.9)
    args = parser.parse_args()
    latencies, rows = job_rows(args.runs, args.level)
    header = ["job", *[f"latency {k}" for k in latencies], "at iteration 1,000"]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        print("| " + " | ".join(r) + " |")


if __name__ == "__main__":
    main()
