"""`make test` on a fresh clone, timed beside a probe of the machine's speed.

    python experiments/suite_time.py [--commit REV] [--baseline REV] [--runs N] [--out FILE.jsonl] [--keep]

What the test-suite issue asks (`make test` in 3 minutes or less on a fresh clone of a 2-core
machine, idle, install excluded) depends on the machine's speed as much as on the suite: on the
shared 2-core machine of this project the same suite took 128-235 s as the host's speed moved. So
each `make test` is measured between two runs of a fixed probe (a pure-Python loop, sum(i * i for i
in range(10**7)) in a process of its own, its CPU and wall seconds), and the line printed gives the
suite's wall time in units of the probe's CPU time beside the seconds. The probe follows a host
whose cores run slower (it did here, from 0.53 to 1.19 s); it does not see other work on the
machine or time a virtual machine loses to its host while its own CPU clock stands still (the
probe's wall against its CPU shows some of that), so run it with nothing else running.

The probe follows only part of the host's moves: on 2026-12-22 the same suite took 239 s of CPU
with the probe at 0.53-0.61 s and 331 s with it at 0.59-0.63 s, every test about 1.37 times slower.
So the measure that holds is side by side: with --baseline, the two commits' suites run in turn in
one session, and their ratio is printed (the standard of this project's benchmarks).

Steps: `git clone` of this repository at REV (default HEAD, committed work only; and at the
baseline) into a new temporary folder, `make install` there (timed, not counted), then per run the
probe, `make test`, the probe (with --baseline, both commits in turn, in alternating order).
The commands run in an environment without the variables that would make the clone less fresh (the
suite's yardstick cache, pytest's and make's options, an active venv). Runs after the first reuse
the clone as the first left it (numba's cache, the bytecode), and say so. The folder is removed
afterwards, unless --keep or a command failed (its log is then kept there, and its last lines
printed). With --out, each run is appended to FILE as one JSON line. The exit status is 1 if a
`make test` failed.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PROBE = "sum(i * i for i in range(10**7))"
#: what would make the clone's run less than fresh, or not the README's `make test`
NOT_PASSED_ON = ("SNAKE_DQN_CACHE", "PYTEST_ADDOPTS", "MAKEFLAGS", "MFLAGS", "MAKELEVEL", "VIRTUAL_ENV")


class Failed(Exception):
    """A command in the clone failed: the clone is kept, with its log."""


def clean_env() -> dict:
    return {k: v for k, v in os.environ.items() if k not in NOT_PASSED_ON}


def children_cpu() -> float:
    """CPU seconds (user + system) of every child process waited for so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed(command: list[str], cwd: Path, log: Path | None = None) -> tuple[int, float, float]:
    """(exit status, wall seconds, CPU seconds) of `command` and its children, in a process group of
    its own: stopped (SIGTERM, then SIGKILL) with everything it started if this script is."""
    cpu, start = children_cpu(), time.perf_counter()
    out = open(log, "w") if log is not None else subprocess.DEVNULL
    try:
        process = subprocess.Popen(
            command, cwd=cwd, stdout=out, stderr=subprocess.STDOUT, env=clean_env(), start_new_session=True
        )
        try:
            status = process.wait()
        except BaseException:
            _stop_group(process)
            raise
    finally:
        if log is not None:
            out.close()
    return status, time.perf_counter() - start, children_cpu() - cpu


def _stop_group(process: subprocess.Popen) -> None:
    for sig, wait in ((signal.SIGTERM, 10), (signal.SIGKILL, 5)):
        try:
            os.killpg(process.pid, sig)
            process.wait(timeout=wait)
            return
        except ProcessLookupError:
            return
        except subprocess.TimeoutExpired:
            continue


def probe() -> tuple[float, float]:
    """(CPU seconds, wall seconds) of the fixed loop in a fresh interpreter: the machine's speed now."""
    _, wall, cpu = timed([sys.executable, "-c", PROBE], REPO)
    return cpu, wall


