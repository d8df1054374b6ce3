"""Greedy rollouts of a trained Q-network from the documented start state, and their outputs;
`evaluate_run`, what `python -m snake_dqn.evaluate` does with a saved run."""

from __future__ import annotations

import csv
import os
from functools import partial
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from ..analysis.oracle import Yardstick, delayed_optimal_rollout
from ..common.errors import UsageError
from ..common.files import atomic_write, scratch_beside, write_json
from ..dqn import FastQ, QNetwork
from ..dqn.fast_engine import greedy_actions, q_function  # noqa: F401  (greedy_actions: public here too)
from ..envs import SnakeEnv
from ..envs.delay import wrap_latency
from ..envs.perturb import Perturbation, PerturbedVectorEnv, check_ranges, perturbed_kwargs
from ..envs.rollout import rollout
from .backends import make_backend_env
from .checkpoint import Latency, latency_of, load_checkpoint, load_network, seed_dirs, trained_with_mask
from .config import CONFIG_DIR, backend_kwargs
from .evaluate_args import checked_duration, checked_starts


def policy_rollout(
    policy,
    n_seeds: int,
    env_kwargs: dict,
    duration: float,
    backend: dict | None = None,
    perturbation=None,
    latency: tuple[int, bool] = (0, True),
    start=None,
    randomized: tuple[dict, list[int]] | None = None,
) -> dict[str, np.ndarray]:
    """`snake_dqn.envs.rollout.rollout` of `policy` in K copies of the env of `env_kwargs` (from joint
    angles `start`, default the robot's start shape).

    `backend`: make_backend_env's backend and physics (None: the exact kinematic step);
    `perturbation`: a snake_dqn.envs.perturb.Perturbation of the robot the policy runs on (None: exact);
    `latency`: (actions, aware[, max_latency]) of task.latency (a run's `latency_of`;
    snake_dqn.envs.delay.wrap_latency);
    `randomized`: (ranges, seeds): a randomised robot, robot.randomize's {name: [low, high]} drawn
    for copy k from a generator of seeds[k] (None: exact)."""
    if randomized is not None:
        ranges, seeds = randomized
        base = make_backend_env(n_seeds, **(backend or {}), **env_kwargs)
        env = PerturbedVectorEnv(base, Perturbation(), list(seeds), ranges)
    elif perturbation is not None and not perturbation.exact:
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
    randomized: tuple[dict, list[int]] | None = None,
) -> dict[str, np.ndarray]:
    """Every seed's greedy policy (argmax_a Q; with `masked`, over the actions that move the joints,
    as agent.mask_null_actions trains it) rolled out by `policy_rollout`."""
    network = q_function(network)
    k = network.n_seeds

    def policy(obs, env):
        return greedy_actions(network, obs, env.action_masks() if masked else None)

    return policy_rollout(policy, k, env_kwargs, duration, backend, perturbation, latency, start, randomized)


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
    interrupted or failed call leaves `out` as it was (the temporary folder, its own, removed:
    `scratch_beside`). Returns the names of the files written."""
    out.parent.mkdir(parents=True, exist_ok=True)
    with scratch_beside(out, "partial-", folder=True) as partial:
        write(partial)
        names = sorted(p.name for p in partial.iterdir())
        out.mkdir(exist_ok=True)
        for name in names:
            os.replace(partial / name, out / name)
    return names


def evaluate_run(
    run_dir: str | Path,
    duration: float | None = None,
    gait_figure: bool = True,
    video: bool = False,
    backend: str | None = None,
    latency: int | None = None,
    robot: str | None = None,
    every_start: bool = False,
    off_lattice_starts: int = 0,
) -> list[dict]:
    """Evaluate a saved run's greedy policy, every seed, and write the results beside it: in the
    conditions it trained in, or in another one. Each seed's outputs go to `eval_<duration>s/` in
    its folder, a suffix per condition other than the run's own (`_mujoco`, `_latency<k>`,
    `_randomized`): `metrics.json`, `rollout.csv`, and `gait.png` and `rollout.gif` when asked.
    Every fraction is of the optimal policy of the paper's task on the exact robot without latency,
    from the same start (docs/evaluation.md#in-another-condition).

    Args:
        run_dir: A run's folder, holding its `checkpoint.pt`.
        duration: Seconds of the greedy rollout; None takes the task's `eval_duration`.
        gait_figure: Write `gait.png`, the joint angles and the path.
        video: Write `rollout.gif`, an animation of the rollout.
        backend: `"kinematic"` or `"mujoco"`; None evaluates on the backend the run trained on.
        latency: Actions of latency (task.latency); None: the run's own. A run trained with
            task.latency_choices takes any up to their largest, one with no pending actions in its
            observation runs delay-unaware, one delay-aware at a fixed latency only that one.
        robot: `"exact"` (None) or `"randomized"`: the run's robot.randomize ranges (those of
            conf/variant/randomized.yaml for a run without), drawn per seed from (2**32 + seed).
        every_start: Also from every joint state of the lattice, each against its own optimum.
        off_lattice_starts: With `every_start`, also from this many random starts off the lattice.

    Returns:
        One dict per seed: robot, task, seed, iteration, backend, latency, randomize (the ranges),
        dx, dy, dtheta, `fraction_of_optimal` (at a latency also `delay_optimum_fraction`, the delay
        MDP's optimum as the same fraction), the every-start figures when asked, and `outputs`.

    Raises:
        UsageError: `run_dir` holds no readable checkpoint, or an argument is invalid or cannot
            apply to this run (the message names it and its value), before any rollout.
    """
    duration = checked_duration(duration)
    every_start, off_lattice_starts = checked_starts(every_start, off_lattice_starts)
    checkpoint = load_checkpoint(run_dir)
    cfg = OmegaConf.create(checkpoint["config"])
    duration = float(cfg.task.eval_duration if duration is None else duration)
    condition = _condition(cfg, duration, backend, latency, robot, every_start)
    scores = _scores(checkpoint, cfg, condition, every_start, off_lattice_starts)
    figures = {"gait.png": gait_figure, "rollout.gif": video}
    return [
        _seed_result(checkpoint, cfg, condition, scores, k, seed, directory, figures)
        for k, (seed, directory) in enumerate(
            zip(checkpoint["seeds"], seed_dirs(Path(run_dir), checkpoint["seeds"]))
        )
    ]


def _condition(cfg, duration: float, backend, latency, robot, every_start: bool) -> dict:
    """What the evaluation runs in: duration, backend, Latency, randomisation ranges (None: exact)
    and the suffix of its output folder; UsageError where one cannot apply to the run."""
    backend_args, suffix = _backend(cfg, backend)
    lag, lag_suffix = _latency(cfg, latency)
    ranges, robot_suffix = _robot(cfg, robot)
    if every_start and backend_args["backend"] != "kinematic":
        raise UsageError(
            f"every_start=true is invalid with backend={backend_args['backend']!r}: it scores the "
            "kinematic robot"
        )
    return {
        "duration": duration,
        "backend": backend_args,
        "latency": lag,
        "ranges": ranges,
        "folder": f"eval_{duration:g}s{suffix}{lag_suffix}{robot_suffix}",
    }


def _scores(checkpoint: dict, cfg, condition: dict, every_start: bool, off_lattice_starts: int) -> dict:
    """Every seed's rollout in the condition, the yardstick, the every-start figures (or None) and
    the delay MDP's optimum as a fraction (None without a latency)."""
    network, kwargs = load_network(checkpoint)
    duration, lag, ranges = condition["duration"], condition["latency"], condition["ranges"]
    randomized = (ranges, [2**32 + int(s) for s in checkpoint["seeds"]]) if ranges else None
    masked, backend_args = trained_with_mask(cfg), condition["backend"]

    def rollout_from(start=None):
        return greedy_rollout(network, kwargs, duration, masked, backend_args, None, lag, start, randomized)

    stick = Yardstick(kwargs, float(cfg.agent.gamma), duration)
    out = {"kwargs": kwargs, "rollout": rollout_from(), "stick": stick, "every": None, "delay": None}
    if every_start:
        out["every"] = stick.every_start(rollout_from)
        if off_lattice_starts:
            off = stick.every_start(rollout_from, stick.off_lattice_starts(off_lattice_starts))
            out["every"].update({f"off_lattice_{key}": value for key, value in off.items()})
    if lag.actions:  # what the delay costs even the best policy (experiments/latency_oracle.py's)
        best = delayed_optimal_rollout(stick.reference, duration, lag.actions)
        out["delay"] = stick.fraction(stick.progress(best, 0))
    return out


def _seed_result(checkpoint, cfg, condition, scores, k: int, seed: int, directory: Path, figures) -> dict:
    """Seed k's result, its files written all or nothing into the condition's folder."""
    rollout, stick = scores["rollout"], scores["stick"]
    out = directory / condition["folder"]
    result = {
        "robot": cfg.robot.name,
        "task": cfg.task.name,
        "seed": seed,
        "iteration": checkpoint["progress"]["iteration"],
        "backend": condition["backend"]["backend"],
        "latency": condition["latency"].actions,
        "randomize": {name: list(bounds) for name, bounds in (condition["ranges"] or {}).items()},
        **displacement(rollout, k),
        "fraction_of_optimal": stick.fraction(stick.progress(rollout, k)),
    }
    if scores["delay"] is not None:
        result["delay_optimum_fraction"] = scores["delay"]
    if scores["every"] is not None:
        result.update(_every_start_fields(scores["every"], k))
    write = partial(_write_seed, cfg, scores["kwargs"], rollout, k, seed, result, figures)
    result["written"] = _write_all_or_nothing(out, write)  # what this call wrote (not a metrics field)
    result["outputs"] = str(out)  # where it wrote (not a field of its metrics.json)
    return result


def _number(value) -> float | None:
    return None if np.isnan(value) else float(value)


def _every_start_fields(every: dict, k: int) -> dict:
    """Seed k's figures from every start (Yardstick.every_start), null where the optimum makes no
    progress from a start; the starts themselves too."""
    out = {
        "fraction_all_starts_min": _number(every["min"][k]),
        "fraction_all_starts_mean": _number(every["mean"][k]),
        "fraction_by_start": [_number(f) for f in every["fractions"][k]],
        "starts": every["starts"].tolist(),
    }
    if "off_lattice_min" in every:
        out["fraction_off_lattice_min"] = _number(every["off_lattice_min"][k])
        out["fraction_off_lattice_mean"] = _number(every["off_lattice_mean"][k])
        out["fraction_by_off_lattice_start"] = [_number(f) for f in every["off_lattice_fractions"][k]]
        out["off_lattice_starts"] = every["off_lattice_starts"].tolist()
    return out


def _latency(cfg, latency) -> tuple[Latency, str]:
    """The evaluation's Latency for a run and the suffix of its output folder ('' for the run's own
    latency); UsageError where the run's observation cannot carry it."""
    own = latency_of(cfg)
    if latency is None:
        return own, ""
    if isinstance(latency, bool) or not isinstance(latency, (int, np.integer)) or latency < 0:
        raise UsageError(f"task.latency={latency!r} is invalid: a whole number of actions >= 0")
    latency = int(latency)
    suffix = "" if latency == own.actions else f"_latency{latency}"
    if own.max_latency is not None and own.aware:  # trained with task.latency_choices
        if latency > own.max_latency:
            raise UsageError(
                f"task.latency={latency} is invalid: this run's observation carries up to "
                f"{own.max_latency} pending actions (task.latency_choices="
                f"{[int(k) for k in cfg.task.latency_choices]})"
            )
        return own._replace(actions=latency), suffix
    if own.aware and own.actions:  # its observation has exactly own.actions pending slots
        if latency != own.actions:
            raise UsageError(
                f"task.latency={latency} is invalid: this run's observation carries {own.actions} "
                f"pending action(s) (it trained with task.latency={own.actions}); a run trained with "
                "task.latency_choices serves several latencies"
            )
        return own, suffix
    return Latency(latency, False, None), suffix  # the robot's state alone, as it trained


def _robot(cfg, robot) -> tuple[dict | None, str]:
    """The randomisation ranges of the evaluation's robot (None: exact) and its folder's suffix."""
    if robot is None or robot == "exact":
        return None, ""
    if robot != "randomized":
        raise UsageError(f"robot={robot!r} is invalid: one of ['exact', 'randomized']")
    own = OmegaConf.select(cfg, "robot.randomize", default=None)
    own = OmegaConf.to_container(own) if OmegaConf.is_config(own) else (own or {})
    if not own:  # the package's randomised robot, as +variant=randomized trains on it
        variant = OmegaConf.load(Path(CONFIG_DIR) / "variant" / "randomized.yaml")
        own = OmegaConf.to_container(variant.robot.randomize)
    return check_ranges(own, float(cfg.robot.t_interval)), "_randomized"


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
