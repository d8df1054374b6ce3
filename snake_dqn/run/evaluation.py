"""Greedy rollouts of a trained Q-network from the documented start state, and their outputs;
`evaluate_run`, what `python -m snake_dqn.evaluate` does with a saved run."""

from __future__ import annotations

import csv
import math
import os
from functools import partial
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from ..analysis.oracle import Yardstick
from ..common.errors import UsageError
from ..common.files import atomic_write, write_json
from ..dqn import FastQ, QNetwork
from ..dqn.fast_engine import greedy_actions, q_function  # noqa: F401  (greedy_actions: public here too)
from ..envs import SnakeEnv
from ..envs.delay import wrap_latency
from ..envs.perturb import PerturbedVectorEnv, perturbed_kwargs
from ..envs.rollout import rollout
from .backends import make_backend_env
from .checkpoint import latency_of, load_checkpoint, load_network, seed_dirs, trained_with_mask
from .config import backend_kwargs


def policy_rollout(
    policy,
    n_seeds: int,
    env_kwargs: dict,
    duration: float,
    backend: dict | None = None,
    perturbation=None,
    latency: tuple[int, bool] = (0, True),
    start=None,
) -> dict[str, np.ndarray]:
    """`snake_dqn.envs.rollout.rollout` of `policy` in K copies of the env of `env_kwargs` (from joint
    angles `start`, default the robot's start shape).

    `backend`: make_backend_env's backend and physics (None: the exact kinematic step);
    `perturbation`: a snake_dqn.envs.perturb.Perturbation of the robot the policy runs on (None: exact);
    `latency`: (actions, aware[, max_latency]) of task.latency (a run's `latency_of`;
    snake_dqn.envs.delay.wrap_latency)."""
    if perturbation is not None and not perturbation.exact:
        base = make_backend_env(n_seeds, **(backend or {}), **perturbed_kwargs(env_kwargs, perturbation))
        env = PerturbedVectorEnv(base, perturbation, seed=0)
    else:
        env = make_backend_env(n_seeds, **(backend or {}), **env_kwargs)
    return rollout(policy, wrap_latency(env, latency), duration, start)


def greedy_rollout(
    network: QNetwork | FastQ,
    env_kwargs: dict,
    duration: float,
    masked: bool = False,
    backend=None,
    perturbation=None,
    latency: tuple[int, bool] = (0, True),
    start=None,
) -> dict[str, np.ndarray]:
    """Every seed's greedy policy (argmax_a Q; with `masked`, over the actions that move the joints,
    as agent.mask_null_actions trains it) rolled out by `policy_rollout`."""
    network = q_function(network)
    k = network.n_seeds

    def policy(obs, env):
        return greedy_actions(network, obs, env.action_masks() if masked else None)

    return policy_rollout(policy, k, env_kwargs, duration, backend, perturbation, latency, start)


def displacement(rollout: dict, seed_index: int) -> dict[str, float]:
    """Net dx, dy, dtheta (unwrapped) of one seed's rollout, and its duration."""
    return {
        "duration": float(rollout["t"][-1]),
        "dx": float(rollout["x"][seed_index, -1] - rollout["x"][seed_index, 0]),
        "dy": float(rollout["y"][seed_index, -1] - rollout["y"][seed_index, 0]),
        "dtheta": float(rollout["theta"][seed_index, -1] - rollout["theta"][seed_index, 0]),
    }


def write_rollout_csv(path: Path, rollout: dict, seed_index: int, action_values: np.ndarray) -> None:
    """t, x, y, theta, alpha_1..n, action index and its joint velocities, one row per action."""
    n_joints = rollout["alpha"].shape[-1]

    def write(tmp: Path) -> None:
        with tmp.open("w", newline="") as f:
            out = csv.writer(f)
            out.writerow(
                [
                    "t",
                    "x",
                    "y",
                    "theta",
                    *[f"alpha{j + 1}" for j in range(n_joints)],
                    "action",
                    *[f"alpha_dot{j + 1}" for j in range(n_joints)],
                ]
            )
            for i, t in enumerate(rollout["t"]):
                a = int(rollout["action"][seed_index, i])
                velocity = action_values[a] if a >= 0 else np.zeros(n_joints)
                out.writerow(
                    [
                        f"{t:.6g}",
                        *(f"{rollout[k][seed_index, i]:.12g}" for k in ("x", "y", "theta")),
                        *(f"{v:.12g}" for v in rollout["alpha"][seed_index, i]),
                        a,
                        *(f"{v:.12g}" for v in velocity),
                    ]
                )

    atomic_write(path, write)


def write_gait_figure(path: Path, rollout: dict, seed_index: int, title: str) -> None:
    """Fig. 4 style: joint angles, then x, y, theta against time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = rollout["t"]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
    for j in range(rollout["alpha"].shape[-1]):
        top.plot(t, rollout["alpha"][seed_index, :, j], label=rf"$\alpha_{j + 1}$")
    top.set_ylabel("joint angle (rad)")
    top.legend(loc="upper right", fontsize=8)
    for key, label in (("x", "x"), ("y", "y"), ("theta", r"$\theta$ (rad)")):
        bottom.plot(t, rollout[key][seed_index], label=label)
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel("pose")
    bottom.legend(loc="upper left", fontsize=8)
    top.set_title(title)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, format=path.suffix.lstrip(".") or "png", dpi=120))
    plt.close(fig)


def write_learning_curve(path: Path, history: list[dict], title: str) -> None:
    """learning_curve.png: the periodic evaluations' displacement and its fraction of the optimal
    policy's, against training iterations."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not history:
        return
    iterations = [e["iteration"] for e in history]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6, 4.5), sharex=True)
    top.plot(iterations, [e["progress"] for e in history], "-o", ms=3)
    top.set_ylabel("evaluation progress")
    bottom.plot(iterations, [e["fraction_of_optimal"] for e in history], "-o", ms=3)
    bottom.axhline(0.9, color="k", ls=":", lw=0.8)
    bottom.set_ylabel("fraction of optimal")
    bottom.set_xlabel("training iterations")
    top.set_title(title)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=120))
    plt.close(fig)


