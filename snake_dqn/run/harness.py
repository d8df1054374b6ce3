"""The harness beside Algorithm 1's loop: TensorBoard, evaluations against the optimal policy,
checkpoints and the run's outputs. `train.train` calls it; nothing here changes what is learned."""

from __future__ import annotations

import dataclasses
import logging
import sys
import time
from pathlib import Path

import numpy as np
import torch
from omegaconf import OmegaConf
from torch.utils.tensorboard import SummaryWriter
from tqdm import tqdm

from ..analysis.oracle import Yardstick
from ..common.files import atomic_write, write_json
from .checkpoint import CHECKPOINT, latency_choices, latency_of, seed_dirs
from .config import ConfigError, backend_kwargs, env_kwargs
from .evaluation import (
    displacement,
    greedy_rollout,
    write_gait_figure,
    write_learning_curve,
    write_rollout_csv,
)
from .interrupt import RunInterrupted, requested
from .resume import check_resume
from .starts import episode_latency


def _number_or_none(value) -> float | None:
    """A float for metrics.json, or None (JSON null) for an undefined one (nan)."""
    return None if np.isnan(value) else float(value)


def _hydra_job_of(run_dir: Path):
    """Hydra's config of the job whose output folder is `run_dir`, else None (no Hydra app, or an
    app of the caller's own that trains into another folder)."""
    from hydra.core.hydra_config import HydraConfig

    if not HydraConfig.initialized():
        return None
    job = HydraConfig.get()
    return job if Path(job.runtime.output_dir).resolve() == Path(run_dir).resolve() else None


def config_line(run_dir: Path, seeds: list[int], overrides: list[str] | None, resumed: bool) -> str:
    """What the console says of the config: the run's overrides on the command line that started it
    (`overrides`, kept in the checkpoint), and where the whole config is written, rather than the
    whole of it on one line (about 2,000 characters)."""
    tb = "tb/" if len(seeds) == 1 else "seed_<s>/tb/"
    where = [f"TensorBoard's hyperparameters text ({tb})", f"{CHECKPOINT} (resolved)"]
    job = _hydra_job_of(run_dir)
    hydras = Path(run_dir) / job.output_subdir / "config.yaml" if job and job.output_subdir else None
    if hydras is not None and hydras.is_file():
        where.insert(0, str(hydras))
    whole = f"the whole of it in {', '.join(where)}"
    if overrides is None:  # not started by the command line (train(cfg, run_dir))
        return ("resumed; " if resumed else "") + whole
    said = " ".join(overrides) if overrides else "none"
    started = "resumed from the run started with" if resumed else "the defaults with"
    return f"{started} the overrides {said}; {whole}"


