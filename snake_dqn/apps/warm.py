"""Compile the fast engine's kernels into numba's cache: `python -m snake_dqn.apps.warm`.

`make install` runs it, as pip compiles a package's .pyc files at install: numba compiles a kernel
for each kind of network and update the first time one runs (15-30 s each on this 2-core machine)
and caches it beside its source, so a user's first training, and the test suite on a fresh clone,
load the kernels instead (about 3 s). Each configuration below trains for a few iterations in a
temporary folder (the yardstick's cache, snake_dqn.common.disk_cache, keeps its tasks' solves). A
kernel source changed later compiles again on its first use, as numba's cache always does.
"""

from __future__ import annotations

import sys
import tempfile
import time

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


def main() -> None:
    from ..run.config import compose_train_config
    from ..run.train import train

    start = time.perf_counter()
    for kind in KINDS:
        with tempfile.TemporaryDirectory() as folder:
            train(compose_train_config(QUICK + kind), folder)
    print(
        f"the fast engine's kernels compiled or loaded in {time.perf_counter() - start:.0f} s",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
