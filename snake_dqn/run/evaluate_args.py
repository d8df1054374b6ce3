"""The evaluate command's own arguments, checked without torch or the rollout: the command line
answers a bad one before they load (snake_dqn.apps.evaluate), and evaluate_run checks them too."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..common.errors import UsageError
from ..common.files import CHECKPOINT


def checked_run_dir(run_dir) -> Path:
    """The run's folder, or an UsageError naming run_dir when it is no folder or holds no checkpoint."""
    if run_dir is None or not str(run_dir).strip():
        raise UsageError("run_dir= is empty: give a run's folder, e.g. run_dir=outputs/my-run")
    path = Path(run_dir)
    if not path.is_dir():
        raise UsageError(f"run_dir={str(run_dir)!r} is not a directory")
    if not (path / CHECKPOINT).is_file():
        # a sweep's folder: its jobs (one to three folders down, as the experiments lay them out)
        found = sorted(c.parent for depth in (1, 2, 3) for c in path.glob("*/" * depth + CHECKPOINT))
        runs = [r for r in found if not any(other in r.parents for other in found)]  # not a run's inside
        if runs:
            count = f"{len(runs)} runs below it do" if len(runs) > 1 else "1 run below it does"
            raise UsageError(
                f"run_dir={str(run_dir)!r} holds no {CHECKPOINT}, but {count}, as a sweep's jobs: "
                f"take one of them, e.g. run_dir={str(runs[0])!r}"
            )
        raise UsageError(f"run_dir={str(run_dir)!r} holds no {CHECKPOINT}")
    return path


def checked_starts(every_start, off_lattice_starts) -> tuple[bool, int]:
    if not isinstance(every_start, bool):
        raise UsageError(f"every_start={every_start!r} is invalid: must be true or false")
    n = off_lattice_starts
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise UsageError(f"off_lattice_starts={n!r} is invalid: a whole number >= 0")
    if n and not every_start:
        raise UsageError(f"off_lattice_starts={n} is invalid: it applies with every_start=true")
    return every_start, int(n)


def checked_duration(duration) -> float | None:
    if duration is None:
        return None
    try:
        duration = float(duration)
    except (TypeError, ValueError):
        raise UsageError(f"duration={duration!r} is invalid: must be a positive number") from None
    if not math.isfinite(duration) or duration <= 0:
        raise UsageError(f"duration={duration!r} is invalid: must be a positive number")
    return duration