def peak_memory_mb() -> float:
    """This process's peak resident memory so far, in MB (shared by every seed it trains). On Linux
    the high-water mark of its own address space (VmHWM): getrusage's ru_maxrss survives execve, so a
    run started from a large process (a bench, a notebook) would report its parent's peak."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return float(line.split()[1]) / 1024  # kB
    except OSError:
        pass
    import resource

    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 2**20 if sys.platform == "darwin" else peak / 1024  # bytes on macOS, kB on Linux


log = logging.getLogger(
    "snake_dqn.harness"
)  # per-run detail: the job's train.log (and a single run's console)


class TrainingDiverged(ConfigError):
    """The values exploded: a setting (most often agent.lr) cannot train."""


def _hydra_overrides(run_dir: Path) -> list[str] | None:
    """The command line's overrides of the Hydra job that trains into `run_dir` (kept in the
    checkpoint for resume); None outside one."""
    job = _hydra_job_of(run_dir)
    if job is None:
        return None
    return [o for o in job.overrides.task if not o.startswith("resume=")]


class Harness:
    def __init__(self, cfg, run_dir: Path, seeds: list[int], agent, env):
        self.cfg, self.run_dir, self.seeds, self.agent, self.env = cfg, run_dir, seeds, agent, env
        self.kwargs = env_kwargs(cfg)
        self.total = cfg.agent.episodes * cfg.agent.iterations_per_episode
        self.eval_duration = float(cfg.task.eval_duration)
        self.masked = bool(cfg.agent.mask_null_actions)  # evaluate the policy as it was trained
        self.backend = backend_kwargs(cfg)  # and on the robot it was trained on
        self.latency = latency_of(cfg)  # and with its latency
        self.choices = latency_choices(cfg)  # task.latency_choices: the latencies drawn per episode
        self.yardstick = Yardstick(self.kwargs, cfg.agent.gamma, self.eval_duration, cfg.agent.reward_scale)
        self.dirs = seed_dirs(run_dir, seeds)
        self.progress = {"iteration": 0, "wall_seconds": 0.0, "episode_returns": [], "eval_history": []}
        self.obs, self.episode_return = None, np.zeros(len(seeds))
        self.overrides = _hydra_overrides(run_dir)  # the command line that started it (a resume keeps it)
        # plain ints: a DictConfig lookup costs microseconds, and these are read every iteration
        self.log_every, self.eval_every = int(cfg.log_every), int(cfg.eval_every)
        self.checkpoint_every = int(cfg.checkpoint_every)
        # Q values beyond 100 times what any reward of the task could sum to mean divergence.
        a, task = cfg.agent, cfg.task
        per_step = a.reward_scale * (task.c1 * 100.0 + task.c2 + 3.0 * task.c3)
        self.q_limit = 100.0 * per_step / max(1e-6, 1.0 - a.gamma) if a.gamma < 1 else 1e12

    # --------------------------------------------------------------------------- start

    def begin(self):
        """Resume from the checkpoint when asked; open the TensorBoard writers. Returns the iteration
        to continue from, the observation and the running episode return."""
        path = self.run_dir / CHECKPOINT
        if self.cfg.resume:
            if not path.exists():
                raise ConfigError(f"resume=true but there is no {path}")
            saved = torch.load(path, weights_only=False)
            check_resume(self.cfg, path, saved["progress"]["iteration"], saved["config"])
            self.overrides = saved.get("overrides")
            self.agent.load_state_dict(saved["agent"])
            self.env.set_state(saved["env"])
            self.progress, self.obs, self.episode_return = (
                saved["progress"],
                saved["obs"],
                saved["episode_return"],
            )
        start = self.progress["iteration"]
        # On resume, TensorBoard drops what the interrupted run logged after its checkpoint.
        purge = start + 1 if self.cfg.resume else None
        self.writers = [SummaryWriter(str(d / "tb"), purge_step=purge) for d in self.dirs]
        log.info(
            "run directory %s: %s %s, seeds %s, %d iterations from %d; the optimal policy moves %.4g %s "
            "in the %g s evaluation (the 1.0 of every fraction below)",
            self.run_dir,
            self.cfg.robot.name,
            self.cfg.task.name,
            self.seeds,
            self.total,
            start,
            self.yardstick.optimal_progress,
            "rad" if self.yardstick.reward.rotation else "length units",
            self.yardstick.duration,
        )
        resumed = bool(self.cfg.resume)
        log.info("config: %s", config_line(self.run_dir, self.seeds, self.overrides, resumed))
        if start == 0:
            text = "```yaml\n" + OmegaConf.to_yaml(self.cfg) + "```"
            for writer, seed in zip(self.writers, self.seeds):
                writer.add_text("hyperparameters", f"This learner's seed: {seed}\n\n{text}")
        self.started, self.wall_before = time.perf_counter(), self.progress["wall_seconds"]
        self.sps_clock, self.sps_iteration = time.perf_counter(), start
        show = self.cfg.progress and sys.stderr.isatty()
        self.bar = tqdm(total=self.total, initial=start, disable=not show, desc="iterations")
        if requested():  # asked to stop before the first iteration (a later job of a stopped sweep)
            self.stop(start)
        return start, self.obs, self.episode_return

    def wall_seconds(self) -> float:
        return self.wall_before + time.perf_counter() - self.started

    # ----------------------------------------------------------------------- each step

    def log_losses(self, t: int, td_error: np.ndarray, q_values: np.ndarray) -> None:
        # |Q| < q_limit (finite) is False for NaN and inf too: one reduction checks both
        if not np.abs(q_values).max() < self.q_limit:
            bad = [
                s
                for s, q in zip(self.seeds, q_values)
                if not (np.isfinite(q).all() and np.abs(q).max() < self.q_limit)
            ]
            raise TrainingDiverged(
                f"agent.lr={self.cfg.agent.lr!r} is likely too large: Q values of seeds {bad} left "
                f"[-{self.q_limit:.3g}, {self.q_limit:.3g}] (or became non-finite) at iteration {t}; "
                f"the last checkpoint written before that is kept"
            )
        if t % self.log_every:
            return
        td_loss = (td_error**2).mean(axis=1)  # (K,): each seed's own loss
        for k, writer in enumerate(self.writers):
            writer.add_scalar("losses/td_loss", td_loss[k], t)
            writer.add_scalar("losses/q_values", q_values[k].mean(), t)

    def after_iteration(self, t: int, epsilon: float, obs, episode_return, episode_end: bool) -> None:
        self.obs, self.episode_return = obs, episode_return
        if t % self.log_every == 0:
            now = time.perf_counter()
            sps = (t - self.sps_iteration) / max(now - self.sps_clock, 1e-9)
            self.sps_clock, self.sps_iteration = now, t
            for writer in self.writers:
                writer.add_scalar("charts/epsilon", epsilon, t)
                writer.add_scalar("charts/SPS", sps, t)
        if self.eval_every and t % self.eval_every == 0:
            _, results = self.evaluate(t)
            self.progress["eval_history"].append({"iteration": t, "seeds": results})
            fractions = [r["fraction_of_optimal"] for r in results]
            log.info(
                "iteration %d: fraction of the optimal policy median %.3f (min %.3f, max %.3f), epsilon %.3f",
                t,
                float(np.median(fractions)),
                min(fractions),
                max(fractions),
                epsilon,
            )
        if episode_end:
            self.progress["episode_returns"].append(np.asarray(episode_return).tolist())
            for k, writer in enumerate(self.writers):
                writer.add_scalar("charts/episodic_return", episode_return[k], t)
        if self.checkpoint_every and t % self.checkpoint_every == 0:
            self.save_checkpoint(t)
        self.bar.update(1)
        if requested():
            self.stop(t)

    def stop(self, iteration: int) -> None:
        """On a stop request (SIGINT, SIGTERM: snake_dqn.run.interrupt): the checkpoint of
        `iteration`, the writers closed, and RunInterrupted for the app to report."""
        self.save_checkpoint(iteration)
        self.bar.close()
        for writer in self.writers:
            writer.close()
        raise RunInterrupted(requested(), iteration, self.total, self.run_dir)

    def evaluate(self, iteration: int, log: bool = True):
        """Greedy rollout of every seed; displacement, its fraction of the optimal policy's, and the
        mean |Q - Q*| over the lattice."""
        rollout = greedy_rollout(
            self.agent.online, self.kwargs, self.eval_duration, self.masked, self.backend, None, self.latency
        )
        # |Q - Q*| over the lattice: Q* is the undelayed task's, so not with a latency (nor with the
        # observation of task.latency_choices, which carries pending slots even at latency 0)
        q_error = (
            self.yardstick.q_error(self.agent.online)
            if not self.latency[0] and self.latency.max_latency is None
            else np.full(len(self.seeds), np.nan)
        )
        results = []
        for k in range(len(self.seeds)):
            result = displacement(rollout, k)
            result["progress"] = self.yardstick.progress(rollout, k)
            result["fraction_of_optimal"] = self.yardstick.fraction(result["progress"])
            result["q_error"] = float(q_error[k])
            results.append(result)
        for writer, result in zip(self.writers, results if log else []):
            for key in ("dx", "dy", "dtheta", "fraction_of_optimal", "q_error"):
                writer.add_scalar(f"eval/{key}", result[key], iteration)
        return rollout, results

    def save_checkpoint(self, iteration: int) -> None:
        # Everything logged up to the checkpoint reaches the disk first: a run killed right after
        # it resumes with no gap in its TensorBoard curves.
        for writer in self.writers:
            writer.flush()
        state = {
            "agent": self.agent.state_dict(),
            "env": self.env.get_state(),
            "progress": {**self.progress, "iteration": iteration, "wall_seconds": self.wall_seconds()},
            "obs": self.obs,
            "episode_return": self.episode_return,
            "seeds": self.seeds,
            "config": OmegaConf.to_container(self.cfg, resolve=True, enum_to_str=True),
            "overrides": self.overrides,
        }
        atomic_write(self.run_dir / CHECKPOINT, lambda tmp: torch.save(state, tmp))

    # ----------------------------------------------------------------------------- end

    def finish(self) -> list[dict]:
        cfg, total = self.cfg, self.total
        self.bar.close()
        self.save_checkpoint(total)
        elapsed = self.wall_seconds()
        already_logged = bool(cfg.eval_every) and total % cfg.eval_every == 0
        rollout, results = self.evaluate(total, log=not already_logged)
        long = self.yardstick.long_duration
        agent, backend = self.agent.online, self.backend
        steady = self.yardstick.steady_rate(
            greedy_rollout(agent, self.kwargs, long, self.masked, backend, None, self.latency)
        )
        every, by_latency = self.every_start(), self.by_latency()
        final_epsilon = self.agent.epsilon(total - 1)
        optimal = {
            "progress": self.yardstick.optimal_progress,
            "steady_rate": float(self.yardstick.optimal_steady),
            "t_interval": self.yardstick.reference["t_interval"],
        }
        if every is not None:
            optimal["starts"] = every["starts"].tolist()
            optimal["progress_by_start"] = every["optimal_progress"].tolist()
        all_metrics = []
        for k, (seed, directory, writer) in enumerate(zip(self.seeds, self.dirs, self.writers)):
            results[k]["steady_rate"] = float(steady[k])
            results[k]["steady_fraction"] = float(steady[k] / optimal["steady_rate"])
            if every is not None:  # from every lattice joint state, each against its own optimum
                self._every_start_results(results[k], every, k, writer, total)
            metrics = {
                "robot": cfg.robot.name,
                "task": cfg.task.name,
                "seed": seed,
                "t_interval": cfg.robot.t_interval,
                "iterations": total,
                "wall_seconds": elapsed,
                "iterations_per_second": total / max(elapsed, 1e-9),
                "n_seeds_in_process": len(self.seeds),
                "peak_memory_mb": peak_memory_mb(),
                "final_epsilon": final_epsilon,
                "eval": results[k],
                "optimal": optimal,
                "eval_history": [
                    {"iteration": e["iteration"], **e["seeds"][k]} for e in self.progress["eval_history"]
                ],
                "episode_returns": [r[k] for r in self.progress["episode_returns"]],
            }
            self._drawn_latencies(metrics, by_latency, k, seed)  # with task.latency_choices
            write_json(directory / "metrics.json", metrics)
            write_rollout_csv(directory / "rollout.csv", rollout, k, self.env.action_values)
            if cfg.write_gait_figure:
                title = f"{cfg.robot.name} {cfg.task.name}, seed {seed}: greedy gait after {total} iterations"
                write_gait_figure(directory / "gait.png", rollout, k, title)
                write_learning_curve(
                    directory / "learning_curve.png",
                    metrics["eval_history"],
                    f"{cfg.robot.name} {cfg.task.name}, seed {seed}",
                )
            self._hparams(writer, seed, results[k])
            all_metrics.append(metrics)
        return all_metrics

    @staticmethod
    def _every_start_results(result: dict, every: dict, k: int, writer, iteration: int) -> None:
        """Seed k's every-start figures into its results and TensorBoard: null where the optimum
        makes no progress from a start in the duration (that start has no fraction)."""
        result["fraction_all_starts_min"] = _number_or_none(every["min"][k])
        result["fraction_all_starts_mean"] = _number_or_none(every["mean"][k])
        result["fraction_by_start"] = [_number_or_none(f) for f in every["fractions"][k]]
        if "off_lattice_min" in every:
            result["fraction_off_lattice_min"] = _number_or_none(every["off_lattice_min"][k])
            result["fraction_off_lattice_mean"] = _number_or_none(every["off_lattice_mean"][k])
        for key in ("fraction_all_starts_min", "fraction_all_starts_mean", "fraction_off_lattice_min"):
            if result.get(key) is not None:
                writer.add_scalar(f"eval/{key}", result[key], iteration)

    def _drawn_latencies(self, metrics: dict, by_latency: dict, k: int, seed: int) -> None:
        """task.latency_choices: seed k's fraction at each latency, and each episode's latency."""
        if not self.choices:
            return
        metrics["eval"]["fraction_by_latency"] = {str(n): f[k] for n, f in by_latency.items()}
        episodes = range(int(self.cfg.agent.episodes))
        metrics["episode_latencies"] = [episode_latency(seed, e, self.choices) for e in episodes]

    def by_latency(self) -> dict[int, list[float]]:
        """task.latency_choices: every seed's greedy policy from the start shape at each latency of
        the choices, its fraction of the (delay-free) optimum; {} with a fixed latency."""
        out = {}
        for k in self.choices:
            latency = self.latency._replace(actions=k)
            rollout = greedy_rollout(
                self.agent.online, self.kwargs, self.eval_duration, self.masked, self.backend, None, latency
            )
            stick = self.yardstick
            out[k] = [stick.fraction(stick.progress(rollout, j)) for j in range(len(self.seeds))]
        return out

    def every_start(self, off_lattice: bool = True) -> dict | None:
        """The final evaluation from every joint state of the lattice (Yardstick.every_start), on the
        kinematic robot without latency (None otherwise); with `off_lattice`, also from the
        eval_off_lattice_starts random starts."""
        if self.backend.get("backend", "kinematic") != "kinematic" or self.latency[0]:
            return None

        def rollout_from(start):
            agent, kwargs, duration = self.agent.online, self.kwargs, self.eval_duration
            return greedy_rollout(
                agent, kwargs, duration, self.masked, self.backend, None, self.latency, start
            )

        every = self.yardstick.every_start(rollout_from)
        n = int(self.cfg.get("eval_off_lattice_starts", 0) or 0) if off_lattice else 0
        if n:  # the same measure from random starts off the lattice
            off = self.yardstick.every_start(rollout_from, self.yardstick.off_lattice_starts(n))
            every.update({f"off_lattice_{key}": value for key, value in off.items()})
        return every

    def _hparams(self, writer, seed: int, result: dict) -> None:
        cfg = self.cfg
        agent = OmegaConf.to_object(cfg.agent)
        hparams = {
            f"agent/{key}": str(value) if isinstance(value, str) else value  # an option: its plain string
            for key, value in dataclasses.asdict(agent).items()
            if isinstance(value, (bool, int, float, str))
        }
        hparams.update(
            {
                "robot": cfg.robot.name,
                "task": cfg.task.name,
                "t_interval": cfg.robot.t_interval,
                "seed": seed,
                "agent/hidden": str(list(agent.hidden)),
                "agent/symmetry": str(list(agent.symmetry)),
                "agent/network": str(agent.network.get("_target_")) if agent.network else "paper",
            }
        )
        metrics = {f"hparam/eval_{key}": result[key] for key in ("dx", "dy", "dtheta", "fraction_of_optimal")}
        writer.add_hparams(hparams, metrics, run_name=".")
        writer.close()
