"""The robot as a physical one would differ from its model: perturbations, on either backend.

`Perturbation` holds what can be off, each 0 (or 1 for a scale) when exact:

- velocity_scale, velocity_noise: the joints execute scale x the commanded velocity, plus Gaussian
  noise of velocity_noise x a_max per joint and action (a servo's gain error and jitter);
- latency: seconds, a multiple of t_interval: the joints execute the action chosen latency /
  t_interval actions earlier (none before the first: they hold still);
- angle_quantum: the observed joint angles are rounded to multiples of it (the released code's
  physical robot read +-40 degrees in 10-degree steps);
- pose_noise: Gaussian noise (length units and radians) on the observed heading and on the measured
  dx, dtheta and heading the reward is computed from (a tracking camera);
- drag_ratio_error, link_length_error: the robot's drag ratio (swimmer) and link lengths are
  (1 + error) times the model's (`perturbed_kwargs`; a model mismatch, fixed for a run).

    python -m snake_dqn.perturb run_dirs=[RUN,...] out=results/robustness   # robustness curves

`PerturbedVectorEnv(env, perturbation, seed)` wraps a SnakeVectorEnv or MujocoSwimmerVectorEnv (built
with `perturbed_kwargs`), so training, evaluation and the study use the same wrapper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np


@dataclass(frozen=True)
class Perturbation:
    velocity_scale: float = 1.0
    velocity_noise: float = 0.0
    latency: float = 0.0
    angle_quantum: float = 0.0
    pose_noise: float = 0.0
    drag_ratio_error: float = 0.0
    link_length_error: float = 0.0

    def check(self, t_interval: float) -> None:
        """ValueError naming the key and the value for a setting out of range."""
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"perturbation.{f.name}={value!r} is invalid: must be a finite number")
        for name in ("velocity_noise", "latency", "angle_quantum", "pose_noise"):
            if getattr(self, name) < 0:
                raise ValueError(f"perturbation.{name}={getattr(self, name)!r} is invalid: must be >= 0")
        if self.velocity_scale <= 0:
            raise ValueError(
                f"perturbation.velocity_scale={self.velocity_scale!r} is invalid: must be positive"
            )
        for name in ("drag_ratio_error", "link_length_error"):
            if getattr(self, name) <= -1:
                raise ValueError(f"perturbation.{name}={getattr(self, name)!r} is invalid: must be > -1")
        steps = self.latency / t_interval
        if abs(steps - round(steps)) > 1e-9:
            raise ValueError(
                f"perturbation.latency={self.latency!r} is invalid: "
                f"must be a multiple of t_interval={t_interval!r}"
            )

    @property
    def exact(self) -> bool:
        return self == Perturbation()


def make_perturbation(values: dict | Perturbation | None) -> Perturbation:
    if isinstance(values, Perturbation):
        return values
    values = dict(values or {})
    known = [f.name for f in fields(Perturbation)]
    for key, value in values.items():
        if key not in known:
            raise ValueError(f"perturbation.{key}={value!r} is not a perturbation (known: {known})")
    return Perturbation(**values)


def perturbed_kwargs(env_kwargs: dict, perturbation: Perturbation) -> dict:
    """SnakeEnv arguments with the model mismatch applied to the robot's parameters."""
    robot_kwargs = dict(env_kwargs.get("robot_kwargs") or {})
    if perturbation.link_length_error:
        robot_kwargs["link_length"] = robot_kwargs.get("link_length", 1.0) * (
            1 + perturbation.link_length_error
        )
    if perturbation.drag_ratio_error:
        if env_kwargs.get("robot") != "swimmer":
            raise ValueError(
                f"perturbation.drag_ratio_error={perturbation.drag_ratio_error!r} is invalid: "
                f"the {env_kwargs.get('robot')} robot has no drag ratio"
            )
        robot_kwargs["drag_ratio"] = robot_kwargs.get("drag_ratio", 2.0) * (1 + perturbation.drag_ratio_error)
    return {**env_kwargs, "robot_kwargs": robot_kwargs}


