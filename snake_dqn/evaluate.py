"""Greedy rollout of a saved run: python -m snake_dqn.evaluate run_dir=PATH [duration=SECONDS].

Loads run_dir/checkpoint.pt (with the config saved inside it), rolls every seed's greedy policy out
from the documented start state (robot.start_shape(), theta = 0) for `duration` seconds (default: the
task's eval_duration, 200 s translation and 400 s rotation), and writes, per seed, eval_<duration>s/
rollout.csv, metrics.json and gait.png; prints the displacements as JSON.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import torch
from omegaconf import OmegaConf

from .config import env_kwargs
from .dqn import QNetwork
from .envs import SnakeEnv
from .evaluation import displacement, greedy_rollout, write_gait_figure, write_rollout_csv
from .io import write_json
from .train import CHECKPOINT, seed_dirs

USAGE = "usage: python -m snake_dqn.evaluate run_dir=PATH [duration=SECONDS] [gait_figure=true|false]"


def load_network(checkpoint: dict) -> tuple[QNetwork, dict]:
    cfg = OmegaConf.create(checkpoint["config"])
    kwargs = env_kwargs(cfg)
    env = SnakeEnv(**kwargs)
    network = QNetwork(
        env.observation_space.shape[0],
        torch.as_tensor(env.action_values),
        tuple(cfg.agent.hidden),
        checkpoint["seeds"],
    )
    network.load_state_dict(checkpoint["agent"]["q"])  # includes input_scale
    return network, kwargs


def evaluate_run(run_dir: str | Path, duration: float | None = None, gait_figure: bool = True) -> list[dict]:
    run_dir = Path(run_dir)
    path = run_dir / CHECKPOINT
    if not path.is_file():
        raise ValueError(f"run_dir={str(run_dir)!r} holds no {CHECKPOINT}")
    checkpoint = torch.load(path, weights_only=False)
    cfg = OmegaConf.create(checkpoint["config"])
    duration = float(cfg.task.eval_duration if duration is None else duration)
    if not math.isfinite(duration) or duration <= 0:
        raise ValueError(f"duration={duration!r} must be positive")
    network, kwargs = load_network(checkpoint)
    rollout = greedy_rollout(network, kwargs, duration)
    seeds = checkpoint["seeds"]
    results = []
    for k, (seed, directory) in enumerate(zip(seeds, seed_dirs(run_dir, seeds))):
        out = directory / f"eval_{duration:g}s"
        result = {
            "robot": cfg.robot.name,
            "task": cfg.task.name,
            "seed": seed,
            "iteration": checkpoint["progress"]["iteration"],
            **displacement(rollout, k),
        }
        write_json(out / "metrics.json", result)
        write_rollout_csv(out / "rollout.csv", rollout, k, SnakeEnv(**kwargs).action_values)
        if gait_figure:
            write_gait_figure(out / "gait.png", rollout, k, f"{cfg.robot.name} {cfg.task.name}, seed {seed}")
        results.append(result)
    return results


def main(argv: list[str] | None = None) -> None:
    args = OmegaConf.from_dotlist(sys.argv[1:] if argv is None else argv)
    unknown = set(args) - {"run_dir", "duration", "gait_figure"}
    if "run_dir" not in args or unknown:
        raise SystemExit(f"{USAGE}\n(unknown keys: {sorted(unknown)})" if unknown else USAGE)
    results = evaluate_run(args.run_dir, args.get("duration"), bool(args.get("gait_figure", True)))
    print(json.dumps(results if len(results) > 1 else results[0]))


if __name__ == "__main__":
    main()
