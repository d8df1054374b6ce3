"""Greedy rollout of a saved run: python -m snake_dqn.evaluate run_dir=PATH [duration=SECONDS].

Loads run_dir/checkpoint.pt (with the config saved inside it), rolls every seed's greedy policy out
from the documented start state (robot.start_shape(), theta = 0) for `duration` seconds (default: the
task's eval_duration, 200 s translation and 400 s rotation), and writes, per seed, eval_<duration>s/
rollout.csv, metrics.json and gait.png; prints the displacements as JSON.

From Python, `snake_dqn.load_policy(run_dir)` gives the trained greedy policy as a callable.
"""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

import numpy as np
import torch
from omegaconf import OmegaConf

from .config import backend_kwargs, env_kwargs
from .dqn import QNetwork
from .dqn.network import q_function
from .envs import SnakeEnv
from .evaluation import displacement, greedy_rollout, write_gait_figure, write_rollout_csv
from .io import write_json
from .oracle import Yardstick
from .train import CHECKPOINT, seed_dirs

USAGE = """usage: python -m snake_dqn.evaluate run_dir=PATH [duration=SECONDS] [gait_figure=BOOL] [video=BOOL]
                                    [backend=kinematic|mujoco]

  run_dir      a training run's directory (it holds checkpoint.pt)
  duration     seconds of the greedy rollout (default: the task's eval_duration, 200 or 400)
  gait_figure  also draw gait.png per seed (default: true)
  video        also write rollout.gif per seed (and rollout.mp4 where ffmpeg exists; default: false)
  backend      the robot to roll the policy out on (default: the one it trained on); another one
               writes eval_<duration>s_<backend>/ (a kinematic-trained gait run in MuJoCo: transfer)"""
KEYS = {"run_dir", "duration", "gait_figure", "video", "backend"}


class EvaluationError(ValueError):
    """A bad argument or an unreadable run; the message names the key and the value."""


def load_checkpoint(run_dir: str | Path) -> dict:
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise EvaluationError(f"run_dir={str(run_dir)!r} is not a directory")
    path = run_dir / CHECKPOINT
    if not path.is_file():
        raise EvaluationError(f"run_dir={str(run_dir)!r} holds no {CHECKPOINT}")
    try:
        checkpoint = torch.load(path, weights_only=False)
        checkpoint["agent"]["q"], checkpoint["config"], checkpoint["seeds"]
    except Exception as error:  # truncated zip, pickle garbage, another program's file
        raise EvaluationError(
            f"{path} is not a checkpoint of this package, or is damaged ({type(error).__name__})"
        ) from error
    return checkpoint


def load_network(checkpoint: dict):
    """The trained Q of a checkpoint: the paper's seed-stacked QNetwork, or (agent.network, torch
    engine) the torch engine's Q of that network. Returns it with the env's arguments."""
    cfg = OmegaConf.create(checkpoint["config"])
    kwargs = env_kwargs(cfg)
    env = SnakeEnv(**kwargs)
    if OmegaConf.select(cfg, "agent.network"):
        from .dqn.agent import input_scale
        from .dqn.torch_engine import build_q
        from .envs import make_backend_env

        a = cfg.agent
        scale = input_scale(make_backend_env(1, **kwargs), a.a_max) if a.scale_inputs else None
        q = build_q(a, env.observation_space.shape[0], env.action_values, list(checkpoint["seeds"]), scale)
        q.module.load_state_dict(checkpoint["agent"]["q"])
        return q, kwargs
    network = QNetwork(
        env.observation_space.shape[0],
        torch.as_tensor(env.action_values),
        tuple(cfg.agent.hidden),
        checkpoint["seeds"],
    )
    network.load_state_dict(checkpoint["agent"]["q"])  # includes input_scale
    return network, kwargs


class Policy:
    """The greedy policy argmax_a Q(s, a) of one seed of a trained run, for any Gymnasium loop:
    `policy(obs)` takes one observation (n_obs,) and returns an int, or a batch (B, n_obs) and
    returns B actions. `env_kwargs` are the settings it was trained with (SnakeEnv's arguments)."""

    def __init__(self, network: QNetwork, env_kwargs: dict, seed_index: int, seed: int, masked: bool = False):
        self.q = q_function(network)  # FastQ, or the torch engine's Q
        self.env_kwargs, self.seed = env_kwargs, seed
        self._k = seed_index
        #: trained with agent.mask_null_actions: the argmax runs over the actions that move the joints
        self.masked = bool(masked)
        self._env = SnakeEnv(**env_kwargs) if self.masked else None

    def __call__(self, obs):
        obs = np.asarray(obs, dtype=np.float32)
        batch = obs[None] if obs.ndim == 1 else obs
        q = self.q_values(batch)
        if self.masked:
            robot, env = self._env.robot, self._env
            allowed = robot.moving_actions(batch[:, : robot.n_joints], env.action_values, env.t_interval)
            q = np.where(allowed, q, -np.inf)
        actions = q.argmax(axis=-1)
        return int(actions[0]) if obs.ndim == 1 else actions

    def q_values(self, obs: np.ndarray) -> np.ndarray:
        """Q(s, a) of every action for a batch of observations (B, n_obs) -> (B, n_actions)."""
        stacked = np.zeros((self.q.n_seeds, *np.shape(obs)), dtype=np.float32)
        stacked[self._k] = obs
        return self.q.all_q_values(stacked)[self._k]