class PerturbedVectorEnv:
    """A vector env whose joints, sensors and timing are perturbed; every other attribute is the
    wrapped env's (robot, action_values, alpha, pose, get_state, ...)."""

    def __init__(self, env, perturbation: Perturbation, seed: int = 0):
        perturbation.check(env.t_interval)
        self.env, self.perturbation = env, perturbation
        self.rng = np.random.default_rng([int(seed), 0x9E27])
        self._delay = int(round(perturbation.latency / env.t_interval))
        self._queue: list[np.ndarray] = []
        self._a_max = float(np.abs(env.action_values).max())
        env.velocity_hook = self._executed

    def __getattr__(self, name):
        return getattr(self.env, name)

    def _executed(self, commanded: np.ndarray) -> np.ndarray:
        p = self.perturbation
        if self._delay:
            self._queue.append(commanded)
            commanded = self._queue.pop(0) if len(self._queue) > self._delay else np.zeros_like(commanded)
        executed = commanded * p.velocity_scale
        if p.velocity_noise:
            executed = executed + self.rng.normal(0.0, p.velocity_noise * self._a_max, executed.shape)
        return executed

    def _observe(self, obs: np.ndarray) -> np.ndarray:
        p, n = self.perturbation, self.env.robot.n_joints
        obs = np.array(obs, dtype=np.float32)
        if p.angle_quantum:
            obs[:, :n] = np.round(obs[:, :n] / p.angle_quantum) * p.angle_quantum
        if p.pose_noise and obs.shape[1] > n:
            obs[:, n] += self.rng.normal(0.0, p.pose_noise, len(obs)).astype(np.float32)
        return obs

    def reset(self, **kwargs):
        self._queue = []
        obs, info = self.env.reset(**kwargs)
        return self._observe(obs), info

    def step(self, actions):
        obs, rewards, terminated, truncated, info = self.env.step(actions)
        if self.perturbation.pose_noise:  # the reward as the camera measures the motion
            sigma, k = self.perturbation.pose_noise, len(rewards)
            dx = info["dx"] + self.rng.normal(0.0, sigma, k)
            dtheta = info["dtheta"] + self.rng.normal(0.0, sigma, k)
            rewards = self.env.reward_fn(dx, dtheta, info["theta"] + self.rng.normal(0.0, sigma, k))
        return self._observe(obs), rewards, terminated, truncated, info


# ------------------------------------------------------------------------------ robustness curves

#: each perturbation's values in the robustness study (the first is the exact robot)
SWEEPS = {
    "velocity_scale": [1.0, 0.5, 0.75, 0.9, 1.1, 1.25, 1.5],
    "velocity_noise": [0.0, 0.05, 0.1, 0.2, 0.4],
    "latency": [0, 1, 2],  # in actions (times t_interval)
    "angle_quantum": [0.0, math.radians(5), math.radians(10), math.radians(20)],
    "pose_noise": [0.0, 0.05, 0.1, 0.2, 0.4],
    "drag_ratio_error": [0.0, -0.5, -0.25, 0.25, 0.5, 1.0],
    "link_length_error": [0.0, -0.2, -0.1, 0.1, 0.2],
}


#: perturbations that change the robot itself, so that its optimal policy changes too
MODEL_MISMATCH = ("drag_ratio_error", "link_length_error")


def robustness_rows(run_dir) -> list[dict]:
    """Every seed of a saved run under every perturbation of SWEEPS: the evaluation's displacement as
    a fraction of the exact robot's optimal policy (its Yardstick) and, for a model mismatch, of the
    changed robot's own optimal policy."""
    from omegaconf import OmegaConf

    from .config import backend_kwargs
    from .evaluate import _masked, load_checkpoint, load_network
    from .evaluation import greedy_rollout
    from .oracle import Yardstick
    from .report.statistics import iqm

    checkpoint = load_checkpoint(run_dir)
    cfg = OmegaConf.create(checkpoint["config"])
    network, kwargs = load_network(checkpoint)
    duration = float(cfg.task.eval_duration)
    stick = Yardstick(kwargs, float(cfg.agent.gamma), duration)
    backend = backend_kwargs(cfg) if OmegaConf.select(cfg, "robot.backend") else None
    rows = []
    for name, values in SWEEPS.items():
        if name == "drag_ratio_error" and cfg.robot.name != "swimmer":
            continue
        for value in values:
            setting = value * float(cfg.robot.t_interval) if name == "latency" else value
            perturbation = Perturbation(**{name: setting})
            rollout = greedy_rollout(network, kwargs, duration, _masked(cfg), backend, perturbation)
            seeds = range(len(checkpoint["seeds"]))
            fractions = [stick.fraction(stick.progress(rollout, k)) for k in seeds]
            # a changed robot has its own optimum: the gait measured against that one as well
            changed = name in MODEL_MISMATCH and value != 0
            own = (
                Yardstick(perturbed_kwargs(kwargs, perturbation), float(cfg.agent.gamma), duration)
                if changed
                else stick
            )
            own_fractions = [own.fraction(own.progress(rollout, k)) for k in seeds]
            rows.append(
                {
                    "robot": cfg.robot.name,
                    "task": cfg.task.name,
                    "perturbation": name,
                    "value": value,
                    "seeds": len(fractions),
                    "iqm": iqm(fractions),
                    "share_0.9": float(np.mean(np.asarray(fractions) >= 0.9)),
                    "iqm_of_own_optimum": iqm(own_fractions),
                    "fractions": fractions,
                }
            )
    return rows


