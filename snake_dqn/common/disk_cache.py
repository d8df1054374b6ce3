"""A disk cache for exact, pure computations whose inputs are arrays (the yardstick's solve).

A result is stored under a key that hashes everything it is computed from: the input arrays (dtype,
shape and bytes) and values, the versions of numpy and scipy, and the source of the package's code
that computes it (every module of the folders named). A change to any of them is a new key, so a
stored result is only ever the one the computation would return now, to the bit. The first process
that needs a result computes and stores it (written to a temporary file, then renamed); later
processes, a sweep's other jobs or the next run, read it.

Where: `$SNAKE_DQN_CACHE` if set (`off` turns the cache off), else `$XDG_CACHE_HOME/snake_dqn`, else
`~/.cache/snake_dqn`. A folder that cannot be written only means computing every time.
"""

from __future__ import annotations

import hashlib
import os
import zipfile
from collections.abc import Callable, Sequence
from functools import cache
from pathlib import Path

import numpy as np

from .files import atomic_write

#: the cache's folder, or "off"
CACHE_ENV = "SNAKE_DQN_CACHE"

_PACKAGE = Path(__file__).resolve().parents[1]


def cache_dir() -> Path | None:
    """The cache's folder, or None when `$SNAKE_DQN_CACHE` is `off`."""
    value = os.environ.get(CACHE_ENV, "")
    if value.lower() in ("off", "0", "false", "no"):
        return None
    if value:
        return Path(value)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "snake_dqn"


@cache
def source_digest(folders: tuple[str, ...]) -> str:
    """A hash of every module in these folders of the package (e.g. ("analysis", "envs"))."""
    digest = hashlib.sha256()
    for folder in folders:
        for path in sorted((_PACKAGE / folder).rglob("*.py")):
            digest.update(str(path.relative_to(_PACKAGE)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


@cache
def _platform() -> str:
    """What else a computation's bits may depend on: the machine's architecture and the versions of
    the numerical libraries (scipy's and numba's read from their metadata, without importing them:
    a run that reads the cache loads neither for it)."""
    import platform
    from importlib import metadata

    scipy = metadata.version("scipy")  # a requirement of the package: always installed
    try:
        numba = metadata.version("numba")
    except metadata.PackageNotFoundError:
        numba = "none"
    return f"{platform.machine()} numpy {np.__version__} scipy {scipy} numba {numba}"


def cache_key(*parts) -> str:
    """A hash of arrays (dtype, shape, bytes) and other values (their repr), in order."""
    digest = hashlib.sha256(_platform().encode())
    for part in parts:
        if isinstance(part, np.ndarray):
            array = np.ascontiguousarray(part)
            digest.update(f"{array.dtype.str}{array.shape}".encode())
            digest.update(array.tobytes())
        else:
            digest.update(repr(part).encode())
        digest.update(b"\0")
    return digest.hexdigest()[:32]


def cached_arrays(name: str, key: str, compute: Callable[[], Sequence[np.ndarray]]) -> tuple[np.ndarray, ...]:
    """`compute()`'s arrays, read from the cache when stored under `name/key`, else computed and
    stored. A damaged or unreadable entry is computed again (and replaced)."""
    folder = cache_dir()
    if folder is None:
        return tuple(compute())
    path = folder / name / f"{key}.npz"
    try:
        with np.load(path, allow_pickle=False) as stored:
            return tuple(stored[f"a{i}"] for i in range(len(stored.files)))
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        pass  # not stored yet, or damaged
    arrays = tuple(np.asarray(a) for a in compute())
    try:
        atomic_write(path, lambda tmp: np.savez(str(tmp), **{f"a{i}": a for i, a in enumerate(arrays)}))
    except OSError:
        pass  # a folder that cannot be written: compute every time
    return arrays