def load_policy(run_dir: str | Path, seed: int | None = None) -> Policy:
    """The greedy policy of a saved run (its first seed, or `seed`)."""
    checkpoint = load_checkpoint(run_dir)
    network, kwargs = load_network(checkpoint)
    seeds = list(checkpoint["seeds"])
    if seed is not None and seed not in seeds:
        raise EvaluationError(f"seed={seed!r} is not one of this run's seeds {seeds}")
    index = 0 if seed is None else seeds.index(seed)
    return Policy(
        network, kwargs, index, seeds[index], trained_with_mask(OmegaConf.create(checkpoint["config"]))
    )


def trained_with_mask(cfg) -> bool:
    """Whether the run chose among the actions that move the joints (a run from before the option: no)."""
    return bool(OmegaConf.select(cfg, "agent.mask_null_actions", default=False))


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
        raise EvaluationError(f"backend={backend!r} is invalid: one of ['kinematic', 'mujoco']")
    return {"backend": backend, "physics": {}}, f"_{backend}"


def evaluate_run(
    run_dir: str | Path,
    duration: float | None = None,
    gait_figure: bool = True,
    video: bool = False,
    backend: str | None = None,
) -> list[dict]:
    run_dir = Path(run_dir)
    if duration is not None:
        try:
            duration = float(duration)
        except (TypeError, ValueError):
            raise EvaluationError(f"duration={duration!r} is invalid: must be a positive number") from None
        if not math.isfinite(duration) or duration <= 0:
            raise EvaluationError(f"duration={duration!r} is invalid: must be a positive number")
    checkpoint = load_checkpoint(run_dir)
    cfg = OmegaConf.create(checkpoint["config"])
    duration = float(cfg.task.eval_duration if duration is None else duration)
    backend_args, suffix = _backend(cfg, backend)
    network, kwargs = load_network(checkpoint)
    rollout = greedy_rollout(network, kwargs, duration, trained_with_mask(cfg), backend_args)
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
        write_json(out / "metrics.json", result)
        write_rollout_csv(out / "rollout.csv", rollout, k, SnakeEnv(**kwargs).action_values)
        if gait_figure:
            write_gait_figure(out / "gait.png", rollout, k, f"{cfg.robot.name} {cfg.task.name}, seed {seed}")
        if video:
            from .animation import write_rollout_animation

            robot = SnakeEnv(**kwargs).robot
            title = f"{cfg.robot.name} {cfg.task.name}, seed {seed}, greedy rollout"
            write_rollout_animation(out / "rollout.gif", robot, rollout, k, title)
        result["outputs"] = str(out)  # where it wrote (not a field of its metrics.json)
        results.append(result)
    return results


def parse_key_values(argv: list[str], keys: set[str], usage: str) -> dict:
    """Command-line key=value arguments as a plain dict; an EvaluationError naming the first one that
    is not key=value or not one of `keys`."""
    malformed = [a for a in argv if "=" not in a]
    if malformed:
        raise EvaluationError(f"{malformed[0]!r} is not key=value ({usage.splitlines()[0]})")
    args = OmegaConf.to_container(OmegaConf.from_dotlist(argv))
    unknown = sorted(set(args) - keys)
    if unknown:
        raise EvaluationError(f"{unknown[0]}={args[unknown[0]]!r} is not a key (keys: {sorted(keys)})")
    return args


def run_command(argv: list[str] | None, usage: str, body) -> None:
    """A key=value command: --help prints `usage`; `body(argv)`'s result is printed as JSON; an
    EvaluationError is one line on stderr and exit status 1 (its traceback with HYDRA_FULL_ERROR=1)."""
    argv = sys.argv[1:] if argv is None else argv
    if any(a in ("-h", "--help", "help") for a in argv):
        print(usage)
        return
    try:
        result = body(argv)
    except EvaluationError as error:
        if os.environ.get("HYDRA_FULL_ERROR") == "1":
            raise
        print(f"error: {error}", file=sys.stderr)
        raise SystemExit(1) from None
    print(json.dumps(result))


def _evaluate_command(argv: list[str]):
    args = parse_key_values(argv, KEYS, USAGE)
    if "run_dir" not in args:
        raise EvaluationError("run_dir is required (python -m snake_dqn.evaluate run_dir=PATH)")
    flags = {key: args.get(key, key == "gait_figure") for key in ("gait_figure", "video")}
    for key, value in flags.items():
        if not isinstance(value, bool):
            raise EvaluationError(f"{key}={value!r} is invalid: must be true or false")
    backend = args.get("backend")
    results = evaluate_run(
        str(args["run_dir"]), args.get("duration"), flags["gait_figure"], flags["video"], backend
    )
    for result in results:  # the JSON goes to stdout; where the files went, to the console
        written = sorted(p.name for p in Path(result["outputs"]).iterdir())
        print(
            f"seed {result['seed']}: outputs in {result['outputs']} ({', '.join(written)})", file=sys.stderr
        )
    return results if len(results) > 1 else results[0]


def main(argv: list[str] | None = None) -> None:
    run_command(argv, USAGE, _evaluate_command)


if __name__ == "__main__":
    main()
