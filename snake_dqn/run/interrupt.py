"""Stopping a run cleanly on Ctrl-C (SIGINT) or SIGTERM, the signal a cluster sends before it
preempts a job.

While `stop_on_signals()` is active, the first of these signals only records a stop request: the
harness sees it after the iteration in progress, writes a checkpoint and raises `RunInterrupted`, so
that `resume=true` continues the run to exactly where an uninterrupted run ends. The request is
passed on to this process's child processes (a joblib sweep's workers), which stop the same way. A
second signal, a second or more after the first, stops the process at once (KeyboardInterrupt).
"""

from __future__ import annotations

import os
import signal
import threading
import time
from contextlib import contextmanager
from pathlib import Path

SIGNALS = (signal.SIGINT, signal.SIGTERM)

#: A repeat of the signal within this many seconds is the same request (a terminal's Ctrl-C reaches
#: a sweep's workers both directly and through their parent); a later one stops at once.
REPEAT_SECONDS = 1.0

_state: dict = {"signal": None, "at": 0.0, "depth": 0, "forward": False}


class RunInterrupted(Exception):
    """A run stopped on a signal after `iteration` of `total` iterations, its checkpoint written.

    Args:
        signum: the signal (SIGINT or SIGTERM).
        iteration: the iterations done; the checkpoint is of this one.
        total: the run's iterations in all.
        run_dir: the run's folder (`resume=true` there continues it).
    """

    def __init__(self, signum: int, iteration: int, total: int, run_dir: Path):
        self.signum, self.iteration, self.total, self.run_dir = signum, iteration, total, Path(run_dir)
        super().__init__(f"{signal.Signals(signum).name} after iteration {iteration} of {total}")

    @property
    def exit_status(self) -> int:
        """The shell's status for a process ended by the signal: 128 + its number (130, 143)."""
        return 128 + int(self.signum)


def requested() -> int | None:
    """The signal that asked this process to stop, or None."""
    return _state["signal"]


def _children() -> list[int]:
    """This process's child processes (Linux: /proc/self/task/*/children; elsewhere none)."""
    pids: list[int] = []
    for children in Path("/proc/self/task").glob("*/children"):
        try:
            pids += [int(p) for p in children.read_text().split()]
        except (OSError, ValueError):
            continue
    return sorted(set(pids))


def _handler(signum, frame) -> None:
    now = time.monotonic()
    if _state["signal"] is None:
        _state["signal"], _state["at"] = signum, now
        # the command's own sweep workers; SIGINT, which a resource tracker ignores
        for pid in _children() if _state["forward"] else []:
            try:
                os.kill(pid, signal.SIGINT)
            except OSError:
                pass
        return
    if now - _state["at"] > REPEAT_SECONDS:
        raise KeyboardInterrupt


@contextmanager
def stop_on_signals(sweep_job: bool = False, forward: bool = False):
    """Record SIGINT and SIGTERM as a stop request while the block runs (main thread only; elsewhere
    signals keep their handlers). The outermost block starts with no request.

    `sweep_job`: a job of a sweep, in a process that runs several (a joblib worker, or the sweep's own
    process on Hydra's basic launcher). The request outlives the job, so that each later job stops at
    its start, and so does the handler, so that a signal reaching the worker between two jobs is a
    request too, not a KeyboardInterrupt.

    `forward`: pass the request on to this process's child processes (the training command's own
    process, whose children are its sweep's workers; never a library caller's, whose children are
    its own business)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    if _state["depth"] == 0:
        _state["forward"] = forward
        if not sweep_job:
            _state["signal"] = None
    previous = {s: signal.getsignal(s) for s in SIGNALS}
    for s in SIGNALS:
        signal.signal(s, _handler)
    _state["depth"] += 1
    try:
        yield
    finally:
        _state["depth"] -= 1
        if not sweep_job or _state["depth"]:  # an enclosing block restores them in its turn
            for s, handler in previous.items():
                signal.signal(s, handler)