USAGE = """python -m snake_dqn.perturb run_dirs=[RUN,...] [out=results/robustness]
Robustness curves: every seed of each run's greedy policy under each perturbation of
snake_dqn.perturb.SWEEPS, as fractions of the exact robot's optimal policy: robustness.md, .csv, .png."""


def _plot(rows: list[dict], path_stem) -> list:
    from .report.figures import plt, save

    names = list(dict.fromkeys(r["perturbation"] for r in rows))
    fig, axes = plt.subplots(
        1, len(names), figsize=(2.6 * len(names), 2.8), squeeze=False, constrained_layout=True
    )
    for ax, name in zip(axes[0], names):
        for label in dict.fromkeys(f"{r['robot']} {r['task']}" for r in rows):
            mine = sorted(
                (r for r in rows if r["perturbation"] == name and f"{r['robot']} {r['task']}" == label),
                key=lambda r: r["value"],
            )
            if mine:
                line = ax.plot([r["value"] for r in mine], [r["iqm"] for r in mine], "-o", ms=3, label=label)[
                    0
                ]
                if name in MODEL_MISMATCH:  # dotted: of the changed robot's own optimum
                    own = [r["iqm_of_own_optimum"] for r in mine]
                    ax.plot([r["value"] for r in mine], own, ":", color=line.get_color())
        ax.axhline(0.9, color="0.6", lw=0.8, ls="--")
        ax.set_title(name + (" (actions)" if name == "latency" else ""))
        ax.set_ylim(-0.1, max(1.2, ax.get_ylim()[1]))
    axes[0, 0].set_ylabel("IQM fraction of the optimum")
    axes[0, -1].legend(loc="lower right", fontsize=7)
    return save(fig, path_stem)


def _run(argv: list[str]) -> dict:
    from pathlib import Path

    from .evaluate import EvaluationError, parse_key_values
    from .io import write_csv
    from .report.tables import markdown_table, write_markdown

    args = parse_key_values(argv, {"run_dirs", "out"}, USAGE)
    run_dirs = args.get("run_dirs")
    if not isinstance(run_dirs, list) or not run_dirs:
        raise EvaluationError(f"run_dirs={run_dirs!r} is invalid: a list of run directories, [RUN,...]")
    out = Path(args.get("out", "results/robustness"))
    rows = [row for run_dir in run_dirs for row in robustness_rows(run_dir)]
    out.mkdir(parents=True, exist_ok=True)
    header = ["robot", "task", "perturbation", "value", "seeds", "iqm", "share_0.9", "iqm_of_own_optimum"]
    table = [[r[h] for h in header] for r in rows]
    write_csv(
        out / "robustness.csv",
        header + ["fractions"],
        [t + [";".join(f"{f:.4g}" for f in r["fractions"])] for t, r in zip(table, rows)],
    )
    made = _plot(rows, out / "robustness")
    text = ["# Robustness of the learned gaits", "", __doc__.split("\n\n")[1].strip(), ""]
    text += [f"Runs: {', '.join(f'`{d}`' for d in run_dirs)}. Latency in actions (x t_interval).", ""]
    text += [markdown_table(header, table), "", f"Figure: `{made[0].name}`"]
    write_markdown(out / "robustness.md", text)
    return {"out": str(out / "robustness.md"), "rows": len(rows)}


def main(argv: list[str] | None = None) -> None:
    from .evaluate import run_command

    run_command(argv, USAGE, _run)


if __name__ == "__main__":
    main()
