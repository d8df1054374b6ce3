"""Stable-Baselines3 on the paper's own tasks, scored by the package's yardstick (`make baselines`).

SB3's DQN, PPO and A2C (and sb3-contrib's QRDQN) train on the registered Gymnasium envs
(`snake_dqn/WheeledSnake-v0`, `snake_dqn/Swimmer-v0`, the task by the `task=` keyword: Table 1's
reward, 500-step episodes) at two budgets of environment steps, 5,000 (the paper's) and 50,000.
Each final greedy policy (`predict(deterministic=True)`) is rolled out by the package's own greedy
rollout (snake_dqn.run.evaluation.policy_rollout: the start shape, theta 0, the task's
eval_duration) and scored by its yardstick (snake_dqn.analysis.oracle.Yardstick), as `metrics.json`'s
`eval.fraction_of_optimal` is for the package's runs. The tables use the study report's IQM,
stratified bootstrap and share at 0.9 (snake_dqn.report.study), beside `+experiment=reliable` and
`+experiment=robot_ready` from their committed snapshots (docs/results/reliable/, robot_ready/).

Hyperparameters: rl-baselines3-zoo's for CartPole-v1 (hyperparams/{dqn,qrdqn,ppo,a2c}.yml), see ZOO.

Every finished run writes one JSON row (atomically) under OUT/runs/; a re-run skips the rows there
(resumable), then rewrites the tables.

    python experiments/baselines.py --out results/baselines                # the table (seeds 100-115)
    python experiments/baselines.py --out results/baselines --tune         # the sweep, seeds 0-15
    python experiments/baselines.py --out results/baselines --tuned        # the sweep's best, held out
    python experiments/baselines.py --out results/baselines --report-only  # the tables from the rows
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import platform
import subprocess
import sys
import time
import warnings
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from snake_dqn.analysis.oracle import Yardstick
from snake_dqn.common.files import write_json
from snake_dqn.common.paper import EVAL_DURATION
from snake_dqn.common.statistics import TASK_ORDER as ALL_TASKS
from snake_dqn.common.tables import fmt_fixed, markdown_table, write_dict_csv, write_markdown
from snake_dqn.run.evaluation import displacement, policy_rollout

ROOT = Path(__file__).resolve().parents[1]
ENV_IDS = {"wheeled": "snake_dqn/WheeledSnake-v0", "swimmer": "snake_dqn/Swimmer-v0"}
ALGORITHMS = ("dqn", "ppo", "a2c", "qrdqn")
BUDGETS = (5_000, 50_000)
SEEDS = tuple(range(100, 116))  # the package's held-out seeds (100-131), the first 16
TUNE_SEEDS = tuple(range(16))  # the package's tuning seeds
TASK_ORDER = list(ALL_TASKS)  # the eight robot x task pairs (--tasks: some of them)
#: the package's rows, from their committed snapshots: (tag, folder under docs/results/)
PACKAGE_ROWS = (("reliable", "reliable"), ("robot_ready", "robot_ready"))
PACKAGE_BUDGET = 5_000  # both run 5,000 iterations, one env step each

#: rl-baselines3-zoo's hyperparameters for CartPole-v1 (hyperparams/<algo>.yml; CartPole-v1 rather than
#: Acrobot-v1: its DQN schedule is 5e4 steps, our longer budget; its PPO rollout of 8 x 32 steps gives 19
#: updates in 5,000 steps where Acrobot's 16 x 256 gives one; and it uses no VecNormalize, so the greedy
#: policy is the network on the env's own observation). "lin_X" is the zoo's linear schedule from X to 0.
ZOO = {
    "dqn": {
        "n_timesteps": 50_000,
        "learning_rate": 2.3e-3,
        "batch_size": 64,
        "buffer_size": 100_000,
        "learning_starts": 1000,
        "gamma": 0.99,
        "target_update_interval": 10,
        "train_freq": 256,
        "gradient_steps": 128,
        "exploration_fraction": 0.16,
        "exploration_final_eps": 0.04,
        "policy_kwargs": {"net_arch": [256, 256]},
    },
    "ppo": {
        "n_timesteps": 100_000,
        "n_envs": 8,
        "n_steps": 32,
        "batch_size": 256,
        "gae_lambda": 0.8,
        "gamma": 0.98,
        "n_epochs": 20,
        "ent_coef": 0.0,
        "learning_rate": "lin_0.001",
        "clip_range": "lin_0.2",
    },
    "a2c": {"n_timesteps": 500_000, "n_envs": 8, "ent_coef": 0.0},
}
#: QR-DQN: the zoo's DQN settings with its 10 quantiles
ZOO["qrdqn"] = {**ZOO["dqn"], "policy_kwargs": {"net_arch": [256, 256], "n_quantiles": 10}}

#: The tuning sweep (--tune): learning rate x network size (DQN, QR-DQN) or n_steps (PPO, A2C), on the
#: tuning seeds at 50,000 steps; the zoo's setting is one point of each grid.
TUNE_GRID = {
    "dqn": {"learning_rate": [2.3e-4, 7e-4, 2.3e-3], "net_arch": [[64, 64], [256, 256]]},
    "qrdqn": {"learning_rate": [2.3e-4, 7e-4, 2.3e-3], "net_arch": [[64, 64], [256, 256]]},
    "ppo": {"learning_rate": ["lin_0.0003", "lin_0.001", "lin_0.003"], "n_steps": [32, 128]},
    "a2c": {"learning_rate": [2e-4, 7e-4, 2e-3], "n_steps": [5, 32]},
}
TUNE_BUDGET = 50_000


# ----------------------------------------------------------------------------- configurations


class Linear:
    """The zoo's `lin_X`: X times SB3's progress_remaining (1 at the start, 0 at the end of learn)."""

    def __init__(self, start: float):
        self.start = float(start)

    def __call__(self, progress_remaining: float) -> float:
        return progress_remaining * self.start


def _schedule(value):
    if isinstance(value, str) and value.startswith("lin_"):
        return Linear(float(value[4:]))
    return value


def config_name(algo: str, changes: dict) -> str:
    """`dqn` for the zoo's setting, `dqn-learning_rate=0.0007-net_arch=64x64` for a sweep point."""
    parts = [algo]
    for key, value in sorted(changes.items()):
        shown = "x".join(map(str, value)) if isinstance(value, list) else str(value)
        parts.append(f"{key}={shown}")
    return "-".join(parts)


