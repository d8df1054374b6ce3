"""Deep Q-learning for snake robots: Algorithm 1 of the paper, `train(cfg, run_dir)` (its Hydra app,
`python -m snake_dqn.train`, is snake_dqn.apps.train).

`train(cfg, run_dir)` is the whole algorithm, top to bottom, and can be called from Python; the
learner is `snake_dqn.dqn.make_agent`'s (the engine of agent.engine; its options in `AgentConfig`),
and the harness beside the loop (TensorBoard, evaluations against the optimal policy, checkpoints,
outputs) is `snake_dqn.run.harness`.
Seeds train in lockstep: every tensor has a leading seed axis K, and seed k of a K-seed run is the
one-seed run with that seed (each has its own generators for the environment, exploration,
replay sampling and initial weights).
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from ..common.threads import compute_threads
from ..dqn.loop import algorithm1
from ..envs.delay import wrap_latency
from ..envs.perturb import PerturbedVectorEnv, make_perturbation, perturbed_kwargs
from .backends import make_backend_env
from .checkpoint import CHECKPOINT, latency_choices, latency_of, seed_dirs  # noqa: F401  (CHECKPOINT, seed_dirs: public here)
from .config import (
    AgentConfig,
    backend_kwargs,
    checked_by_preflight,
    env_kwargs,
    perturbed,
    run_seeds,
    validate,
)
from .folder_lock import hold_run_folder
from .harness import Harness
from .interrupt import stop_on_signals
from .learner import build_agent
from .starts import EpisodeLatencies, WeakestStarts


def train(cfg: DictConfig, run_dir: str | Path) -> list[dict]:
    """Train every seed of `cfg` with Algorithm 1 and write the run's outputs to `run_dir`.

    The seeds train in lockstep as one batch; seed k equals its one-seed run. With `resume=true` in
    `cfg`, training continues from `run_dir/checkpoint.pt`. On SIGINT or SIGTERM the run finishes its
    iteration, writes its checkpoint and raises `RunInterrupted`; `resume=true` then continues it to
    exactly where an uninterrupted run ends.

    Args:
        cfg: A training config, as `compose_train_config` composes it (or the Hydra app).
        run_dir: The run's folder: `metrics.json`, `checkpoint.pt`, `tb/`, `train.log` and the
            figures land in it (per seed in `seed_<s>/` when several seeds train).

    Returns:
        One metrics dict per seed, as written to its `metrics.json`: the final evaluation (`eval`,
        with `fraction_of_optimal`), the periodic evaluations and the wall time.

    Raises:
        ConfigError: A setting cannot train (the message names key and value), `resume=true` finds
            no checkpoint, another training writes into `run_dir` now (`FolderInUse`), or the
            values explode during training (`TrainingDiverged`).
        RunInterrupted: SIGINT or SIGTERM stopped the run (snake_dqn.run.interrupt); its checkpoint
            is written.
    """
    with stop_on_signals():
        return _train(cfg, run_dir)


def _train(cfg: DictConfig, run_dir: str | Path) -> list[dict]:
    if not checked_by_preflight(cfg, run_dir):  # the command line validated its jobs already
        validate(cfg)
    with hold_run_folder(run_dir) as folder:  # no second training writes into this folder meanwhile
        with compute_threads(cfg.torch_threads):
            return _train_in(cfg, folder)


def _train_in(cfg: DictConfig, run_dir: Path) -> list[dict]:
    agent_cfg: AgentConfig = OmegaConf.to_object(cfg.agent)  # plain attributes: no lookups in the loop
    seeds = run_seeds(cfg)
    kwargs = env_kwargs(cfg)
    env = training_env(cfg, seeds, kwargs)
    # Initialise replay memory D to capacity N_memory; Q and Q-hat with random weights, theta- = theta.
    agent = build_agent(agent_cfg, env, seeds)  # agent.engine: fast (compiled kernels) or torch (autograd)
    harness = Harness(cfg, run_dir, seeds, agent, env)
    start_options = episode_starts(agent_cfg, env, harness, seeds)
    choices = latency_choices(cfg)
    if choices:  # task.latency_choices: each episode's latency drawn per seed
        start_options = EpisodeLatencies(choices, seeds, start_options)
    # M episodes of T iterations (snake_dqn/dqn/loop.py): act, store, learn, copy the target.
    return algorithm1(agent, env, seeds, start_options, harness)


def episode_starts(agent_cfg: AgentConfig, env, harness: Harness, seeds: list[int]):
    """Where episodes start (agent.start): reset options, or a function of the episode giving them."""
    if agent_cfg.start == "fixed":
        return {"alpha": env.robot.start_shape(), "theta": 0.0}
    if agent_cfg.start == "weakest":  # where the current greedy policy scores worst
        share = agent_cfg.weakest_start_share
        return WeakestStarts(harness, seeds, 0.5 if share is None else share)
    return None


def training_env(cfg, seeds: list[int], kwargs: dict):
    """The K copies the seeds train on: the robot of robot.backend, perturbed or randomised when
    robot.perturbation or robot.randomize say so (snake_dqn.envs.perturb)."""
    if not perturbed(cfg):
        env = make_backend_env(len(seeds), **backend_kwargs(cfg), **kwargs)
    else:
        perturbation = make_perturbation(OmegaConf.to_container(cfg.robot.perturbation))
        base = make_backend_env(len(seeds), **backend_kwargs(cfg), **perturbed_kwargs(kwargs, perturbation))
        env = PerturbedVectorEnv(base, perturbation, seeds, OmegaConf.to_container(cfg.robot.randomize))
    return wrap_latency(env, latency_of(cfg))
