"""The benchmark suite: one markdown table, every comparison measured side by side in this run.

    python experiments/bench.py [--iterations 5000] [--quick]

1. env step: `step` single and batched (K = 64) against scipy odeint over 11 points (the released
   code's method) and the solve_ivp DOP853 reference (time per step and error);
2. one Algorithm 1 iteration end to end, single seed, this project against Stable-Baselines3's DQN
   on the same registered env and settings (buffer 250, learning_starts 50, batch 8, gamma 0.99,
   target_update_interval 20, RMSprop lr 2e-4, net_arch [50, 10], train_freq 1, gradient_steps 1),
   one torch thread each;
3. the seed batch: time per seed-iteration for K = 1, 8, 32, 128, 256 seeds in lockstep;
4. peak resident memory of a default 5,000-iteration training run (a fresh process), which also
   gives the default run's own iterations_per_second (evaluations, checkpoints, TensorBoard included);
5. the engines: the torch engine (agent.engine=torch, autograd and torch.optim) one seed and K = 32,
   a reliable job (K = 32, 4 updates of 32) on either engine, K = 1024 in lockstep on either, the
   registered Gymnasium env's step on states seen before, and a default run's memory on either;
6. the performance issues' goals, each beside what this run measured: the 2M-iteration t_interval = 1
   run estimated from 20,000 of its iterations, Table 1's training time summed over its eight jobs;
7. the fast engine's compiled kernels: their compile time with an empty cache and from the cache.
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).parent))
import bench_step  # noqa: E402

from snake_dqn.robots import Swimmer, WheeledSnake  # noqa: E402
from snake_dqn.run.config import compose_train_config  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
ENV_ID = "snake_dqn/WheeledSnake-v0"


def snake_dqn_iteration(
    iterations: int, n_seeds: int = 1, overrides=("robot=wheeled", "task=forward")
) -> float:
    """Seconds per iteration (per seed-iteration with n_seeds) of Algorithm 1, nothing but training."""
    from snake_dqn.train import train

    episodes = max(1, iterations // 500)
    cfg = compose_train_config(
        [
            *overrides,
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


def table1_training_seconds() -> float:
    """Training seconds of `make reproduce-table1`'s first part: the eight robot x task jobs at Table 1's
    settings with 5 seeds each, summed (one after another here; the make target runs two at once)."""
    from snake_dqn.train import train

    total = 0.0
    for robot in ("wheeled", "swimmer"):
        for task in ("forward", "backward", "rotate_left", "rotate_right"):
            cfg = compose_train_config(
                [
                    "+variant=table1",
                    f"robot={robot}",
                    f"task={task}",
                    "n_seeds=5",
                    "progress=false",
                    "write_gait_figure=false",
                    "checkpoint_every=0",
                ]
            )
            with tempfile.TemporaryDirectory() as tmp:
                total += train(cfg, tmp)[0]["wall_seconds"]
    return total


def sb3_iteration(iterations: int) -> float:
    """Seconds per environment step of Stable-Baselines3's DQN with the paper's settings."""
    import gymnasium as gym
    from stable_baselines3 import DQN
    from stable_baselines3.common.logger import Logger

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
    # a logger that writes nowhere, as verbose=0's does, without its empty SB3-<time> folder in the
    # system's temporary folder for every call
    model.set_logger(Logger(folder=None, output_formats=[]))
    start = time.perf_counter()
    model.learn(total_timesteps=iterations, progress_bar=False)
    return (time.perf_counter() - start) / iterations


def default_run(engine: str = "fast") -> tuple[float, float, float | None]:
    """A default training run (on `engine`) in a fresh process: its peak resident memory (MB, as the
    run itself records it in metrics.json, before the final gait figure: a parent's RUSAGE_CHILDREN
    can count the forked copy of a large parent), the seconds per iteration its metrics.json reports
    (evaluations, checkpoints and TensorBoard included), and the whole process's peak by GNU time's
    %M, the gait figure included (None where /usr/bin/time is missing; time itself is the child
    forked from here, so the run's own peak is counted from its execve on)."""
    gnu_time = Path("/usr/bin/time")
    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / "maxrss"
        prefix = [str(gnu_time), "-f", "%M", "-o", str(report)] if gnu_time.exists() else []
        subprocess.run(
            [
                *prefix,
                sys.executable,
                "-m",
                "snake_dqn.train",
                "robot=wheeled",
                "task=forward",
                "progress=false",
                f"agent.engine={engine}",
                f"hydra.run.dir={tmp}/run",
            ],
            cwd=REPO,
            check=True,
            capture_output=True,
        )
        metrics = json.loads((Path(tmp) / "run" / "metrics.json").read_text())  # one seed: in the run dir
        whole = float(report.read_text().split()[-1]) / 1024 if prefix else None  # kB, as metrics.json's MB
    return metrics["peak_memory_mb"], 1.0 / metrics["iterations_per_second"], whole


def memory_line(peak: float, whole: float | None) -> str:
    shown = f"{peak:.0f} MB by its metrics.json"
    return (
        shown
        if whole is None
        else f"{shown}, {whole:.0f} MB by `/usr/bin/time -f %M` (the gait figure included)"
    )


def step_section(rng, steps: int) -> list[tuple]:
    """1. The exact step against odeint and DOP853; returns the table's rows."""
    print("### 1. Environment step\n")
    print(bench_step.HEADER)
    step_rows = []
    for name, robot, duration in [("wheeled", WheeledSnake(), 2.0), ("swimmer", Swimmer(), 4.0)]:
        rows = bench_step.bench(name, robot, duration, steps, rng)
        step_rows += rows
        for label, micros, speedup, err, accuracy in rows:
            acc = "" if accuracy is None else f"{accuracy:.3g}x"
            print(f"| {label} | {micros:.1f} | {speedup:.1f}x | {err:.2e} | {acc} |")
    return step_rows


def iteration_section(iterations: int, repeats: int) -> tuple[float, float]:
    """2. One Algorithm 1 iteration against Stable-Baselines3's; returns both, in seconds."""
    # The fastest of several runs each: timing noise on a shared machine only ever adds time.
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
    return ours, sb3


def lockstep_section(iterations: int, repeats: int, sb3: float) -> dict[int, float]:
    """3. Seconds per seed-iteration for K seeds in lockstep."""
    print("\n### 3. Seeds in lockstep (wheeled forward)\n")
    print("| seeds K | time per seed-iteration (us) | ratio to Stable-Baselines3's iteration |")
    print("|---:|---:|---:|")
    per_seed = {}
    for k in (1, 8, 32, 128, 256):
        per = per_seed[k] = min(snake_dqn_iteration(iterations, n_seeds=k) for _ in range(repeats))
        print(f"| {k} | {per * 1e6:.1f} | {per / sb3:.4f}x (1/{sb3 / per:.0f}) |")
    return per_seed


def default_run_section(sb3: float) -> tuple[float, float]:
    """4. A default run's peak memory and its own seconds per iteration."""
    print("\n### 4. A default run\n")
    peak, default_iteration, whole = default_run()
    print(
        f"`python -m snake_dqn.train robot=wheeled task=forward` (5,000 iterations, a fresh process): peak "
        f"resident memory {memory_line(peak, whole)}; {default_iteration * 1e6:.0f} us per iteration "
        "by its metrics.json "
        f"(evaluations, checkpoints and TensorBoard included), {default_iteration / sb3:.3f}x "
        "Stable-Baselines3's"
    )
    return peak if whole is None else max(peak, whole), default_iteration


GYM_IDS = {
    "wheeled": "snake_dqn/WheeledSnake-v0",
    "swimmer": "snake_dqn/Swimmer-v0",
    "CartPole": "CartPole-v1",
}


def gym_step_timer(env_id: str, steps: int = 2000):
    """A function giving the seconds per `step` of `gym.make(env_id)` (the wrappers gym.make adds for
    every env included) over one random walk of `steps` actions, episode i reset with seed i, resets
    not timed. The walk is the same at every call, so after the first one (which the timer makes)
    every step of ours is from a state seen before."""
    import gymnasium as gym

    import snake_dqn.envs  # noqa: F401  (registers the environments)

    env = gym.make(env_id, **({} if env_id.startswith("CartPole") else {"task": "forward"}))
    rng = np.random.default_rng(0)
    actions = [int(a) for a in rng.integers(env.action_space.n, size=steps)]
    step, clock = env.step, time.perf_counter

    def walk() -> float:
        episode, i, total = 0, 0, 0.0
        while i < steps:
            env.reset(seed=episode)
            start = clock()
            while i < steps:
                _, _, terminated, truncated, _ = step(actions[i])
                i += 1
                if terminated or truncated:
                    break
            total += clock() - start
            episode += 1
        return total / steps

    walk()  # ours: the memo warm
    return walk


def gym_env_steps(rounds: int = 5, steps: int = 2000) -> dict[str, float]:
    """Seconds per `step` through gym.make of both registered envs and CartPole-v1, side by side:
    the fastest of `rounds` walks each, the envs taking turns so that load on the machine falls on
    all of them alike."""
    timers = {name: gym_step_timer(env_id, steps) for name, env_id in GYM_IDS.items()}
    best = dict.fromkeys(timers, float("inf"))
    for _ in range(rounds):
        for name, walk in timers.items():
            best[name] = min(best[name], walk())
    return best


def gym_section(odeint_us: dict | None = None) -> dict[str, float]:
    """The registered Gymnasium envs' `step` beside CartPole-v1's, both through gym.make."""
    per = gym_env_steps()
    gym_table(per, odeint_us)
    return per


def gym_table(per: dict[str, float], odeint_us: dict | None = None) -> None:
    print(
        "\n| through `gym.make`, states seen before | `step` (us) | ratio to CartPole-v1's `step` "
        "(goal <= 2x) | speed-up vs odeint-11 |"
    )
    print("|---|---:|---:|---:|")
    for name in ("wheeled", "swimmer", "CartPole"):
        ratio = per[name] / per["CartPole"]
        speedup = (
            ""
            if odeint_us is None or name not in odeint_us
            else f"{odeint_us[name] / (per[name] * 1e6):.1f}x"
        )
        print(f"| {GYM_IDS[name]} | {per[name] * 1e6:.2f} | {ratio:.2f}x | {speedup} |")


def engines_section(iterations: int, repeats: int, sb3: float, odeint_us: dict) -> dict:
    """5. The torch engine beside the fast one, the reliable job, K = 1024, the Gym env's step."""
    print("\n### 5. The engines\n")
    print("| what | fast engine (us) | torch engine (us) | fast / SB3 | torch / SB3 |")
    print("|---|---:|---:|---:|---:|")
    reliable = ("+variant=reliable", "robot=wheeled", "task=forward")
    cases = [
        ("one seed, per iteration", 1, ("robot=wheeled", "task=forward"), iterations),
        ("K = 32, per seed-iteration", 32, ("robot=wheeled", "task=forward"), 1000),
        ("a reliable job (K = 32, 4 updates of 32), per seed-iteration", 32, reliable, 1000),
        ("K = 1024, per seed-iteration", 1024, ("robot=wheeled", "task=forward"), 500),
    ]
    out = {}
    for label, k, overrides, n in cases:
        times = {}
        for engine in ("fast", "torch"):
            runs = 1 if k == 1024 else repeats
            times[engine] = min(
                snake_dqn_iteration(n, k, (*overrides, f"agent.engine={engine}")) for _ in range(runs)
            )
        out[label] = times
        print(
            f"| {label} | {times['fast'] * 1e6:.1f} | {times['torch'] * 1e6:.1f} | "
            f"{times['fast'] / sb3:.4f}x (1/{sb3 / times['fast']:.0f}) | "
            f"{times['torch'] / sb3:.4f}x (1/{sb3 / times['torch']:.0f}) |"
        )
    gym_steps = gym_section(odeint_us)
    out.update({f"gym {name}": per for name, per in gym_steps.items()})
    print()
    out["memory"] = memory_section()
    return out


def memory_section() -> dict[str, float]:
    """A default run's peak resident memory on either engine, each a fresh process."""
    memory = {}
    for engine in ("fast", "torch"):
        peak, _, whole = default_run(engine)
        memory[engine] = peak if whole is None else max(peak, whole)
        print(
            f"Peak resident memory of a default run (robot=wheeled task=forward), {engine} engine: "
            f"{memory_line(peak, whole)} (goal <= 400 MB)."
        )
    return memory


COMPILE_PROBE = """
import time
start = time.perf_counter()
from snake_dqn.run.config import compose_train_config
from snake_dqn.train import train
import tempfile
for extra in ([], ["+variant=reliable"]):  # RMSprop and plain max; Adam, Double DQN, minibatch 32
    cfg = compose_train_config(["robot=wheeled", "task=forward", "agent.episodes=1",
        "agent.iterations_per_episode=100", "eval_every=0", "checkpoint_every=0", "progress=false",
        "write_gait_figure=false", "task.eval_duration=2", *extra])
    with tempfile.TemporaryDirectory() as tmp:
        train(cfg, tmp)
print(time.perf_counter() - start)
"""


def compile_section() -> dict[str, float]:
    """The fast engine's compiled kernels (numba): two short runs in a fresh process, once with an
    empty cache (every kernel compiled) and once more from the cache it wrote."""
    import os

    print("\n### 7. The fast engine's kernels: compile time\n")
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        for label in ("cold: every kernel compiled", "cached: loaded from the cache"):
            done = subprocess.run(
                [sys.executable, "-c", COMPILE_PROBE],
                cwd=REPO,
                env=env,
                capture_output=True,
                text=True,
                check=True,
            )
            out[label] = float(done.stdout.strip().splitlines()[-1])
    print("| two 100-iteration runs in a fresh process (RMSprop; Adam with Double DQN) | seconds |")
    print("|---|---:|")
    for label, seconds in out.items():
        print(f"| {label} | {seconds:.1f} |")
    print(
        "\nThe cache lives beside the package (numba's cache=True, `snake_dqn/dqn/__pycache__/`), so a "
        "machine compiles once; NUMBA_CACHE_DIR moves it."
    )
    return out


def goals(step_rows, sb3, per_seed, default_iteration, peak, long_iterations) -> list[tuple]:
    """5. Every goal of the performance issue as (label, target, value, met or None, unit); the
    2M-iteration run estimated from `long_iterations` of its iterations."""
    long_overrides = ("robot=swimmer", "task=forward", "robot.t_interval=1.0")
    long_run = snake_dqn_iteration(long_iterations, overrides=long_overrides) * 2_000_000
    table1 = table1_training_seconds()
    kinds = {"cold": "`step`, single", "batched": "`step`, batch", "memo": "StepMemo"}
    by = {
        kind: {row[0].split()[0]: row for row in step_rows if text in row[0]} for kind, text in kinds.items()
    }
    worst_error = max(row[3] for row in step_rows if "`step`" in row[0] or "StepMemo" in row[0])
    default_ratio, lockstep_ratio = default_iteration / sb3, per_seed[32] / sb3
    return [
        ("one seed, a default run, per iteration", "<= 0.10x SB3", default_ratio, default_ratio <= 0.10, "x"),
        (
            "K = 32 in lockstep, per seed-iteration",
            "<= 1/50 of SB3",
            lockstep_ratio,
            lockstep_ratio <= 1 / 50,
            "x",
        ),
        ("K = 256 in lockstep, per seed-iteration", "reported", per_seed[256] / sb3, None, "x"),
        *[
            (
                f"{name} step, cold, {label}",
                ">= 20x odeint-11",
                by[kind][name][2],
                by[kind][name][2] >= 20,
                "x",
            )
            for kind, label in (("cold", "single"), ("batched", "batch of 64"))
            for name in ("wheeled", "swimmer")
        ],
        *[
            (
                f"{name} step as training uses it (memo)",
                ">= 200x odeint-11",
                by["memo"][name][2],
                by["memo"][name][2] >= 200,
                "x",
            )
            for name in ("wheeled", "swimmer")
        ],
        ("step error against DOP853", "<= 1e-9", worst_error, worst_error <= 1e-9, "e"),
        (
            f"2M-iteration t_interval = 1 run (from {long_iterations} iterations)",
            "<= 300 s",
            long_run,
            long_run <= 300,
            "s",
        ),
        ("Table 1's training, 8 jobs x 5 seeds, summed", "<= 60 s", table1, table1 <= 60, "s"),
        ("peak memory of a default run", "<= 400 MB", peak, peak <= 400, "MB"),
    ]


def engine_goals(engines: dict, sb3: float, odeint_us: dict) -> list[tuple]:
    """The learner issue's goals (#19) from the engines section."""
    one, k32 = engines["one seed, per iteration"], engines["K = 32, per seed-iteration"]
    reliable = engines["a reliable job (K = 32, 4 updates of 32), per seed-iteration"]
    k1024 = engines["K = 1024, per seed-iteration"]
    gym = {r: odeint_us[r] / (engines[f"gym {r}"] * 1e6) for r in ("wheeled", "swimmer")}
    memory = max(engines["memory"].values())
    return [
        (
            "fast engine, a reliable job, per seed-iteration",
            "<= 1/25 of SB3",
            reliable["fast"] / sb3,
            reliable["fast"] / sb3 <= 1 / 25,
            "x",
        ),
        (
            "torch engine, one seed, per iteration",
            "<= 0.75x SB3",
            one["torch"] / sb3,
            one["torch"] / sb3 <= 0.75,
            "x",
        ),
        (
            "torch engine, K = 32, per seed-iteration",
            "<= 1/25 of SB3",
            k32["torch"] / sb3,
            k32["torch"] / sb3 <= 1 / 25,
            "x",
        ),
        ("K = 1024 in lockstep, fast engine", "reported", k1024["fast"] / sb3, None, "x"),
        ("K = 1024 in lockstep, torch engine", "reported", k1024["torch"] / sb3, None, "x"),
        *[
            (
                f"registered Gymnasium env step, {r}, states seen before",
                ">= 200x odeint-11",
                gym[r],
                gym[r] >= 200,
                "x",
            )
            for r in ("wheeled", "swimmer")
        ],
        *[
            (
                f"registered Gymnasium env step through gym.make, {r}, states seen before",
                "<= 2x CartPole-v1's, same run",
                engines[f"gym {r}"] / engines["gym CartPole"],
                engines[f"gym {r}"] / engines["gym CartPole"] <= 2,
                "x",
            )
            for r in ("wheeled", "swimmer")
        ],
        ("peak memory of a default run, either engine", "<= 400 MB", memory, memory <= 400, "MB"),
    ]


#: the goals of issue 34 (the one-seed path without Python per step): ratios to SB3's iteration,
#: seconds for the 2M-iteration run, the Gym step's ratio to CartPole's, MB, the update's share of the
#: matmul rate
ISSUE34_TARGETS = {
    "default": 0.05,
    "k32": 1 / 60,
    "reliable": 1 / 20,
    "long": 120.0,
    "torch_one": 0.5,
    "torch_k32": 1 / 40,
    "gym": 2.0,
    "memory": 400.0,
    "update_share": 0.5,
}

RELIABLE = ("+variant=reliable", "robot=wheeled", "task=forward")


def update_flops(widths: list[int], n_actions: int, batch: int, double: bool) -> int:
    """Floating-point operations of the matmuls in one minibatch update of one seed (a multiply-add
    is 2), the first layer counted on the whole input (state and action) as an unfused dense layer:
    the target's all-actions forward pass through Q-hat (and through Q too with Double DQN), Q(s, a)'s
    forward pass, and its backward pass (every weight's gradient, every input's but the first
    layer's). The optimizer's elementwise pass and the activations are not counted."""
    forward = sum(2 * a * b for a, b in zip(widths[:-1], widths[1:]))
    target = (2 if double else 1) * batch * n_actions * forward
    backward = batch * (2 * forward - 2 * widths[0] * widths[1])
    return target + batch * forward + backward


def timed_updates(iterations: int, n_seeds: int, overrides) -> dict:
    """A training run (snake_dqn_iteration's) with the fast engine's `FastLearner.update` timed: its
    seconds per seed-iteration, the updates per iteration, and the shapes it ran on."""
    from snake_dqn.dqn import fast_engine

    original, spent, seen = fast_engine.FastLearner.update, [0.0, 0], {}

    def update(self, memory, index, lr):
        start = time.perf_counter()
        out = original(self, memory, index, lr)
        spent[0] += time.perf_counter() - start
        spent[1] += 1
        seen.update(
            widths=[self.q.weights[0].shape[1], *(w.shape[2] for w in self.q.weights)],
            n_actions=len(self.q.action_values),
            batch=index.shape[1],
            double=bool(self.cfg.double),
        )
        return out

    fast_engine.FastLearner.update = update
    try:
        per_seed_iteration = snake_dqn_iteration(iterations, n_seeds, (*overrides, "agent.engine=fast"))
    finally:
        fast_engine.FastLearner.update = original
    total_iterations = max(1, iterations // 500) * 500
    return {
        **seen,
        "update_seconds": spent[0] / (total_iterations * n_seeds),
        "updates_per_iteration": spent[1] / total_iterations,
        "iteration_seconds": per_seed_iteration,
        "n_seeds": n_seeds,
    }


def matmul_plan(widths: list[int], n_actions: int, batch: int, double: bool, n_seeds: int) -> list:
    """Every matmul that `update_flops` counts, for `n_seeds` seeds at once, as (left, right, out)
    float32 arrays (random operands, kept output buffers; the transposes are views)."""
    rng = np.random.default_rng(0)

    def rand(*shape):
        return rng.random(shape, dtype=np.float32)

    weights = [rand(n_seeds, a, b) for a, b in zip(widths[:-1], widths[1:])]
    rows_all, rows = batch * n_actions, batch
    plan = []
    for _ in range(2 if double else 1):  # the target's all-actions pass
        x = rand(n_seeds, rows_all, widths[0])
        for w in weights:
            out = np.empty((n_seeds, rows_all, w.shape[2]), np.float32)
            plan.append((x, w, out))
            x = out
    x, activations = rand(n_seeds, rows, widths[0]), []
    for w in weights:  # Q(s, a) forward
        activations.append(x)
        out = np.empty((n_seeds, rows, w.shape[2]), np.float32)
        plan.append((x, w, out))
        x = out
    delta = rand(n_seeds, rows, widths[-1])
    for i in reversed(range(len(weights))):  # backward: dW = h^T delta, then delta W^T
        grad_w = np.empty((n_seeds, widths[i], widths[i + 1]), np.float32)
        plan.append((activations[i].transpose(0, 2, 1), delta, grad_w))
        if i > 0:
            grad_in = np.empty((n_seeds, rows, widths[i]), np.float32)
            plan.append((delta, weights[i].transpose(0, 2, 1), grad_in))
            delta = grad_in
    return plan


def matmul_seconds(widths: list[int], n_actions: int, batch: int, double: bool, n_seeds: int,
                   repeats: int = 200) -> dict[str, float]:  # fmt: skip
    """Seconds of one update's matmuls for all `n_seeds` seeds (matmul_plan: the shapes
    `update_flops` counts), float32, this process's threads (one: matmul_seconds_one_core), by
    numpy's and by torch's batched matmul, the fastest of `repeats` each."""
    plan = matmul_plan(widths, n_actions, batch, double, n_seeds)
    libraries = {
        "numpy": (np.matmul, plan),
        "torch": (torch.matmul, [tuple(torch.from_numpy(a) for a in step) for step in plan]),
    }
    best = {}
    for name, (matmul, steps) in libraries.items():
        best[name] = float("inf")
        for _ in range(repeats):
            start = time.perf_counter()
            for left, right, out in steps:
                matmul(left, right, out=out)
            best[name] = min(best[name], time.perf_counter() - start)
    return best


def matmul_seconds_one_core(shape: dict, n_seeds: int) -> dict[str, float]:
    """matmul_seconds in a fresh process with one thread for every BLAS and for torch (so the rate
    is one core's, whatever this process's libraries have set up)."""
    import os

    one = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
    done = subprocess.run(
        [sys.executable, __file__, "--matmul-probe", json.dumps({**shape, "n_seeds": n_seeds})],
        cwd=REPO,
        env={**os.environ, **one},
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def update_share(iterations: int = 1000, n_seeds: int = 32) -> dict:
    """Issue 34's last goal: a reliable job's update (the fast engine, K = 32) against this machine's
    float32 matmul rate on the same shapes, both measured here: flops per seed-iteration, the
    update's seconds per seed-iteration, the rates (flop/s) and the update's share of the matmul's."""
    run = timed_updates(iterations, n_seeds, RELIABLE)
    shape = {k: run[k] for k in ("widths", "n_actions", "batch", "double")}
    per_update = update_flops(**shape)
    flops = per_update * run["updates_per_iteration"]
    matmul = matmul_seconds_one_core(shape, n_seeds)
    rates = {f"matmul {name}": per_update * n_seeds / seconds for name, seconds in matmul.items()}
    rates["matmul"] = max(rates.values())  # the machine's rate: the faster library on these shapes
    rates["update"] = flops / run["update_seconds"]
    return {**run, "flops": flops, "rates": rates, "share": rates["update"] / rates["matmul"]}


def update_share_lines(u: dict) -> None:
    widths = "-".join(map(str, u["widths"]))
    print(
        f"\nA reliable job's update (fast engine, K = {u['n_seeds']}, network {widths}, "
        f"{u['n_actions']} actions, minibatch {u['batch']}, {u['updates_per_iteration']:.0f} updates an "
        f"iteration, Double DQN {u['double']}): {u['flops'] / 1e6:.2f} Mflop of matmuls per "
        f"seed-iteration in {u['update_seconds'] * 1e6:.1f} us of update "
        f"({u['iteration_seconds'] * 1e6:.1f} us the whole seed-iteration), "
        f"{u['rates']['update'] / 1e9:.1f} GFlop/s; float32 batched matmul on the same shapes, all "
        f"seeds at once, {torch.get_num_threads()} thread: numpy {u['rates']['matmul numpy'] / 1e9:.1f}, "
        f"torch {u['rates']['matmul torch'] / 1e9:.1f} GFlop/s: the update runs at {u['share']:.0%} of "
        "the faster (goal >= 50%)."
    )


def config_flops(overrides) -> float:
    """Matmul flops per seed-iteration of a config (`update_flops` times its updates per iteration,
    plus the greedy action's all-actions forward pass), from its composed settings, and its
    iterations."""
    from snake_dqn.envs import SnakeEnv
    from snake_dqn.run.config import env_kwargs

    cfg = compose_train_config(list(overrides))
    env = SnakeEnv(**env_kwargs(cfg))
    a = cfg.agent
    widths = [env.observation_space.shape[0] + env.robot.n_joints, *a.hidden, 1]
    n_actions = int(env.action_space.n)
    update = update_flops(widths, n_actions, a.minibatch_size, bool(a.double))
    act = n_actions * sum(2 * p * q for p, q in zip(widths[:-1], widths[1:]))
    return a.updates_per_iteration * update + act, a.episodes * a.iterations_per_episode


def ablation_flops() -> tuple[float, int]:
    """`make ablation`'s matmul flops (config_flops of every job of conf/experiment/ablation.yaml's
    sweep and of its mirror sweep, times the seeds) and its number of jobs."""
    import yaml

    conf = yaml.safe_load((REPO / "conf/experiment/ablation.yaml").read_text())
    params = conf["hydra"]["sweeper"]["params"]
    jobs = [
        (f"+variant={v}", f"robot={r}", f"task={t}")
        for v in params["+variant"].split(",")
        for r in params["robot"].split(",")
        for t in params["task"].split(",")
    ] + [("+variant=mirror", "robot=swimmer", f"task={t}") for t in params["task"].split(",")]
    total = 0.0
    for job in jobs:
        per_seed_iteration, iterations = config_flops(job)
        total += per_seed_iteration * iterations * conf["n_seeds"]
    return total, len(jobs)


#: a published FP32 rate for the scale estimate: NVIDIA A100's 19.5 TFLOP/s (non-tensor-core FP32)
GPU_FP32 = ("NVIDIA A100 (FP32, no tensor cores)", 19.5e12)


def scale_lines(update: dict) -> None:
    """The flop counts behind docs/benchmarks.md's estimates: the default config's (the K = 1024
    rows) per seed-iteration with what a GPU's published rate would make of K = 1024 and 8192, and
    make ablation's total against this run's update rate on the 2 cores."""
    default, _ = config_flops(("robot=wheeled", "task=forward"))
    name, rate = GPU_FP32
    at = {k: default * k / rate * 1e6 for k in (1024, 8192)}
    print(
        f"\nFlops (matmuls, update_flops): a default config's seed-iteration {default / 1e3:.0f} kflop; "
        f"at {name}'s published {rate / 1e12:.1f} TFLOP/s that arithmetic is {at[1024]:.1f} us an "
        f"iteration at K = 1024 and {at[8192]:.1f} us at K = 8192 (an estimate: no GPU here)."
    )
    total, jobs = ablation_flops()
    seconds = total / (2 * update["rates"]["update"])
    print(
        f"`make ablation` ({jobs} jobs x 32 seeds): {total / 1e12:.1f} Tflop of matmuls; at this run's "
        f"update rate ({update['rates']['update'] / 1e9:.1f} GFlop/s a core) on 2 cores, at least "
        f"{seconds / 60:.0f} minutes of arithmetic."
    )


def issue34_measure(iterations: int, repeats: int, long_iterations: int) -> dict:
    """The runs issue 34's goals are read from, side by side, the fastest of `repeats` each where a
    run is short (the same turn for each, so load on the machine falls on all alike): SB3's
    iteration, a one-seed iteration and K = 32 on either engine, a default run's iteration by its
    metrics.json (a fresh process), a reliable job (K = 32) per seed-iteration, the 2M-iteration
    t_interval = 1 run estimated from `long_iterations` of its iterations (seconds each); then the
    Gym envs' step beside CartPole's (gym_env_steps), a default run's peak memory on either engine
    (fresh processes) and a reliable job's update against the matmul rate (update_share)."""
    long_overrides = ("robot=swimmer", "task=forward", "robot.t_interval=1.0")
    torch_engine = ("robot=wheeled", "task=forward", "agent.engine=torch")
    memory = {}

    def default() -> float:
        peak, per_iteration, whole = default_run()
        memory["fast"] = peak if whole is None else max(peak, whole)
        return per_iteration

    runs = {
        "sb3": lambda: sb3_iteration(iterations),
        "one": lambda: snake_dqn_iteration(iterations),
        "default": default,
        "k32": lambda: snake_dqn_iteration(1000, 32),
        "reliable": lambda: snake_dqn_iteration(1000, 32, RELIABLE),
        "torch_one": lambda: snake_dqn_iteration(iterations, 1, torch_engine),
        "torch_k32": lambda: snake_dqn_iteration(1000, 32, torch_engine),
        "long": lambda: snake_dqn_iteration(long_iterations, overrides=long_overrides) * 2_000_000,
    }
    best = dict.fromkeys(runs, float("inf"))
    for turn in range(repeats):
        for name, run in runs.items():
            if turn == 0 or name not in ("default", "long"):
                best[name] = min(best[name], run())
    peak, _, whole = default_run("torch")
    memory["torch"] = peak if whole is None else max(peak, whole)
    return {**best, "gym": gym_env_steps(), "memory": memory, "update": update_share()}


def issue34_goals(m: dict) -> list[tuple]:
    """Every goal of issue 34's table as goals_section's rows, from issue34_measure's figures (or
    the same keys gathered from the whole bench)."""
    sb3, t = m["sb3"], ISSUE34_TARGETS
    ratio = {name: m[name] / sb3 for name in ("one", "default", "k32", "reliable", "torch_one", "torch_k32")}
    gym = {r: m["gym"][r] / m["gym"]["CartPole"] for r in ("wheeled", "swimmer")}
    rows = [
        ("fast engine, one seed, per iteration (issue 34)", "reported", ratio["one"], None, "x"),
        (
            "fast engine, one seed, a default run by its metrics.json (issue 34)",
            f"<= {t['default']}x SB3",
            ratio["default"],
            ratio["default"] <= t["default"],
            "x",
        ),
        ("fast engine, K = 32, per seed-iteration (issue 34)", "<= 1/60 of SB3", ratio["k32"],
         ratio["k32"] <= t["k32"], "x"),
        ("fast engine, a reliable job (K = 32), per seed-iteration (issue 34)", "<= 1/20 of SB3",
         ratio["reliable"], ratio["reliable"] <= t["reliable"], "x"),
        ("the 2M-iteration t_interval = 1 run (issue 34)", "<= 120 s", m["long"],
         m["long"] <= t["long"], "s"),
        ("torch engine, one seed, per iteration (issue 34)", "<= 0.5x SB3", ratio["torch_one"],
         ratio["torch_one"] <= t["torch_one"], "x"),
        ("torch engine, K = 32, per seed-iteration (issue 34)", "<= 1/40 of SB3", ratio["torch_k32"],
         ratio["torch_k32"] <= t["torch_k32"], "x"),
    ]  # fmt: skip
    rows += [
        (f"{GYM_IDS[r]} `step` through gym.make, states seen before (issue 34)",
         "<= 2x CartPole-v1's, same run", gym[r], gym[r] <= t["gym"], "x")
        for r in ("wheeled", "swimmer")
    ]  # fmt: skip
    rows += [
        (f"peak memory of a default run, {engine} engine, a fresh process (issue 34)", "<= 400 MB",
         m["memory"][engine], m["memory"][engine] <= t["memory"], "MB")
        for engine in ("fast", "torch")
    ]  # fmt: skip
    share = m["update"]["share"]
    rows.append(
        ("a reliable job's update against the single-core float32 matmul rate, same shapes (issue 34)",
         ">= 50%", share, share >= t["update_share"], "%")
    )  # fmt: skip
    return rows


def issue34_section(quick: bool) -> None:
    """`--only issue34`: the figures of every goal of issue 34 alone, side by side in one run."""
    m = issue34_measure(1000 if quick else 5000, 1 if quick else 3, 2000 if quick else 20000)
    print("| run | time (us per iteration or seed-iteration; s for the 2M run) | ratio to SB3 |")
    print("|---|---:|---:|")
    for name, label in (("sb3", "Stable-Baselines3 DQN, one iteration"), ("one", "one seed"),
                        ("default", "a default run, by its metrics.json"), ("k32", "K = 32"),
                        ("reliable", "a reliable job (K = 32)"), ("torch_one", "torch engine, one seed"),
                        ("torch_k32", "torch engine, K = 32")):  # fmt: skip
        print(f"| {label} | {m[name] * 1e6:.1f} | {m[name] / m['sb3']:.4f}x (1/{m['sb3'] / m[name]:.0f}) |")
    print(f"| the 2M-iteration t_interval = 1 run (estimated) | {m['long']:.0f} s | |")
    gym_table(m["gym"])
    print(
        "\nPeak resident memory of a default run (robot=wheeled task=forward, a fresh process, the larger "
        f"of metrics.json's and `/usr/bin/time -f %M`'s): fast engine {m['memory']['fast']:.0f} MB, "
        f"torch engine {m['memory']['torch']:.0f} MB."
    )
    update_share_lines(m["update"])
    scale_lines(m["update"])
    goals_section(issue34_goals(m))


def goals_section(rows: list[tuple]) -> None:
    print("\n### 6. The performance goals, measured in this run\n")
    print("| goal | target | this run | met |")
    print("|---|---|---:|---|")
    for label, target, value, met, unit in rows:
        shown = {"x": f"{value:.4g}x", "e": f"{value:.2e}", "s": f"{value:.0f} s", "MB": f"{value:.0f} MB",
                 "%": f"{value:.0%}"}  # fmt: skip
        print(f"| {label} | {target} | {shown[unit]} | {'-' if met is None else ('yes' if met else 'no')} |")
    print(
        "\n(`make ablation`'s 10-minute goal is retired (issue 34): it is bound by arithmetic on the 2 "
        "cores; its flop count and that bound are the scale lines above.)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--iterations", type=int, default=5000, help="iterations of the Algorithm 1 comparison"
    )
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run)")
    parser.add_argument(
        "--only",
        choices=("gym", "memory", "issue34", "update"),
        help="one measurement alone: the registered envs' step beside CartPole's, or a default run's "
        "peak memory on either engine, or every goal of issue 34 side by side, or a reliable job's "
        "update against the matmul rate (with the flop counts of the scale estimates)",
    )
    parser.add_argument("--matmul-probe", help=argparse.SUPPRESS)  # matmul_seconds_one_core's child
    args = parser.parse_args()
    torch.set_num_threads(1)
    if args.matmul_probe:
        print(json.dumps(matmul_seconds(**json.loads(args.matmul_probe))))
        return
    rng = np.random.default_rng(0)
    cpu = platform.processor() or platform.machine()
    print(
        f"Machine: {cpu}, {torch.get_num_threads()} torch thread, Python {platform.python_version()}, "
        f"torch {torch.__version__}, numpy {np.__version__}\n"
    )
    if args.only == "gym":
        gym_section()
        return
    if args.only == "memory":
        memory_section()
        return
    if args.only == "issue34":
        issue34_section(args.quick)
        return
    if args.only == "update":
        update = update_share()
        update_share_lines(update)
        scale_lines(update)
        return
    step_rows = step_section(rng, 5 if args.quick else 20)
    repeats = 1 if args.quick else 3
    ours, sb3 = iteration_section(1000 if args.quick else args.iterations, repeats)
    per_seed = lockstep_section(500 if args.quick else 1000, repeats, sb3)
    peak, default_iteration = default_run_section(sb3)
    odeint_us = {row[0].split()[0]: row[1] for row in step_rows if "odeint" in row[0]}
    engines = engines_section(1000 if args.quick else args.iterations, repeats, sb3, odeint_us)
    update = update_share()
    update_share_lines(update)
    scale_lines(update)
    long_iterations = 2000 if args.quick else 20000
    rows = goals(step_rows, sb3, per_seed, default_iteration, peak, long_iterations)
    one, k32 = engines["one seed, per iteration"], engines["K = 32, per seed-iteration"]
    issue34 = {"sb3": sb3, "one": ours, "default": default_iteration, "k32": per_seed[32],
               "reliable": engines["a reliable job (K = 32, 4 updates of 32), per seed-iteration"]["fast"],
               "long": next(row[2] for row in rows if row[0].startswith("2M-iteration")),
               "torch_one": one["torch"], "torch_k32": k32["torch"], "memory": engines["memory"],
               "gym": {name: engines[f"gym {name}"] for name in GYM_IDS}, "update": update}  # fmt: skip
    goals_section(rows + engine_goals(engines, sb3, odeint_us) + issue34_goals(issue34))
    compile_section()
    json.dump({"ours_us": ours * 1e6, "sb3_us": sb3 * 1e6}, sys.stderr)


if __name__ == "__main__":
    main()
