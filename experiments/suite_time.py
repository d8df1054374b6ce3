"""`make test` on a fresh clone, timed beside a probe of the machine's speed.

    python experiments/suite_time.py [--commit REV] [--runs N] [--out FILE.jsonl] [--keep]

What the test-suite issue asks (`make test` in 3 minutes or less on a fresh clone of a 2-core
machine, idle, install excluded) depends on the machine's speed as much as on the suite: on the
shared 2-core machine of this project the same suite took 128-235 s as the host's speed moved. So
each `make test` is measured between two runs of a fixed probe (a pure-Python loop, the CPU seconds of
sum(i * i for i in range(10**7)) in a process of its own), and the line printed gives the suite's wall
time in units of the probe beside the seconds: a suite that got faster lowers the ratio, a slower
host does not raise it.

Steps: `git clone` of this repository at REV (default HEAD, committed work only) into a new temporary
folder, `make install` there (timed, not counted), then per run the probe, `make test`, the probe.
Nothing else should run on the machine meanwhile. The folder is removed afterwards unless --keep.
With --out, each run is appended to FILE as one JSON line.
"""

from __future__ import annotations

import argparse
import json
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PROBE = "sum(i * i for i in range(10**7))"


def children_cpu() -> float:
    """CPU seconds (user + system) of every child process waited for so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed(command: list[str], cwd: Path, log: Path | None = None) -> tuple[int, float, float]:
    """(exit status, wall seconds, CPU seconds) of `command` and its children."""
    cpu, start = children_cpu(), time.perf_counter()
    if log is None:
        done = subprocess.run(command, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    else:
        with open(log, "w") as out:
            done = subprocess.run(command, cwd=cwd, stdout=out, stderr=subprocess.STDOUT)
    return done.returncode, time.perf_counter() - start, children_cpu() - cpu


def probe_seconds() -> float:
    """CPU seconds of the fixed loop in a fresh interpreter (the machine's speed now)."""
    _, _, cpu = timed([sys.executable, "-c", PROBE], REPO)
    return cpu


def resolve(commit: str) -> str:
    done = subprocess.run(
        ["git", "rev-parse", "--verify", "--quiet", f"{commit}^{{commit}}"],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        raise SystemExit(f"suite_time: --commit={commit!r} is not a commit of {REPO}")
    return done.stdout.strip()


def one_run(clone: Path, k: int) -> dict:
    before = probe_seconds()
    status, wall, cpu = timed(["make", "test"], clone, clone / f"make_test_{k}.log")
    after = probe_seconds()
    probe = (before + after) / 2
    return {
        "status": status,
        "wall_seconds": round(wall, 1),
        "cpu_seconds": round(cpu, 1),
        "probe_seconds_before": round(before, 3),
        "probe_seconds_after": round(after, 3),
        "wall_in_probes": round(wall / probe, 1),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--commit", default="HEAD", help="the commit to clone (default HEAD)")
    parser.add_argument("--runs", type=int, default=1, help="make test runs in the one clone (default 1)")
    parser.add_argument("--out", type=Path, default=None, help="append each run as a JSON line to this file")
    parser.add_argument("--keep", action="store_true", help="keep the clone (its path is printed)")
    args = parser.parse_args(argv)
    if args.runs < 1:
        raise SystemExit(f"suite_time: --runs={args.runs} is invalid: must be >= 1")
    if args.out is not None and not args.out.parent.is_dir():
        raise SystemExit(f"suite_time: --out={str(args.out)!r}: its folder does not exist")
    commit = resolve(args.commit)
    clone = Path(tempfile.mkdtemp(prefix="snake_dqn_suite_time_")) / "clone"
    try:
        subprocess.run(["git", "clone", "-q", str(REPO), str(clone)], check=True)
        subprocess.run(["git", "checkout", "-q", commit], cwd=clone, check=True)
        status, install_wall, _ = timed(["make", "install"], clone, clone / "make_install.log")
        if status != 0:
            tail = (clone / "make_install.log").read_text().splitlines()[-20:]
            print("\n".join(tail), file=sys.stderr)
            raise SystemExit(f"suite_time: make install failed (exit {status}); its last lines above")
        print(f"{commit[:7]}: make install {install_wall:.0f} s (not counted)", flush=True)
        for k in range(1, args.runs + 1):
            row = {
                "commit": commit,
                "run": k,
                "install_wall_seconds": round(install_wall, 1),
                **one_run(clone, k),
            }
            print(
                f"{commit[:7]} run {k}: make test exit {row['status']}, {row['wall_seconds']} s wall, "
                f"{row['cpu_seconds']} s CPU; probe {row['probe_seconds_before']} s before, "
                f"{row['probe_seconds_after']} s after; wall = {row['wall_in_probes']} probes",
                flush=True,
            )
            if args.out is not None:
                with open(args.out, "a") as out:
                    out.write(json.dumps(row) + "\n")
    finally:
        if args.keep:
            print(f"the clone: {clone}")
        else:
            shutil.rmtree(clone.parent, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
