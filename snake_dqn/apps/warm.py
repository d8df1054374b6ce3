"""Compile the fast engine's kernels into numba's cache: `python -m snake_dqn.apps.warm`.

`make install` runs it, as pip compiles a package's .pyc files at install: numba compiles a kernel
for each kind of network and update the first time one runs (15-30 s each on this 2-core machine)
and caches it beside its source, so a user's first training, and the test suite on a fresh clone,
load the kernels instead (about 3 s). Each configuration below trains for a few iterations in a
temporary folder (the yardstick's cache, snake_dqn.common.disk_cache, keeps its tasks' solves). A
kernel source changed later compiles again on its first use, as numba's cache always does.

A warm-up that finished leaves a stamp beside the cache (`stamp_path`): what it compiled for (each
kernel module's sha256, numba's and Python's versions, the kinds below). `is_warm()` compares it with
now, so a caller (the test suite's session start) can leave out a warm-up that would only load.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import tempfile
import time
from pathlib import Path

#: a few iterations: what compiles is the same as in a full run
QUICK = [
    "agent.episodes=1",
    "agent.iterations_per_episode=40",
    "agent.replay_start=20",
    "eval_every=0",
    "checkpoint_every=0",
    "progress=false",
    "write_gait_figure=false",
    "task.eval_duration=8",
]

#: the kinds of network and update that compile kernels of their own: Table 1's, the options of the
#: reliable config, the released code's per-sample update of one wide layer, one and three layers
KINDS = [
    [],
    ["agent.optimizer=adam", "agent.double=true", "agent.loss=huber", "agent.n_step=3"],
    ["agent.update=per_sample", "agent.mask_null_actions=true", "robot=wheeled"],
    ["+variant=released_code", "agent.iterations_per_episode=30"],
    ["agent.hidden=[20]"],
    ["agent.hidden=[32,16,8]", "seeds=[0,1]"],
]


#: the package's modules whose kernels numba caches (`@nb.njit(cache=True)`)
KERNEL_MODULES = ("dqn/kernels.py", "envs/kernels.py")

_PACKAGE = Path(__file__).resolve().parents[1]


def stamp_path() -> Path:
    """Where a finished warm-up writes its stamp: numba's cache folder when NUMBA_CACHE_DIR moves it,
    else beside the fast engine's kernels (snake_dqn/dqn/__pycache__/), where numba caches them."""
    moved = os.environ.get("NUMBA_CACHE_DIR")
    folder = Path(moved) if moved else _PACKAGE / "dqn" / "__pycache__"
    return folder / "snake_dqn_kernels_warm.json"


def stamp() -> dict:
    """What a warm cache holds kernels for: the sha256 of each kernel module's source, numba's version
    (read from its metadata, without importing it), Python's, and the kinds compiled."""
    from importlib.metadata import version

    sources = {name: hashlib.sha256((_PACKAGE / name).read_bytes()).hexdigest() for name in KERNEL_MODULES}
    return {"sources": sources, "numba": version("numba"), "python": sys.version.split()[0], "kinds": KINDS}


def is_warm() -> bool:
    """Whether a warm-up finished for exactly these sources, versions and kinds (its stamp says so)."""
    try:
        return json.loads(stamp_path().read_text()) == stamp()
    except (OSError, ValueError):
        return False


def main() -> None:
    from ..common.files import atomic_write
    from ..run.config import compose_train_config
    from ..run.train import train

    start = time.perf_counter()
    for kind in KINDS:
        with tempfile.TemporaryDirectory() as folder:
            train(compose_train_config(QUICK + kind), folder)
    atomic_write(stamp_path(), lambda tmp: tmp.write_text(json.dumps(stamp())))
    print(
        f"the fast engine's kernels compiled or loaded in {time.perf_counter() - start:.0f} s",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