def hyperparameters(algo: str, budget: int, changes: dict | None = None) -> tuple[dict, int]:
    """The SB3 constructor's keyword arguments and the number of envs, for `budget` env steps.

    The zoo's schedules are fractions of its own n_timesteps; here they run over `budget`: SB3's
    exploration_fraction and linear schedules are fractions of the learn() call already, and DQN's
    learning_starts (1,000 of the zoo's 50,000 steps, 2%) is scaled to the same 2% of the budget."""
    spec = {k: v for k, v in ZOO[algo].items() if k != "n_timesteps"}
    changes = dict(changes or {})
    if "net_arch" in changes:
        spec["policy_kwargs"] = {**spec.get("policy_kwargs", {}), "net_arch": changes.pop("net_arch")}
    spec.update(changes)
    n_envs = int(spec.pop("n_envs", 1))
    if "learning_starts" in spec:
        spec["learning_starts"] = int(round(spec["learning_starts"] * budget / ZOO[algo]["n_timesteps"]))
    for key in ("learning_rate", "clip_range"):
        if key in spec:
            spec[key] = _schedule(spec[key])
    return spec, n_envs


def algorithm_class(algo: str):
    if algo == "qrdqn":
        from sb3_contrib import QRDQN

        return QRDQN
    import stable_baselines3

    return getattr(stable_baselines3, algo.upper())


def available_algorithms() -> tuple[str, ...]:
    """ALGORITHMS less QRDQN when sb3-contrib is not installed."""
    try:
        import sb3_contrib  # noqa: F401
    except ImportError:
        return tuple(a for a in ALGORITHMS if a != "qrdqn")
    return ALGORITHMS


# ----------------------------------------------------------------------------- one run


