"""The benchmark suite: one markdown table, every comparison measured side by side in this run.

    python experiments/bench.py [--iterations 5000] [--quick]

1. env step: `step` single and batched (K = 64) against scipy odeint over 11 points (the released
   code's method) and the solve_ivp DOP853 reference (time per step and error);
2. one Algorithm 1 iteration end to end, single seed, this project against Stable-Baselines3's DQN
   on the same registered env and settings (buffer 250, learning_starts 50, batch 8, gamma 0.99,
   target_update_interval 20, RMSprop lr 2e-4, net_arch [50, 10], train_freq 1, gradient_steps 1),
   one torch thread each;
3. the seed batch: time per seed-iteration for K = 1, 8, 32, 128 seeds in lockstep;
4. peak resident memory of a default 5,000-iteration training run (a fresh process).
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).parent))
import bench_step  # noqa: E402

from snake_dqn.config import compose_train_config  # noqa: E402
from snake_dqn.robots import Swimmer, WheeledSnake  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
ENV_ID = "snake_dqn/WheeledSnake-v0"


def snake_dqn_iteration(iterations: int, n_seeds: int = 1) -> float:
    """Seconds per iteration (per seed-iteration with n_seeds) of Algorithm 1, nothing but training."""
    from snake_dqn.train import train

    episodes = max(1, iterations // 500)
    cfg = compose_train_config(
        [
            "robot=wheeled",
            "task=forward",
            f"agent.episodes={episodes}",
            f"n_seeds={n_seeds}",
            "eval_every=0",
            "checkpoint_every=0",
            "progress=false",
            "write_gait_figure=false",
            "task.eval_duration=2",
        ]
    )
    with tempfile.TemporaryDirectory() as tmp:
        metrics = train(cfg, tmp)
    return metrics[0]["wall_seconds"] / (episodes * 500) / n_seeds


def sb3_iteration(iterations: int) -> float:
    """Seconds per environment step of Stable-Baselines3's DQN with the paper's settings."""
    import gymnasium as gym
    from stable_baselines3 import DQN

    env = gym.make(ENV_ID, task="forward")
    model = DQN(
        "MlpPolicy",
        env,
        learning_rate=2e-4,
        buffer_size=250,
        learning_starts=50,
        batch_size=8,
        gamma=0.99,
        train_freq=1,
        gradient_steps=1,
        target_update_interval=20,
        exploration_fraction=0.5,
        exploration_final_eps=0.1,
        seed=0,
        device="cpu",
        verbose=0,
        policy_kwargs={
            "net_arch": [50, 10],
            "optimizer_class": torch.optim.RMSprop,
            "optimizer_kwargs": {"alpha": 0.9, "eps": 1e-7},
        },
    )
    start = time.perf_counter()
    model.learn(total_timesteps=iterations, progress_bar=False)
    return (time.perf_counter() - start) / iterations


def peak_memory_mb() -> float:
    """Peak resident memory (MB) of a default training run in a fresh process."""
    with tempfile.TemporaryDirectory() as tmp:
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        subprocess.run(
            [
                sys.executable,
                "-m",
                "snake_dqn.train",
                "robot=wheeled",
                "task=forward",
                "progress=false",
                f"hydra.run.dir={tmp}/run",
            ],
            cwd=REPO,
            check=True,
            capture_output=True,
        )
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    if peak <= before:
        raise RuntimeError("could not measure the child's peak memory")
    return peak / 1024.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--iterations", type=int, default=5000, help="iterations of the Algorithm 1 comparison"
    )
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    cpu = platform.processor() or platform.machine()
    print(
        f"Machine: {cpu}, {torch.get_num_threads()} torch thread, Python {platform.python_version()}, "
        f"torch {torch.__version__}, numpy {np.__version__}\n"
    )

    print("### 1. Environment step\n")
    print(bench_step.HEADER)
    steps = 5 if args.quick else 20
    for name, robot, duration in [("wheeled", WheeledSnake(), 2.0), ("swimmer", Swimmer(), 4.0)]:
        for label, micros, speedup, err, accuracy in bench_step.bench(name, robot, duration, steps, rng):
            acc = "" if accuracy is None else f"{accuracy:.3g}x"
            print(f"| {label} | {micros:.1f} | {speedup:.1f}x | {err:.2e} | {acc} |")

    iterations = 1000 if args.quick else args.iterations
    # The fastest of three runs each: timing noise on a shared machine only ever adds time.
    repeats = 1 if args.quick else 3
    ours = min(snake_dqn_iteration(iterations) for _ in range(repeats))
    sb3 = min(sb3_iteration(iterations) for _ in range(repeats))
    print(
        f"\n### 2. One Algorithm 1 iteration ({iterations} iterations, wheeled forward, one seed, "
        f"fastest of {repeats} runs)\n"
    )
    print("| implementation | time per iteration (us) | ratio to Stable-Baselines3 |")
    print("|---|---:|---:|")
    print(f"| snake_dqn | {ours * 1e6:.1f} | {ours / sb3:.3f}x |")
    print(f"| Stable-Baselines3 DQN | {sb3 * 1e6:.1f} | 1.000x |")

    print("\n### 3. Seeds in lockstep (wheeled forward)\n")
    print("| seeds K | time per seed-iteration (us) | ratio to Stable-Baselines3's iteration |")
    print("|---:|---:|---:|")
    batch_iterations = 500 if args.quick else 1000
    for k in (1, 8, 32, 128):
        per = min(snake_dqn_iteration(batch_iterations, n_seeds=k) for _ in range(repeats))
        print(f"| {k} | {per * 1e6:.1f} | {per / sb3:.4f}x (1/{sb3 / per:.0f}) |")

    print("\n### 4. Memory\n")
    print(
        f"Peak resident memory of `python -m snake_dqn.train robot=wheeled task=forward` (5,000 iterations): "
        f"{peak_memory_mb():.0f} MB"
    )
    json.dump({"ours_us": ours * 1e6, "sb3_us": sb3 * 1e6}, sys.stderr)


if __name__ == "__main__":
    main()