def resolve(commit: str, option: str = "--commit") -> str:
    done = subprocess.run(
        ["git", "rev-parse", "--verify", "--quiet", f"{commit}^{{commit}}"],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        raise SystemExit(f"suite_time: {option}={commit!r} is not a commit of {REPO}")
    return done.stdout.strip()


def check_out_file(out: Path | None) -> None:
    """--out: a file this script can append to (or create), refused in one line otherwise."""
    if out is None:
        return
    if out.is_dir() or not out.parent.is_dir():
        raise SystemExit(f"suite_time: --out={str(out)!r}: need a file in an existing folder")
    if not os.access(out if out.exists() else out.parent, os.W_OK):
        raise SystemExit(f"suite_time: --out={str(out)!r} cannot be written")


def run_checked(command: list[str], cwd: Path, log: Path, what: str) -> float:
    status, wall, _ = timed(command, cwd, log)
    if status != 0:
        print("\n".join(log.read_text().splitlines()[-20:]), file=sys.stderr)
        raise Failed(f"{what} failed (exit {status}); its log: {log}")
    return wall


def test_log(clone: Path, k: int) -> Path:
    """Where run k's `make test` output goes: beside the clone, not in its work tree."""
    return clone.parent / f"{clone.name}_make_test_{k}.log"


def one_run(clone: Path, k: int) -> dict:
    before = probe()
    status, wall, cpu = timed(["make", "test"], clone, test_log(clone, k))
    after = probe()
    return {
        "status": status,
        "wall_seconds": round(wall, 1),
        "cpu_seconds": round(cpu, 1),
        "probe_cpu_seconds": [round(before[0], 3), round(after[0], 3)],
        "probe_wall_seconds": [round(before[1], 3), round(after[1], 3)],
        "wall_in_probes": round(wall / ((before[0] + after[0]) / 2), 1),
        "warm_clone": k > 1,
    }


def report(commit: str, k: int, row: dict) -> str:
    (b, a), (bw, aw) = row["probe_cpu_seconds"], row["probe_wall_seconds"]
    return (
        f"{commit[:7]} run {k}{' (the clone warm from run 1)' if row['warm_clone'] else ''}: make test "
        f"exit {row['status']}, {row['wall_seconds']} s wall, {row['cpu_seconds']} s CPU; probe "
        f"{b} s CPU ({bw} s wall) before, {a} s ({aw} s) after; wall = {row['wall_in_probes']} probes"
    )


def prepare(commit: str, clone: Path) -> float:
    """A clone of this repository at `commit`, its `make install` done: that install's wall seconds."""
    subprocess.run(["git", "clone", "-q", str(REPO), str(clone)], check=True, env=clean_env())
    subprocess.run(["git", "checkout", "-q", commit], cwd=clone, check=True)
    log = clone.parent / f"{clone.name}_make_install.log"
    install = run_checked(["make", "install"], clone, log, f"make install at {commit[:7]}")
    print(f"{commit[:7]}: make install {install:.0f} s (not counted)", flush=True)
    return install


def measure(commits: list[str], folder: Path, runs: int, out: Path | None) -> int:
    """Each commit's clone made and installed, then `runs` rounds of one `make test` each, the order
    alternating from round to round (so that a drift of the machine's speed weighs on both); with two
    commits (--baseline), each round also prints the second's wall and CPU over the first's."""
    clones = {c: folder / f"clone_{c[:7]}" for c in commits}
    installs = {c: prepare(c, clones[c]) for c in commits}
    failed = 0
    for k in range(1, runs + 1):
        rows = {}
        for commit in commits if k % 2 else commits[::-1]:
            row = {"commit": commit, "run": k, "install_wall_seconds": round(installs[commit], 1)}
            rows[commit] = row = {**row, **one_run(clones[commit], k)}
            print(report(commit, k, row), flush=True)
            if out is not None:
                with open(out, "a") as f:
                    f.write(json.dumps(row) + "\n")
            if row["status"] != 0:
                print("\n".join(test_log(clones[commit], k).read_text().splitlines()[-20:]), file=sys.stderr)
                failed += 1
        if len(commits) == 2 and all(r["status"] == 0 for r in rows.values()):
            base, new = (rows[c] for c in commits)
            wall = new["wall_seconds"] / base["wall_seconds"]
            cpu = new["cpu_seconds"] / base["cpu_seconds"]
            print(
                f"round {k}: {commits[1][:7]} over {commits[0][:7]}: wall {wall:.2f}, CPU {cpu:.2f}",
                flush=True,
            )
    if failed:
        raise Failed(f"make test failed in {failed} run(s); the logs: {folder}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--commit", default="HEAD", help="the commit to clone (default HEAD)")
    parser.add_argument(
        "--baseline", default=None, help="a commit to time side by side with --commit, in turn (its ratio)"
    )
    parser.add_argument("--runs", type=int, default=1, help="make test runs in each clone (default 1)")
    parser.add_argument("--out", type=Path, default=None, help="append each run as a JSON line to this file")
    parser.add_argument("--keep", action="store_true", help="keep the clone (its path is printed)")
    args = parser.parse_args(argv)
    if args.runs < 1:
        raise SystemExit(f"suite_time: --runs={args.runs} is invalid: must be >= 1")
    commits = ([resolve(args.baseline, "--baseline")] if args.baseline else []) + [resolve(args.commit)]
    if len(set(commits)) < len(commits):
        raise SystemExit(
            f"suite_time: --baseline={args.baseline!r} is --commit={args.commit!r}: nothing to compare"
        )
    check_out_file(args.out)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # the clean-up below runs on SIGTERM too
    folder = Path(tempfile.mkdtemp(prefix="snake_dqn_suite_time_"))
    keep = args.keep
    try:
        return measure(commits, folder, args.runs, args.out)
    except (Failed, subprocess.CalledProcessError) as error:
        keep = True
        raise SystemExit(f"suite_time: {error}") from None
    finally:
        if keep:
            print(f"kept: {folder}", file=sys.stderr)
        else:
            shutil.rmtree(folder, ignore_errors=True)
            if folder.exists():
                print(f"suite_time: could not remove all of {folder}", file=sys.stderr)


if __name__ == "__main__":
    raise SystemExit(main())