def env_kwargs(robot: str, task: str) -> dict:
    """The SnakeEnv arguments of the registered env with `task`: the env SB3 trains on."""
    import gymnasium as gym

    import snake_dqn.envs  # noqa: F401  (registers the envs)

    return {**gym.spec(ENV_IDS[robot]).kwargs, "task": task}


def yardstick(robot: str, task: str) -> Yardstick:
    """The package's yardstick of the task (the optimum of the paper's task; gamma is only for its
    q_error, unused here), over the task's eval_duration."""
    return Yardstick(env_kwargs(robot, task), 0.99, EVAL_DURATION[task])


def greedy_policy(model):
    """SB3's greedy action for each of the K observations of the package's vector env."""

    def policy(obs, env):
        actions, _ = model.predict(obs, deterministic=True)
        return np.asarray(actions, dtype=np.int64).reshape(env.num_envs)

    return policy


def score(model, robot: str, task: str) -> dict:
    """The final greedy policy scored as the package's runs are: Harness.evaluate's displacement and
    fraction of the optimal policy's progress, and Harness.finish's steady fraction."""
    stick = yardstick(robot, task)
    kwargs = env_kwargs(robot, task)
    rollout = policy_rollout(greedy_policy(model), 1, kwargs, stick.duration)
    result = displacement(rollout, 0)
    result["progress"] = stick.progress(rollout, 0)
    result["fraction_of_optimal"] = stick.fraction(result["progress"])
    steady = stick.steady_rate(policy_rollout(greedy_policy(model), 1, kwargs, stick.long_duration))
    result["steady_fraction"] = float(steady[0] / stick.optimal_steady)
    return result


