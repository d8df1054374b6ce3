"""One seed of the authors' DQN runner (junyaoshi/DeepRobots at 6402b0b), run as committed.

    <throwaway venv>/bin/python experiments/authors_runner/run_seed.py SRC SEED OUT_DIR [--episodes 10]

SRC is the runner's source tree with `deeprobots_6402b0b.patch` applied (tf_keras for Keras 2, the
Agg backend, one batched predict in place of eight per state). This file adds only what the runner
lacks: the seed (Python's `random`, numpy and TensorFlow), one TensorFlow thread, and the result.
The runner itself is executed unchanged with `DQN/DQN_runner.py --episodes 10` (5,000 iterations);
its own greedy rollout (200 actions of 8 s from the start shape) is read back from its
`policy_rollout.csv` and written to OUT_DIR/seed_<SEED>.json (a temporary file, then a rename), so
an interrupted study loses at most the seed that was running.

This file runs in the throwaway venv (tensorflow-cpu, tf-keras); `rollout_result` is plain Python
so that the package's tests can read a rollout without TensorFlow.
"""

from __future__ import annotations

import csv
import json
import os
import sys
import time
from pathlib import Path

RUNNER = "DQN/DQN_runner.py"


def rollout_result(csv_path: Path) -> dict:
    """The runner's greedy rollout, row per action [x, y, theta, a1, a2, a1dot, a2dot] (its first row
    the start): dx, the final pose and the joint angles visited."""
    rows = [[float(v) for v in row] for row in csv.reader(csv_path.open()) if row]
    x, y, theta, a1, a2 = (list(col) for col in list(zip(*rows))[:5])
    return {
        "actions": len(rows) - 1,
        "dx": x[-1] - x[0],
        "dy": y[-1] - y[0],
        "final_theta": theta[-1],
        "a1": a1,
        "a2": a2,
    }


def main() -> None:
    src, seed, out = Path(sys.argv[1]).resolve(), int(sys.argv[2]), Path(sys.argv[3]).resolve()
    episodes = sys.argv[sys.argv.index("--episodes") + 1] if "--episodes" in sys.argv else "10"
    work = out / "work" / f"seed_{seed}"
    work.mkdir(parents=True, exist_ok=True)
    os.chdir(work)  # the runner writes its Trials/ folder into the working directory

    import random

    import numpy as np
    import tensorflow as tf

    tf.config.threading.set_intra_op_parallelism_threads(1)
    tf.config.threading.set_inter_op_parallelism_threads(1)
    random.seed(seed)
    np.random.seed(seed)
    tf.random.set_seed(seed)

    sys.path.insert(0, str(src))
    sys.argv = [RUNNER, "--episodes", episodes, "--trial_num", str(seed)]
    start = time.time()
    import runpy

    log = (work / "runner.log").open("w")
    sys.stdout = sys.stderr = log  # the runner prints several lines an iteration
    try:
        runpy.run_path(str(src / RUNNER), run_name="__main__")
    finally:
        sys.stdout, sys.stderr = sys.__stdout__, sys.__stderr__
        log.close()
    wall = time.time() - start
    # the runner catches an exception in training, prints it and still rolls out: keep it visible
    text = (work / "runner.log").read_text()
    error = None
    if "Traceback" in text:
        after = text[text.index("Traceback") :].splitlines()[1:]
        error = next(line for line in after if line and not line.startswith(" "))
    (rollout,) = sorted(work.glob(f"Trials/Trial_{seed}_*/policy_rollout_results/*/policy_rollout.csv"))
    result = {"seed": seed, "episodes": int(episodes), "wall_seconds": wall, "training_error": error}
    result.update(rollout_result(rollout))
    tmp = out / f"seed_{seed}.json.tmp"
    tmp.write_text(json.dumps(result, indent=1))
    tmp.replace(out / f"seed_{seed}.json")
    print(f"seed {seed}: dx {result['dx']:.2f} in {result['actions']} actions, {wall:.0f} s, error: {error}")


if __name__ == "__main__":
    main()