def _backend(cfg, backend: str | None) -> tuple[dict, str]:
    """The rollout's backend arguments, and the suffix of its output folder ('' for the run's own)."""
    own = (
        backend_kwargs(cfg)
        if OmegaConf.select(cfg, "robot.backend")
        else {"backend": "kinematic", "physics": {}}
    )
    if backend is None or backend == own["backend"]:
        return own, ""
    if backend not in ("kinematic", "mujoco"):
        raise UsageError(f"backend={backend!r} is invalid: one of ['kinematic', 'mujoco']")
    return {"backend": backend, "physics": {}}, f"_{backend}"


def _write_all_or_nothing(out: Path, write) -> list[str]:
    """`write(folder)` into a new temporary folder beside `out`, then each file moved into `out`: an
    interrupted or failed call leaves `out` as it was (the temporary folder, its own, removed).
    Returns the names of the files written."""
    import shutil
    import tempfile

    out.parent.mkdir(parents=True, exist_ok=True)
    partial = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    try:
        write(partial)
        names = sorted(p.name for p in partial.iterdir())
        out.mkdir(exist_ok=True)
        for name in names:
            os.replace(partial / name, out / name)
        return names
    finally:
        shutil.rmtree(partial, ignore_errors=True)


def evaluate_run(
    run_dir: str | Path,
    duration: float | None = None,
    gait_figure: bool = True,
    video: bool = False,
    backend: str | None = None,
) -> list[dict]:
    """Evaluate a saved run's greedy policy, every seed, and write the results beside it.

    Each seed's outputs go to `eval_<duration>s/` in its folder (`eval_<duration>s_mujoco/` on the
    MuJoCo backend): `metrics.json`, `rollout.csv`, and `gait.png` and `rollout.gif` when asked.

    Args:
        run_dir: A run's folder, holding its `checkpoint.pt`.
        duration: Seconds of the greedy rollout; None takes the task's `eval_duration`.
        gait_figure: Write `gait.png`, the joint angles and the path.
        video: Write `rollout.gif`, an animation of the rollout.
        backend: `"kinematic"` or `"mujoco"`; None evaluates on the backend the run trained on.

    Returns:
        One dict per seed: robot, task, seed, iteration, backend, the displacement (dx, dy,
        dtheta), `fraction_of_optimal` and `outputs`, the folder it wrote.

    Raises:
        UsageError: `run_dir` holds no readable checkpoint, or `duration` or `backend` is invalid.
    """
    run_dir = Path(run_dir)
    duration = _checked_duration(duration)
    checkpoint = load_checkpoint(run_dir)
    cfg = OmegaConf.create(checkpoint["config"])
    duration = float(cfg.task.eval_duration if duration is None else duration)
    backend_args, suffix = _backend(cfg, backend)
    network, kwargs = load_network(checkpoint)
    rollout = greedy_rollout(
        network, kwargs, duration, trained_with_mask(cfg), backend_args, None, latency_of(cfg)
    )
    stick = Yardstick(kwargs, float(cfg.agent.gamma), duration)
    seeds = checkpoint["seeds"]
    results = []
    for k, (seed, directory) in enumerate(zip(seeds, seed_dirs(run_dir, seeds))):
        out = directory / f"eval_{duration:g}s{suffix}"
        result = {
            "robot": cfg.robot.name,
            "task": cfg.task.name,
            "seed": seed,
            "iteration": checkpoint["progress"]["iteration"],
            "backend": backend_args["backend"],
            **displacement(rollout, k),
            "fraction_of_optimal": stick.fraction(stick.progress(rollout, k)),
        }
        figures = {"gait.png": gait_figure, "rollout.gif": video}
        write = partial(_write_seed, cfg, kwargs, rollout, k, seed, result, figures)
        result["written"] = _write_all_or_nothing(out, write)  # what this call wrote (not a metrics field)
        result["outputs"] = str(out)  # where it wrote (not a field of its metrics.json)
        results.append(result)
    return results


def _checked_duration(duration) -> float | None:
    if duration is None:
        return None
    try:
        duration = float(duration)
    except (TypeError, ValueError):
        raise UsageError(f"duration={duration!r} is invalid: must be a positive number") from None
    if not math.isfinite(duration) or duration <= 0:
        raise UsageError(f"duration={duration!r} is invalid: must be a positive number")
    return duration


def _write_seed(cfg, kwargs, rollout, k: int, seed: int, result: dict, figures: dict, folder: Path) -> None:
    """One seed's evaluation outputs into `folder`: metrics.json, rollout.csv and the figures asked for."""
    write_json(folder / "metrics.json", result)
    write_rollout_csv(folder / "rollout.csv", rollout, k, SnakeEnv(**kwargs).action_values)
    if figures["gait.png"]:
        write_gait_figure(folder / "gait.png", rollout, k, f"{cfg.robot.name} {cfg.task.name}, seed {seed}")
    if figures["rollout.gif"]:
        from ..analysis.animation import write_rollout_animation

        title = f"{cfg.robot.name} {cfg.task.name}, seed {seed}, greedy rollout"
        write_rollout_animation(folder / "rollout.gif", SnakeEnv(**kwargs).robot, rollout, k, title)
