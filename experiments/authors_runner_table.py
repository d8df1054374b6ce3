"""The authors' runner beside `released_code`, seed by seed, scored the same way.

    .venv/bin/python experiments/authors_runner_table.py --runner results/authors_runner/runner \
        --job results/released_code/runs/released_code/swimmer-forward --out results/authors_runner

Both sides are scored by the greedy policy's rollout from the start shape for 200 actions of 8 s
(the runner's own `policy_rollout`; for `released_code` the seed's final network through the
package's env): dx, as a fraction of the optimal policy's dx over the same 200 actions in the
job's own task (its frame, weights and gamma): 42.98 for swimmer forward in the runner's
middle-link frame (44.58 in the proximal frame, the same square read at link 1).
A seed "learned" when that fraction is at least LEARNED (0.5: a steady forward gait, the squares and
triangles both); the share at 0.9 is given too. Both shares are compared by Fisher's exact test.
Each seed's gait is its loop (period in actions, and the joint states it passes, in units of pi/8).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from snake_dqn.analysis.gaits import find_cycle
from snake_dqn.analysis.oracle import optimal_rollout
from snake_dqn.common.files import write_json
from snake_dqn.common.tables import markdown_table, write_markdown
from snake_dqn.envs.rollout import rollout
from snake_dqn.envs.vector_env import SnakeVectorEnv
from snake_dqn.run.checkpoint import load_policy
from snake_dqn.run.config import env_kwargs

ACTIONS = 200  #: the runner's policy_rollout(timesteps=200)
LEARNED = 0.5  #: fraction of the optimum's dx that counts as a learned forward gait
SUCCESS = 0.9


def gait(alpha: np.ndarray, actions: np.ndarray) -> dict:
    """The loop a rollout settles into: its period and the joint states of one turn (pi/8 units)."""
    found = find_cycle(alpha, actions)
    if found is None:
        return {"period": None, "loop": None}
    start, period = found
    loop = np.rint(alpha[start : start + period] / (np.pi / 8)).astype(int)
    return {"period": int(period), "loop": [tuple(int(v) for v in row) for row in loop]}


def runner_seeds(folder: Path) -> list[dict]:
    """The runner's seeds as run_seed.py wrote them (seed_<n>.json)."""
    seeds = []
    for path in sorted(folder.glob("seed_*.json"), key=lambda p: int(p.stem.split("_")[1])):
        result = json.loads(path.read_text())
        alpha = np.stack([result["a1"], result["a2"]], axis=1)
        steps = np.rint(np.diff(alpha, axis=0, prepend=alpha[:1]) / (np.pi / 8)).astype(int)
        codes = steps[:, 0] * 100 + steps[:, 1]  # the action's joint steps stand for the action
        seeds.append(
            {
                "seed": result["seed"],
                "dx": result["dx"],
                "error": result.get("training_error"),
                **gait(alpha, codes),
            }
        )
    return seeds


def package_seeds(job: Path) -> tuple[list[dict], float]:
    """released_code's seeds: each final network's 200-action rollout, and the optimum's dx."""
    cfg = OmegaConf.load(job / ".hydra" / "config.yaml")
    kwargs = env_kwargs(cfg)
    duration = ACTIONS * float(cfg.robot.t_interval)
    best = optimal_rollout(kwargs, duration, float(cfg.agent.gamma))
    optimum = float(best["x"][0, -1] - best["x"][0, 0])
    env = SnakeVectorEnv(1, max_episode_steps=None, **kwargs)
    seeds = []
    for path in sorted(job.glob("seed_*"), key=lambda p: int(p.name.split("_")[1])):
        seed = int(path.name.split("_")[1])
        policy = load_policy(job, seed)
        record = rollout(lambda obs, env, policy=policy: policy(obs), env, duration)
        dx = float(record["x"][0, -1] - record["x"][0, 0])
        seeds.append({"seed": seed, "dx": dx, "error": None, **gait(record["alpha"][0], record["action"][0])})
    return seeds, optimum


def share(seeds: list[dict], optimum: float, level: float) -> int:
    return sum(s["dx"] >= level * optimum for s in seeds)