def train(algo: str, robot: str, task: str, seed: int, budget: int, changes: dict | None = None):
    import torch
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.logger import Logger

    torch.set_num_threads(1)
    # Gymnasium's passive checker on the registered env's shared info dict: the log's noise, not a fault
    warnings.filterwarnings("ignore", message=".*infos returned by `step`")
    spec, n_envs = hyperparameters(algo, budget, changes)
    env = make_vec_env(ENV_IDS[robot], n_envs=n_envs, seed=seed, env_kwargs={"task": task})
    model = algorithm_class(algo)("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **spec)
    # a logger that writes nowhere: learn()'s own (verbose 0) makes an empty SB3-<time> folder in
    # the system's temporary folder for every run and leaves it there
    model.set_logger(Logger(folder=None, output_formats=[]))
    model.learn(total_timesteps=budget, progress_bar=False)
    return model


def row_path(out: Path, config: str, budget: int, robot: str, task: str, seed: int) -> Path:
    return out / "runs" / config / str(budget) / f"{robot}-{task}" / f"seed_{seed}.json"


def run_one(job: dict) -> dict:
    """Train, score and write one run's row (and its model with save_model); returns the row."""
    started = time.perf_counter()
    model = train(job["algo"], job["robot"], job["task"], job["seed"], job["budget"], job["changes"])
    trained = time.perf_counter()
    result = score(model, job["robot"], job["task"])
    path = Path(job["path"])
    if job.get("save_model"):
        model.save(path.with_suffix(".zip"))
    row = {
        **{k: job[k] for k in ("config", "algo", "robot", "task", "seed", "budget", "changes")},
        "env_steps": int(model.num_timesteps),
        **result,
        "train_seconds": trained - started,
        "wall_seconds": time.perf_counter() - started,
    }
    write_json(path, row)
    return row


# ----------------------------------------------------------------------------- the study


def jobs_of(out: Path, configs: list[tuple[str, str, dict]], budgets, seeds, save_model: bool) -> list[dict]:
    """Every (config, budget, task, seed) not yet written, budget by budget, and within a budget seed
    by seed over every config and task: a stopped study has every cell at about the same seeds."""
    jobs = []
    for budget, seed, (config, algo, changes), (robot, task) in itertools.product(
        budgets, seeds, configs, TASK_ORDER
    ):
        path = row_path(out, config, budget, robot, task, seed)
        if not path.exists():
            jobs.append(
                dict(
                    config=config,
                    algo=algo,
                    changes=changes,
                    budget=budget,
                    robot=robot,
                    task=task,
                    seed=seed,
                    path=str(path),
                    save_model=save_model,
                )
            )
    return jobs


def run_jobs(jobs: list[dict], n_jobs: int, report=None, report_every: int = 16) -> None:
    """Run the jobs (in `n_jobs` processes), `report(i)` after every `report_every` of them."""
    started = time.perf_counter()
    print(f"{len(jobs)} runs to do", flush=True)

    def done(i: int, row: dict) -> None:
        print(
            f"[{i}/{len(jobs)}] {row['config']} {row['budget']} {row['robot']} {row['task']}"
            f" seed {row['seed']}:"
            f" {row['fraction_of_optimal']:.3f} of the optimum, {row['wall_seconds']:.1f} s"
            f" (elapsed {time.perf_counter() - started:.0f} s)",
            flush=True,
        )
        if report is not None and i % report_every == 0:
            report(i)

    if n_jobs <= 1:
        for i, job in enumerate(jobs, 1):
            done(i, run_one(job))
        return
    import multiprocessing

    with ProcessPoolExecutor(n_jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = [pool.submit(run_one, job) for job in jobs]
        for i, future in enumerate(as_completed(futures), 1):
            done(i, future.result())


def load_rows(out: Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted((out / "runs").glob("*/*/*/seed_*.json"))]


def tuning_configs(algos) -> list[tuple[str, str, dict]]:
    configs = []
    for algo in algos:
        grid = TUNE_GRID[algo]
        for values in itertools.product(*grid.values()):
            changes = dict(zip(grid, values))
            configs.append((config_name(algo, changes) + "-tune", algo, changes))
    return configs


def best_tuned(rows: list[dict], algos, rng_seed: int = 0) -> list[tuple[str, str, dict]]:
    """Per algorithm, the sweep point with the highest IQM over the eight tasks on the tuning seeds
    (a complete point only: every task at every tuning seed)."""
    from snake_dqn.report.study import aggregate_row

    chosen = []
    for algo in algos:
        scored = []
        for config, _, changes in tuning_configs([algo]):
            cells = _cells([r for r in rows if r["config"] == config and r["budget"] == TUNE_BUDGET], config)
            if sum(len(c.scores) for c in cells) == len(TASK_ORDER) * len(TUNE_SEEDS):
                scored.append((aggregate_row(config, cells, np.random.default_rng(rng_seed))["iqm"], changes))
        if scored:
            _, changes = max(scored, key=lambda s: s[0])
            chosen.append((config_name(algo, changes) + "-tuned", algo, changes))
    return chosen


# ----------------------------------------------------------------------------- the tables


def _cells(rows: list[dict], tag: str):
    from snake_dqn.report.study import Cell

    cells = []
    for robot, task in TASK_ORDER:
        mine = sorted((r for r in rows if (r["robot"], r["task"]) == (robot, task)), key=lambda r: r["seed"])
        if mine:
            cells.append(
                Cell(
                    tag,
                    robot,
                    task,
                    [r["seed"] for r in mine],
                    [r["fraction_of_optimal"] for r in mine],
                    [r.get("steady_fraction", math.nan) for r in mine],
                )
            )
    return cells


def package_rows(docs: Path = ROOT / "docs" / "results") -> list[dict]:
    """The package's rows as the study report wrote them (seeds.csv of each committed snapshot)."""
    import csv

    rows = []
    for tag, folder in PACKAGE_ROWS:
        with (docs / folder / "seeds.csv").open() as f:
            for r in csv.DictReader(f):
                if r["tag"] == tag:
                    rows.append(
                        {
                            "config": tag,
                            "algo": "snake_dqn",
                            "budget": PACKAGE_BUDGET,
                            "robot": r["robot"],
                            "task": r["task"],
                            "seed": int(r["seed"]),
                            "env_steps": PACKAGE_BUDGET,
                            "fraction_of_optimal": float(r["fraction_of_optimal"]),
                            "steady_fraction": float(r["steady_fraction"] or "nan"),
                        }
                    )
    return rows


def committed_cells(tag: str, computed: dict, docs: Path = ROOT / "docs" / "results") -> dict:
    """A package row's per-task cells from its snapshot's cells.csv, over the recomputed ones."""
    import csv

    out = {}
    with (docs / dict(PACKAGE_ROWS)[tag] / "cells.csv").open() as f:
        for r in csv.DictReader(f):
            key = (r["robot"], r["task"])
            if r["tag"] == tag and key in computed:
                numbers = {k: float(r[k]) for k in ("iqm", "ci_low", "ci_high", "median", "share_success")}
                out[key] = {**computed[key], **numbers, "n_seeds": int(r["n_seeds"])}
    return out


def _groups(rows: list[dict]) -> dict[tuple[str, int], list[dict]]:
    groups: dict[tuple[str, int], list[dict]] = {}
    for r in rows:
        groups.setdefault((r["config"], int(r["budget"])), []).append(r)
    return groups


def tables(
    rows: list[dict], expected_seeds: dict[str, int], rng_seed: int = 0
) -> tuple[list[str], list, list]:
    """The markdown of the tables, the per-cell rows and the per-config aggregates (the study report's
    cell_row and aggregate_row: IQM, stratified-bootstrap 95% CI, share of seeds at >= 0.9)."""
    from snake_dqn.report.study import aggregate_row, cell_row

    rng = np.random.default_rng(rng_seed)
    groups = _groups(rows)
    order = sorted(groups, key=lambda k: (k[1], k[0] not in dict(PACKAGE_ROWS), k[0]))
    aggregates, cells_out, iqm_rows, share_rows = [], [], [], []
    for config, budget in order:
        label = f"{config} @ {budget:,}"
        cells = _cells(groups[(config, budget)], label)
        agg = aggregate_row(label, cells, rng)
        steps = [int(r["env_steps"]) for r in groups[(config, budget)]]
        agg["env_steps"] = f"{min(steps):,}" if min(steps) == max(steps) else f"{min(steps):,}-{max(steps):,}"
        agg["partial"] = agg["runs"] < expected_seeds.get(config, len(SEEDS)) * len(TASK_ORDER)
        aggregates.append(agg)
        by_task = {(c.robot, c.task): cell_row(c, rng) for c in cells}
        if config in dict(PACKAGE_ROWS):  # its per-task cells as committed (the same bootstrap, its draw)
            by_task.update(committed_cells(config, by_task))
        cells_out += [{**r, "budget": budget, "config": config} for r in by_task.values()]
        mark = " (partial)" if agg["partial"] else ""
        iqm_rows.append([label + mark, *[_iqm_cell(by_task.get(t)) for t in TASK_ORDER]])
        share_rows.append([label + mark, *[_share_cell(by_task.get(t)) for t in TASK_ORDER]])
    header = ["config @ budget", "env steps", "tasks", "runs", "IQM", "CI low", "CI high", "share >= 0.9",
              "worst task's share"]  # fmt: skip
    keys = ["env_steps", "tasks", "runs", "iqm", "ci_low", "ci_high", "share_success", "worst_task_share"]
    body = [[a["tag"] + (" (partial)" if a["partial"] else ""), *[a[k] for k in keys]] for a in aggregates]
    tasks = ["config @ budget", *[f"{r} {t}" for r, t in TASK_ORDER]]
    lines = [
        "## Over all tasks (IQM with stratified-bootstrap 95% CI)",
        "",
        markdown_table(header, body, 2, cell=fmt_fixed),
        "",
        "## Per task: IQM [95% CI]",
        "",
        markdown_table(tasks, iqm_rows, 2),
        "",
        "## Per task: seeds at >= 0.9 of the optimum",
        "",
        markdown_table(tasks, share_rows, 2),
        "",
    ]
    return lines + goal_lines(cells_out), cells_out, aggregates


def _iqm_cell(r: dict | None) -> str:
    return "-" if r is None else f"{r['iqm']:.2f} [{r['ci_low']:.2f}, {r['ci_high']:.2f}]"


def _share_cell(r: dict | None) -> str:
    return "-" if r is None else f"{round(r['share_success'] * r['n_seeds'])}/{r['n_seeds']}"


def goal_lines(cells: list[dict]) -> list[str]:
    """Issue 35's goal per task: the package's configurations at 5,000 steps against the best SB3 IQM
    at 50,000, each with its margin to three decimals (positive: the package is ahead), 'CIs apart'
    when the package's CI low is above the CI high of every SB3 row of the task, and the seeds at 0.9
    of both (the two decimals of the other tables show a margin under 0.005 as a tie)."""
    package = {c for c, _ in PACKAGE_ROWS}
    sb3 = [c for c in cells if c["config"] not in package and c["budget"] == max(BUDGETS)]
    if not sb3:
        return []
    lines = [
        "## The goal: the package at 5,000 steps ahead of every SB3 algorithm at 50,000",
        "",
        "Per task, the best SB3 row at 50,000 steps (by IQM) against each package row at 5,000: the",
        "package's IQM, its margin over the best SB3 IQM (positive: ahead), and the seeds at 0.9.",
        "",
    ]
    header = ["robot", "task", "best SB3 @ 50,000", "its IQM [CI]", "its seeds at 0.9"]
    header += [f"{tag}: IQM, margin, seeds at 0.9" for tag, _ in PACKAGE_ROWS]
    body = []
    for robot, task in TASK_ORDER:
        theirs = [c for c in sb3 if (c["robot"], c["task"]) == (robot, task)]
        if not theirs:
            continue
        best = max(theirs, key=lambda c: c["iqm"])
        row = [
            robot,
            task,
            best["config"] + (f" (n={best['n_seeds']})" if best["n_seeds"] < len(SEEDS) else ""),
            f"{best['iqm']:.3f} [{best['ci_low']:.3f}, {best['ci_high']:.3f}]",
            _share_cell(best),
        ]
        for tag, _ in PACKAGE_ROWS:
            ours = next(
                (c for c in cells if c["config"] == tag and (c["robot"], c["task"]) == (robot, task)), None
            )
            row.append("-" if ours is None else _goal_cell(ours, best, theirs))
        body.append(row)
    return lines + [markdown_table(header, body, 3), ""]


def _goal_cell(ours: dict, best: dict, theirs: list[dict]) -> str:
    """'1.031, +0.052 (ahead, CIs apart), 32/32': the package's IQM, its margin over the best SB3 IQM
    and what the margin means, its seeds at 0.9."""
    margin = ours["iqm"] - best["iqm"]
    if abs(margin) < 1e-9:  # the same scores: IQMs over 10 and 32 of them differ in the last bits
        margin, verdict = 0.0, "level"
    elif ours["ci_low"] > max(c["ci_high"] for c in theirs):
        verdict = "ahead, CIs apart"
    elif margin > 0:
        verdict = "ahead"
    else:
        verdict = "behind"
    return f"{ours['iqm']:.3f}, {margin:+.3f} ({verdict}), {_share_cell(ours)}"


def missing_lines(rows: list[dict], configs, budgets, seeds) -> list[str]:
    """The runs of the asked study without a row, one line per config, budget and set of seeds."""
    have = {(r["config"], int(r["budget"]), r["robot"], r["task"], int(r["seed"])) for r in rows}
    missing = []
    for (config, _, _), budget in itertools.product(configs, budgets):
        by_seeds: dict[tuple, list[str]] = {}
        for robot, task in TASK_ORDER:
            lacking = tuple(s for s in seeds if (config, budget, robot, task, s) not in have)
            if lacking:
                by_seeds.setdefault(lacking, []).append(f"{robot} {task}")
        for lacking, tasks in by_seeds.items():
            where = f"all {len(tasks)} tasks" if len(tasks) == len(TASK_ORDER) else ", ".join(tasks)
            seeds_text = f"seeds {_ranges(list(lacking))} ({len(lacking)} of {len(seeds)})"
            missing.append(f"- {config} @ {budget:,}, {where}: {seeds_text}")
    return missing


def _ranges(values: list[int]) -> str:
    out, values = [], sorted(values)
    start = prev = values[0]
    for v in values[1:] + [None]:
        if v is not None and v == prev + 1:
            prev = v
            continue
        out.append(f"{start}" if start == prev else f"{start}-{prev}")
        if v is not None:
            start = prev = v
    return ", ".join(out)


def _commit() -> str:
    try:
        done = subprocess.run(
            ["git", "rev-parse", "--short=10", "HEAD"], cwd=ROOT, capture_output=True, text=True
        )
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT, capture_output=True, text=True
        ).stdout.strip()
        return done.stdout.strip() + (" (with uncommitted changes)" if dirty else "")
    except OSError:
        return "unknown"


SEED_COLUMNS = ["config", "algo", "budget", "robot", "task", "seed", "env_steps", "fraction_of_optimal",
                "steady_fraction", "dx", "dy", "dtheta", "wall_seconds"]  # fmt: skip

INTRO = """Each SB3 run trains on the registered env (Table 1's reward, 500-step episodes) for the budget of
environment steps; its final greedy policy (`deterministic=True`) is rolled out by the package's
greedy rollout from the start shape at theta 0 over the task's eval_duration and scored by the
package's yardstick: the fraction of the optimal policy's displacement, as `metrics.json`'s
`eval.fraction_of_optimal`. Hyperparameters: rl-baselines3-zoo's for CartPole-v1, schedules over the
budget (DQN's learning_starts 2% of it). SB3 ends a learn() call after a whole rollout, so DQN, QR-DQN
(256 steps between updates) and PPO (8 envs x 32) take a few more steps than the budget (column env
steps). SB3 rows: seeds {seeds}; the package's rows (`reliable`, `robot_ready`, 5,000 iterations)
are its committed held-out snapshots, seeds 100-131 (per task their cells.csv; over all tasks from
their seeds.csv by the same functions)."""


def record_invocation(out: Path, invocation: dict) -> list[dict]:
    """This invocation's command, commit and wall time so far (when it had runs to do), beside the
    earlier ones (a resumed study is several); all of them, oldest first."""
    if invocation["planned"]:
        write_json(out / "invocations" / f"{invocation['started']}.json", invocation)
    paths = sorted((out / "invocations").glob("*.json"))
    return [json.loads(p.read_text()) for p in paths]


def write_report(out: Path, configs, budgets, seeds, invocation: dict) -> Path:
    """baselines.md, seeds.csv, cells.csv and aggregate.csv from every row under `out`; the runs of
    `configs` x `budgets` x `seeds` without a row are listed as not done yet."""
    import stable_baselines3

    rows = load_rows(out)
    tuning = [r for r in rows if r["config"].endswith("-tune")]
    main = [r for r in rows if not r["config"].endswith("-tune")]
    expected = {c: len(seeds) for c, _, _ in configs} | {tag: 32 for tag, _ in PACKAGE_ROWS}
    lines, cells, aggregates = tables(main + package_rows(), expected)
    order = sorted(main, key=lambda r: (r["budget"], r["config"], r["robot"], r["task"], r["seed"]))
    write_dict_csv(out / "seeds.csv", [{k: r.get(k) for k in SEED_COLUMNS} for r in order])
    write_dict_csv(out / "cells.csv", cells)
    write_dict_csv(out / "aggregate.csv", aggregates)
    missing = missing_lines(main, [c for c in configs if not c[0].endswith("-tune")], budgets, seeds)
    text = [
        "# Stable-Baselines3 on the paper's tasks, beside the package",
        "",
        INTRO.format(seeds=_ranges(list(seeds))),
        "",
        *lines,
    ]
    if tuning:
        t_lines, _, _ = tables(tuning, {c: len(TUNE_SEEDS) for c in {r["config"] for r in tuning}})
        text += ["## The tuning sweep (seeds 0-15, 50,000 steps)", "", *t_lines[2:4], ""]
    invocations = record_invocation(out, invocation)
    total = sum(r["wall_seconds"] for r in main + tuning)
    versions = f"stable-baselines3 {stable_baselines3.__version__}"
    versions += f", sb3-contrib {_contrib_version()}" if _contrib_version() else ""
    text += ["## Provenance", "", f"- packages: {versions}"]
    text += [
        f"- `{' '.join(i['command'])}` at commit {i['commit']}, started {i['started']}: {i['runs']} runs,"
        f" wall time {i['elapsed']:,.0f} s" + (f" ({i['note']})" if i.get("note") else "")
        for i in invocations
    ]
    text += [
        f"- machine: {platform.node()}, {platform.processor() or platform.machine()}, {os.cpu_count()} cores"
        f" (shared with other work), Python {platform.python_version()}",
        f"- wall time: {sum(i['elapsed'] for i in invocations):,.0f} s over {len(invocations)} invocation(s);"
        f" the {len(main) + len(tuning)} runs' own wall times sum to {total:,.0f} s",
        "- complete: every cell at every seed" if not missing else "- partial; the runs not done yet:",
        *missing,
    ]
    return write_markdown(out / "baselines.md", text)


def _contrib_version() -> str | None:
    try:
        import sb3_contrib
    except ImportError:
        return None
    return sb3_contrib.__version__


# ----------------------------------------------------------------------------- command line


def _int_list(text: str) -> list[int]:
    out = []
    for part in text.split(","):
        first, _, last = part.partition("-")
        out += list(range(int(first), int(last or first) + 1))
    return out


def main(argv: list[str] | None = None) -> int:
    """The command line; --tasks sets the module's TASK_ORDER for this call only."""
    global TASK_ORDER
    every_task = TASK_ORDER
    try:
        return _main(argv)
    finally:
        TASK_ORDER = every_task


def _main(argv: list[str] | None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "baselines")
    parser.add_argument("--algos", default=",".join(available_algorithms()))
    parser.add_argument("--budgets", default=",".join(map(str, BUDGETS)))
    parser.add_argument("--seeds", default=None, help="e.g. 100-115 (default); 0-15 with --tune")
    parser.add_argument(
        "--tasks", default=None, help="robot-task pairs, e.g. swimmer-forward (default: all 8)"
    )
    parser.add_argument("--jobs", type=int, default=1, help="runs in parallel (processes)")
    parser.add_argument("--save-model", action="store_true", help="keep each run's SB3 model beside its row")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--tune", action="store_true", help="the sweep on the tuning seeds, 50,000 steps")
    mode.add_argument("--tuned", action="store_true", help="each algorithm's best sweep point, held out")
    mode.add_argument("--report-only", action="store_true")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    algos = [a for a in args.algos.split(",") if a]
    budgets = [TUNE_BUDGET] if args.tune else [int(b) for b in args.budgets.split(",")]
    seeds = _int_list(args.seeds) if args.seeds else list(TUNE_SEEDS if args.tune else SEEDS)
    global TASK_ORDER
    TASK_ORDER = [tuple(p.split("-", 1)) for p in args.tasks.split(",")] if args.tasks else list(ALL_TASKS)
    if args.tune:
        configs = tuning_configs(algos)
    elif args.tuned:
        configs = best_tuned(load_rows(args.out), algos)
    else:
        configs = [(algo, algo, {}) for algo in algos]
    # the report: every row on disk; "missing" against every algorithm at both budgets and the 16
    # held-out seeds, whichever of them this invocation runs (the tasks: this invocation's, --tasks)
    every = available_algorithms()
    invocation = {
        "command": ["python", "experiments/baselines.py", *(argv if argv is not None else sys.argv[1:])],
        "commit": _commit(),
        "started": time.strftime("%Y-%m-%dT%H-%M-%S"),
    }

    def report(runs: int) -> Path:
        configs = [(a, a, {}) for a in every] + best_tuned(load_rows(args.out), every)
        invocation.update(runs=runs, elapsed=time.perf_counter() - started)
        return write_report(args.out, configs, BUDGETS, SEEDS, invocation)

    jobs = [] if args.report_only else jobs_of(args.out, configs, budgets, seeds, args.save_model)
    invocation["planned"] = len(jobs)
    run_jobs(jobs, args.jobs, report)
    path = report(len(jobs))
    print(f"done in {time.perf_counter() - started:.0f} s: {path}, {args.out / 'seeds.csv'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
