"""Deep Q-learning for snake robots: Algorithm 1 of the paper as a Hydra app.

    python -m snake_dqn.train robot=swimmer task=forward seed=0
    python -m snake_dqn.train robot=wheeled task=rotate_left seeds=[0,1,2]   # three seeds in lockstep
    python -m snake_dqn.train hydra.run.dir=outputs/my-run resume=true      # continue from checkpoint.pt

`train(cfg, run_dir)` is the whole algorithm, top to bottom, and can be called from Python; the
learner is `snake_dqn.dqn.make_agent`'s (the engine of agent.engine; its options in `AgentConfig`),
and the harness beside the loop (TensorBoard, evaluations against the optimal policy, checkpoints,
outputs) is `snake_dqn.harness`.
Seeds train in lockstep: every tensor has a leading seed axis K, and seed k of a K-seed run is the
one-seed run with that seed (each has its own generators for the environment, exploration,
replay sampling and initial weights).
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import sys
import time
from pathlib import Path

import hydra
import numpy as np
import torch
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from .config import (
    CONFIG_DIR,
    AgentConfig,
    ConfigError,
    backend_kwargs,
    env_kwargs,
    perturbed,
    register_configs,
    run_seeds,
    validate,
)
from .dqn import make_agent
from .dqn.loop import algorithm1
from .envs import make_backend_env
from .harness import CHECKPOINT, Harness, seed_dirs  # noqa: F401  (CHECKPOINT, seed_dirs: public here)
from .io import atomic_write


def train(cfg: DictConfig, run_dir: str | Path) -> list[dict]:
    """Train every seed of `cfg` (Algorithm 1) and write the run's outputs to `run_dir`.

    Returns one metrics dict per seed (also written as metrics.json)."""
    validate(cfg)
    agent_cfg: AgentConfig = OmegaConf.to_object(cfg.agent)  # plain attributes: no lookups in the loop
    seeds = run_seeds(cfg)
    torch.set_num_threads(cfg.torch_threads)
    kwargs = env_kwargs(cfg)
    env = training_env(cfg, seeds, kwargs)
    start_options = {"alpha": env.robot.start_shape(), "theta": 0.0} if agent_cfg.start == "fixed" else None

    # Initialise replay memory D to capacity N_memory; Q and Q-hat with random weights, theta- = theta.
    agent = make_agent(agent_cfg, env, seeds)  # agent.engine: fast (numpy) or torch (autograd)
    harness = Harness(cfg, Path(run_dir), seeds, agent, env)
    # M episodes of T iterations (snake_dqn/dqn/loop.py): act, store, learn, copy the target.
    return algorithm1(agent, env, seeds, start_options, harness)


def training_env(cfg, seeds: list[int], kwargs: dict):
    """The K copies the seeds train on: the robot of robot.backend, perturbed or randomised when
    robot.perturbation or robot.randomize say so (snake_dqn.perturb)."""
    if not perturbed(cfg):
        return make_backend_env(len(seeds), **backend_kwargs(cfg), **kwargs)
    from .perturb import PerturbedVectorEnv, make_perturbation, perturbed_kwargs

    perturbation = make_perturbation(OmegaConf.to_container(cfg.robot.perturbation))
    base = make_backend_env(len(seeds), **backend_kwargs(cfg), **perturbed_kwargs(kwargs, perturbation))
    return PerturbedVectorEnv(base, perturbation, seeds, OmegaConf.to_container(cfg.robot.randomize))


register_configs()


log = logging.getLogger("snake_dqn.train")

#: When this process started using the package: a run directory made after it is this run's own.
_STARTED = time.time()


def _after_config_error(run_dir: Path, error: ConfigError, multirun: bool, resume: bool) -> None:
    """A job of a sweep keeps its directory with error.txt, so the sweep's report can say which job
    failed and why. A single run removes the directory Hydra made for it, but only when this run made
    it (new since the process started, nothing in it but Hydra's own files) and it is not a resume:
    a directory the run did not create is never deleted."""
    if multirun:
        atomic_write(run_dir / "error.txt", lambda tmp: tmp.write_text(f"{error}\n"))
        return
    if resume or not run_dir.exists() or run_dir.stat().st_mtime < _STARTED - 1.0:
        return
    if all(p.name == ".hydra" or p.suffix == ".log" for p in run_dir.iterdir()):
        shutil.rmtree(run_dir)


def _resume_config(run_dir: Path, overrides: list[str]) -> DictConfig:
    """On resume the configuration is the checkpoint's, with only the command line's own overrides on
    top (train() then refuses any that change what was trained); Hydra's files in .hydra/ are put
    back to the run's (Hydra rewrote them for this command)."""
    from .resume import config_to_resume

    cfg, saved = config_to_resume(run_dir, overrides)
    hydra_dir = run_dir / ".hydra"
    if hydra_dir.is_dir():
        atomic_write(hydra_dir / "config.yaml", lambda tmp: tmp.write_text(OmegaConf.to_yaml(cfg)))
        saved_overrides = saved.overrides
        if saved_overrides is not None:
            text = OmegaConf.to_yaml(
                OmegaConf.create(saved_overrides + [o for o in overrides if o not in saved_overrides])
            )
            atomic_write(hydra_dir / "overrides.yaml", lambda tmp: tmp.write_text(text))
    return cfg


@hydra.main(version_base="1.3", config_path=CONFIG_DIR, config_name="train")
def hydra_app(cfg: DictConfig) -> None:
    """One job: a single run, or one job of a sweep (what Hydra's launchers call)."""
    hydra_cfg = HydraConfig.get()
    run_dir = Path(hydra_cfg.runtime.output_dir)
    multirun = hydra_cfg.mode == RunMode.MULTIRUN
    if multirun:  # a sweep's console gets one line per finished job; each job's train.log gets it all
        for handler in logging.getLogger().handlers:
            if not isinstance(handler, logging.FileHandler):
                handler.addFilter(lambda record: record.name != "snake_dqn.harness")
    try:
        if cfg.resume:
            cfg = _resume_config(run_dir, list(hydra_cfg.overrides.task))
        metrics = train(cfg, run_dir)  # validates before it writes anything
    except ConfigError as error:
        _after_config_error(run_dir, error, multirun, bool(cfg.get("resume")))
        if os.environ.get("HYDRA_FULL_ERROR") == "1":
            raise
        if multirun:  # one line on the console; the sweep goes on, and main() exits non-zero
            log.error("job failed: %s (%s)", error, run_dir / "error.txt")
            return
        print(f"error: {error}", file=sys.stderr)
        sys.exit(1)
    summary = [
        {key: m[key] for key in ("robot", "task", "seed", "wall_seconds")} | m["eval"] for m in metrics
    ]
    fractions = np.array([m["eval"]["fraction_of_optimal"] for m in metrics])
    line = (
        f"{cfg.robot.name} {cfg.task.name}: {len(metrics)} seed(s), fraction of the optimal policy "
        f"median {np.median(fractions):.3f}, {int((fractions >= 0.9).sum())}/{len(fractions)} seeds >= 0.9, "
        f"{metrics[0]['wall_seconds']:.0f} s; outputs in {run_dir}"
    )
    log.info(line)  # in a sweep: the one progress line per finished job on the console
    if not multirun:
        print(json.dumps(summary if len(summary) > 1 else summary[0]))


def main() -> None:
    """`python -m snake_dqn.train ARGS` (and `snake-dqn-train`): the command line is checked first
    (snake_dqn.preflight: every job composed and validated, its folder its own), so a bad input gets
    one line and leaves nothing behind; then Hydra runs it."""
    from .preflight import CommandLineError, check

    try:
        job_dirs, pins = check(sys.argv[1:])
    except CommandLineError as error:
        if os.environ.get("HYDRA_FULL_ERROR") == "1":
            raise
        print(f"error: {error}", file=sys.stderr)
        sys.exit(1)
    sys.argv += pins  # a folder named by the clock is the one the check looked at
    hydra_app()
    failed = [d for d in job_dirs if (d / "error.txt").is_file()]
    if failed:
        print(
            f"error: {len(failed)} of {len(job_dirs)} jobs failed, see {failed[0] / 'error.txt'}",
            file=sys.stderr,
        )
        sys.exit(1)


if __name__ == "__main__":
    main()