def fisher(runner: list[dict], package: list[dict], optimum: float, level: float) -> float:
    """Fisher's exact test (two-sided) of the two sides' shares of seeds at `level` of the optimum."""
    from scipy.stats import fisher_exact  # scipy.stats takes a second to import: only where it tests

    if not (runner and package):
        return float("nan")
    a, b = share(runner, optimum, level), share(package, optimum, level)
    return float(fisher_exact([[a, len(runner) - a], [b, len(package) - b]])[1])


def table(runner: list[dict], package: list[dict], optimum: float) -> tuple[list[str], dict]:
    a, b = share(runner, optimum, LEARNED), share(package, optimum, LEARNED)
    p, p_09 = fisher(runner, package, optimum, LEARNED), fisher(runner, package, optimum, SUCCESS)
    summary = {
        "optimum_dx": optimum,
        "runner": {"seeds": len(runner), "learned": a, "at_0.9": share(runner, optimum, SUCCESS)},
        "released_code": {"seeds": len(package), "learned": b, "at_0.9": share(package, optimum, SUCCESS)},
        "fisher_p": float(p),
        "fisher_p_at_0.9": float(p_09),
    }
    rows = [
        [
            name,
            len(s),
            f"{share(s, optimum, LEARNED)}/{len(s)}",
            f"{share(s, optimum, SUCCESS)}/{len(s)}",
            float(np.median([x["dx"] for x in s])) / optimum if s else None,
        ]
        for name, s in (("the authors' runner (DeepRobots 6402b0b)", runner), ("released_code", package))
    ]
    lines = [
        "## The two rates",
        "",
        markdown_table(
            ["", "seeds", f"learned (dx >= {LEARNED} of the optimum)", "dx >= 0.9", "median fraction"], rows
        ),
        "",
        f"Optimum: dx {optimum:.2f} in {ACTIONS} actions. Fisher's exact test on the learned shares:"
        f" p = {p:.3g}; on the shares at 0.9: p = {p_09:.3g}.",
        "",
    ]
    per_seed = [
        [
            who,
            s["seed"],
            s["dx"],
            s["dx"] / optimum,
            s["period"],
            " ".join(map(str, s["loop"] or [])) or "none",
            s["error"] or "",
        ]
        for who, seeds in (("runner", runner), ("released_code", package))
        for s in seeds
    ]
    lines += [
        "## Seed by seed",
        "",
        markdown_table(
            ["", "seed", "dx", "fraction", "loop period", "loop (pi/8)", "runner error"], per_seed
        ),
    ]
    return lines, summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runner", type=Path, default=Path("results/authors_runner/runner"))
    parser.add_argument(
        "--job", type=Path, default=Path("results/released_code/runs/released_code/swimmer-forward")
    )
    parser.add_argument(
        "--released-from",
        type=Path,
        help="take released_code's seeds and optimum from this table's authors_runner.json instead of"
        " rolling out --job (refreshing the runner's side only)",
    )
    parser.add_argument("--out", type=Path, default=Path("results/authors_runner"))
    args = parser.parse_args()
    if args.released_from is not None and not args.released_from.is_file():
        parser.error(f"--released-from: no file '{args.released_from}'")
    if args.released_from is None and not (args.job / ".hydra" / "config.yaml").is_file():
        parser.error(f"--job: no released_code run in '{args.job}' (make released-code first)")
    if not args.runner.is_dir():
        parser.error(f"--runner: no runner results in '{args.runner}' (experiments/authors_runner.sh first)")
    runner = runner_seeds(args.runner)
    if args.released_from is not None:
        before = json.loads(args.released_from.read_text())
        optimum = float(before["optimum_dx"])
        package = [
            {**s, "loop": [tuple(row) for row in s["loop"] or []] or None}
            for s in before["released_code_seeds"]
        ]
    else:
        package, optimum = package_seeds(args.job)
    lines, summary = table(runner, package, optimum)
    title = ["# The authors' runner beside released_code (swimmer forward, 5,000 iterations)", ""]
    write_markdown(args.out / "authors_runner.md", title + lines)
    write_json(
        args.out / "authors_runner.json", {**summary, "runner_seeds": runner, "released_code_seeds": package}
    )
    print("\n".join(lines[2:7]))


if __name__ == "__main__":
    main()
