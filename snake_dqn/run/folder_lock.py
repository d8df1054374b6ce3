"""One training at a time in a run folder.

While `train()` writes into a folder it holds an exclusive `flock` on the folder itself (no file is
added to it). A second training into the same folder meanwhile (a command started twice, a continue
command run while the run still finishes) is refused with one line instead of two processes
writing the same checkpoint and metrics. The kernel drops the lock when the process ends, however it
ends (SIGKILL included), so a stale lock cannot block a folder. Where the file system has no `flock`
on folders (some network file systems), runs go on without the lock.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path

from .config import ConfigError

try:
    import fcntl
except ImportError:  # not a POSIX system: no lock
    fcntl = None


class FolderInUse(ConfigError):
    """Another process trains into this run folder now."""


def in_use_message(run_dir: Path) -> str:
    return (
        f"{run_dir} is in use: another training writes into it now; wait for it to end, or write "
        "elsewhere (hydra.run.dir=... or hydra.sweep.dir=...)"
    )


def _lock(fd: int) -> bool | None:
    """Take the exclusive lock without waiting: True when taken, False when another open file holds
    it, None when this file system has no flock here."""
    if fcntl is None:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    except OSError:
        return None
    return True


@contextmanager
def hold_run_folder(run_dir: str | Path):
    """Hold `run_dir`'s lock while the block runs (the folder is made if missing); FolderInUse if
    another process holds it."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    fd = os.open(run_dir, os.O_RDONLY)
    try:
        if _lock(fd) is False:
            raise FolderInUse(in_use_message(run_dir))
        yield run_dir
    finally:
        os.close(fd)  # closing the last descriptor releases the lock


def in_use(run_dir: str | Path) -> bool:
    """Whether a training holds `run_dir` now (a folder that does not exist is not in use)."""
    try:
        fd = os.open(run_dir, os.O_RDONLY)
    except OSError:
        return False
    try:
        return _lock(fd) is False  # a lock taken here is released by the close below
    finally:
        os.close(fd)
