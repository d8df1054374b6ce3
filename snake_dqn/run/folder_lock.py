"""One training at a time in a run folder.

While `train()` writes into a folder it holds an exclusive `flock` on the folder itself (no file is
added to it). A second training into the same folder meanwhile (a command started twice, a continue
command run while the run still finishes) is refused with one line instead of two processes
writing the same checkpoint and metrics. The kernel drops the lock when the process ends, however it
ends (SIGKILL included), so a stale lock cannot block a folder. Where the file system has no `flock`
on folders (some network file systems), runs go on without the lock and the log says so.
"""

from __future__ import annotations

import logging
import os
import time
from contextlib import contextmanager
from pathlib import Path

from .config import ConfigError

try:
    import fcntl
except ImportError:  # not a POSIX system: no lock
    fcntl = None

log = logging.getLogger("snake_dqn.train")

#: how long a training waits for a probe (`in_use`, a command's check) to let go of the folder
PROBE_WAIT_SECONDS = 1.0


class FolderInUse(ConfigError):
    """Another process trains into this run folder now."""


def in_use_message(run_dir: Path) -> str:
    return (
        f"{run_dir} is in use: another training writes into it now; wait for it to end, or write "
        "elsewhere (another run folder; on the command line hydra.run.dir=... or hydra.sweep.dir=...)"
    )


def _lock(fd: int, exclusive: bool = True) -> bool | None:
    """Take the lock without waiting: True when taken, False when another open file holds it (or an
    exclusive lock is asked while another holds a shared one), None when this file system has no
    flock here."""
    if fcntl is None:
        return None
    try:
        fcntl.flock(fd, (fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH) | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    except OSError:
        return None
    return True


def _made(run_dir: Path) -> list[Path]:
    """The folders `run_dir.mkdir(parents=True)` would make, deepest first."""
    missing = []
    for folder in (run_dir, *run_dir.parents):
        if folder.exists():
            break
        missing.append(folder)
    return missing


@contextmanager
def hold_run_folder(run_dir: str | Path):
    """Hold `run_dir`'s lock while the block runs. The folder is made if missing, and removed again
    (with the parents made for it) when the block fails and leaves them empty. FolderInUse if
    another process holds the lock; a probe's shared lock (`in_use`) is waited out briefly."""
    run_dir = Path(run_dir)
    made = _made(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    fd = os.open(run_dir, os.O_RDONLY)
    taken = False
    try:
        deadline = time.monotonic() + PROBE_WAIT_SECONDS
        while (taken := _lock(fd)) is False and time.monotonic() < deadline:
            time.sleep(0.05)
        if taken is False:
            raise FolderInUse(in_use_message(run_dir))
        if taken is None:
            log.warning("%s: no flock on this file system, the run goes on without its folder lock", run_dir)
        yield run_dir
    except BaseException:
        # deepest first; only what this call made, only while empty, and not when another training
        # holds the folder (it may have made it between the look and the mkdir)
        for folder in made if taken is not False else []:
            try:
                folder.rmdir()
            except OSError:
                break
        raise
    finally:
        os.close(fd)  # closing the last descriptor releases the lock


def in_use(run_dir: str | Path) -> bool:
    """Whether a training holds `run_dir` now (a folder that does not exist is not in use). The probe
    takes a shared lock for an instant, which a training starting meanwhile waits out."""
    try:
        fd = os.open(run_dir, os.O_RDONLY)
    except OSError:
        return False
    try:
        return _lock(fd, exclusive=False) is False
    finally:
        os.close(fd)
