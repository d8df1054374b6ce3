"""Deep Q-learning for snake robots: Algorithm 1 of the paper (snake_dqn.run.train) as a Hydra app.

    python -m snake_dqn.train robot=swimmer task=forward seed=0
    python -m snake_dqn.train robot=wheeled task=rotate_left seeds=[0,1,2]   # three seeds in lockstep
    python -m snake_dqn.train hydra.run.dir=outputs/my-run resume=true      # continue from checkpoint.pt

The command line is checked before Hydra runs (snake_dqn.run.preflight); a job that fails in
training keeps its folder with error.txt, and the command exits non-zero.
"""

from __future__ import annotations

import json
import logging
import os
import shlex
import shutil
import signal
import sys
import time
from pathlib import Path

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from ..common.files import CHECKPOINT, atomic_write
from ..run.config import CHECKED_ENV, CONFIG_DIR, ConfigError, free_form_as_adds, register_configs
from ..run.folder_lock import FolderInUse
from ..run.interrupt import RunInterrupted, requested, stop_on_signals
from ..run.preflight import CommandLineError, check, starts_over
from ..run.resume import config_to_resume, finished

register_configs()


log = logging.getLogger("snake_dqn.train")

#: When this process started using the package: a run directory made after it is this run's own.
_STARTED = time.time()


def _after_config_error(run_dir: Path, error: ConfigError, multirun: bool, resume: bool) -> Path | None:
    """A job of a sweep keeps its directory with error.txt, so the sweep's report can say which job
    failed and why; the file is returned. A single run removes the directory Hydra made for it, but
    only when this run made it (new since the process started, nothing in it but Hydra's own files)
    and it is not a resume: a directory the run did not create is never deleted. A folder another
    training holds (FolderInUse) is left as it is."""
    if isinstance(error, FolderInUse):  # the folder is another training's: nothing in it is ours
        return None
    if multirun:
        return atomic_write(run_dir / "error.txt", lambda tmp: tmp.write_text(f"{error}\n"))
    if resume or not run_dir.exists() or run_dir.stat().st_mtime < _STARTED - 1.0:
        return None
    if all(p.name == ".hydra" or p.suffix == ".log" for p in run_dir.iterdir()):
        shutil.rmtree(run_dir)


def _resume_config(run_dir: Path, overrides: list[str]) -> DictConfig:
    """On resume the configuration is the checkpoint's, with only the command line's own overrides on
    top (train() then refuses any that change what was trained); Hydra's files in .hydra/ are put
    back to the run's (Hydra rewrote them for this command)."""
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


def _hydra_value(path: Path) -> str:
    """A path as a Hydra override's value: quoted when Hydra's grammar would read it otherwise."""
    text = str(path)
    return f"'{text}'" if any(c in text for c in " ,=[]{}()'\"\\") and "'" not in text else text


def python_command() -> str:
    """This interpreter as a command to copy into a shell: `python` when that is the one the shell
    finds (an activated venv), else its path (relative to the working folder when inside it), so
    that the command a stopped run names does not fall to another Python without the package."""
    on_path = shutil.which("python")
    if on_path and os.path.abspath(on_path) == os.path.abspath(sys.executable):
        return "python"
    path = os.path.abspath(sys.executable)
    inside = os.path.commonpath([path, os.getcwd()]) == os.getcwd()
    return shlex.quote(os.path.relpath(path) if inside else path)


def _after_interrupt(stop: RunInterrupted, multirun: bool) -> None:
    """A run stopped by a signal: one line saying where it stopped, and (a single run) the command
    that continues it; a sweep's main() lists its jobs once they have all stopped."""
    where = f"stopped by {signal.Signals(stop.signum).name} after iteration {stop.iteration} of {stop.total}"
    if multirun:
        log.warning(
            "job %d %s; checkpoint in %s", HydraConfig.get().job.num, where, stop.run_dir / CHECKPOINT
        )
        return
    print(
        f"{where[0].upper()}{where[1:]}, checkpoint in {stop.run_dir / CHECKPOINT}; continue it with: "
        f"{python_command()} -m snake_dqn.train "
        f"{shlex.quote('hydra.run.dir=' + _hydra_value(stop.run_dir))} resume=true",
        file=sys.stderr,
    )
    sys.exit(stop.exit_status)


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
        log.info("job %d started: %s", hydra_cfg.job.num, " ".join(hydra_cfg.overrides.task))
    from ..run.train import train  # torch and the kernels load once a job runs, not for an error line

    try:
        # a sweep's jobs in one process: once asked to stop, each later job stops at its start
        with stop_on_signals(sweep_job=multirun):
            cfg = _job_config(cfg, run_dir, hydra_cfg, multirun)
            if cfg is None:  # finished already: nothing to do
                return
            metrics = train(cfg, run_dir)  # validates before it writes anything
            if multirun:  # a failure an earlier attempt of this job recorded is not this run's
                (run_dir / "error.txt").unlink(missing_ok=True)
    except RunInterrupted as stop:
        _after_interrupt(stop, multirun)
        return
    except ConfigError as error:
        recorded = _after_config_error(run_dir, error, multirun, bool(cfg.get("resume")))
        if os.environ.get("HYDRA_FULL_ERROR") == "1":
            raise
        if multirun:  # one line on the console; the sweep goes on, and main() exits non-zero
            log.error("job failed: %s%s", error, f" ({recorded})" if recorded else "")
            return
        print(f"error: {error}", file=sys.stderr)
        sys.exit(1)
    summary = [
        {key: m[key] for key in ("robot", "task", "seed", "wall_seconds")} | m["eval"] for m in metrics
    ]
    fractions = np.array([m["eval"]["fraction_of_optimal"] for m in metrics])
    seeds = _seeds_text([m["seed"] for m in metrics])
    line = (
        f"{cfg.robot.name} {cfg.task.name}: {seeds}, fraction of the optimal policy "
        f"median {np.median(fractions):.3f}, {int((fractions >= 0.9).sum())}/{len(fractions)} seeds >= 0.9, "
        f"{metrics[0]['wall_seconds']:.0f} s; outputs in {run_dir}"
    )
    log.info(line)  # in a sweep: the one progress line per finished job on the console
    if not multirun:
        log.info("%s", written_line(run_dir))
        log.info("each seed's final evaluation, as in its metrics.json (the fields: docs/training.md):")
        print(json.dumps(summary if len(summary) > 1 else summary[0]))


def _job_config(cfg: DictConfig, run_dir: Path, hydra_cfg, multirun: bool) -> DictConfig | None:
    """The config the job trains with: the command's, or on resume the run's own (`_resume_config`);
    None when a resumed run finished already at its budget (said in one line)."""
    if cfg.resume and multirun and _nothing_left(cfg, run_dir):  # a sweep continued: done already
        log.info("job %d finished already: %s", hydra_cfg.job.num, run_dir)
        return None
    if starts_over(cfg.resume, run_dir, multirun):  # no checkpoint to continue: from the start
        log.info("job %d has no checkpoint to continue: it starts from the beginning", hydra_cfg.job.num)
        cfg.resume = False
    elif cfg.resume:
        cfg = _resume_config(run_dir, list(hydra_cfg.overrides.task))
        if not multirun and _nothing_left(cfg, run_dir):
            log.info(
                "%s finished already (all %d iterations; its results in metrics.json): nothing to "
                "continue; to train it further, resume=true with a larger agent.episodes (to look at it: "
                "python -m snake_dqn.evaluate run_dir=...)",
                run_dir,
                cfg.agent.episodes * cfg.agent.iterations_per_episode,
            )
            return None
    return cfg


def _seeds_text(seeds: list[int]) -> str:
    """'seed 0', 'seeds 100-107' (consecutive) or 'seeds [0, 5]'."""
    if len(seeds) == 1:
        return f"seed {seeds[0]}"
    if seeds == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"seeds {seeds[0]}-{seeds[-1]}"
    return f"seeds {seeds}"


def written_line(run_dir: Path) -> str:
    """'wrote checkpoint.pt, gait.png, ...' for a run's folder; a multi-seed run's seed folders as
    one entry ('seed_100/ ... seed_107/ (8 seeds)')."""
    names = sorted(p.name + ("/" if p.is_dir() else "") for p in Path(run_dir).iterdir())
    names = [n for n in names if not n.startswith(".")]
    seeds = [n for n in names if n.startswith("seed_") and n.endswith("/")]
    rest = [n for n in names if n not in seeds]
    if len(seeds) > 2:
        rest.insert(0, f"{seeds[0]} ... {seeds[-1]} ({len(seeds)} seeds, each its own outputs)")
    else:
        rest = seeds + rest
    return "wrote " + ", ".join(rest)


def _nothing_left(cfg: DictConfig, run_dir: Path) -> bool:
    """A resumed run or sweep job that finished (its final evaluation written) at the budget `cfg`
    gives it: nothing to continue (a larger agent.episodes trains it further)."""
    if not finished(run_dir):
        return False
    written = sorted(run_dir.glob("seed_*/metrics.json")) or [run_dir / "metrics.json"]
    done = min(json.loads(path.read_text()).get("iterations", 0) for path in written)  # no checkpoint load
    return done >= cfg.agent.episodes * cfg.agent.iterations_per_episode


def _report_stopped_sweep(job_dirs: list[Path], signum: int, pinned: list[str]) -> None:
    """A sweep stopped by a signal: which jobs can be continued, and the command that does it (the
    check's own worker count left out: the continued sweep gets its own)."""
    stopped = [d for d in job_dirs if (d / CHECKPOINT).is_file() and not finished(d)]
    done = sum(finished(d) for d in job_dirs)
    workers = [p for p in pinned if p.startswith("hydra.launcher.n_jobs=")]
    args = [a for a in sys.argv[1:] if not a.startswith("resume=") and a not in workers]
    top = Path(os.path.commonpath(job_dirs)) if len(job_dirs) > 1 else job_dirs[0].parent
    names = ", ".join(str(d.relative_to(top)) for d in stopped[:4]) + (", ..." if len(stopped) > 4 else "")
    print(
        f"Stopped by {signal.Signals(signum).name}: {len(stopped)} of {len(job_dirs)} jobs can be "
        f"continued ({names or 'none'}), {done} finished; continue the sweep with: {python_command()} "
        f"-m snake_dqn.train {shlex.join(args)} resume=true",
        file=sys.stderr,
    )
    sys.exit(128 + int(signum))


def main() -> None:
    """`python -m snake_dqn.train ARGS` (and `snake-dqn-train`): the command line is checked first
    (snake_dqn.run.preflight: every job composed and validated, its folder its own), so a bad input gets
    one line and leaves nothing behind; then Hydra runs it."""
    sys.argv[1:] = free_form_as_adds(sys.argv[1:])
    try:
        job_dirs, pins, validated = check(sys.argv[1:])
    except CommandLineError as error:
        if os.environ.get("HYDRA_FULL_ERROR") == "1":
            raise
        print(f"error: {error}", file=sys.stderr)
        sys.exit(1)
    sys.argv += pins  # a folder named by the clock is the one the check looked at
    listed = ",".join(validated)  # each job is validated once: train() skips these (a list too long
    os.environ[CHECKED_ENV] = listed if len(listed) < 32_000 else ""  # for an environment: validate again)
    try:
        # sweep_job: the handler stays for the rest of the process, so that a signal while the
        # launcher shuts its workers down is a request too, not a traceback
        with stop_on_signals(forward=True, sweep_job=True):
            hydra_app()
    except KeyboardInterrupt:  # a second signal: stop at once
        print("stopped at once by a second signal: runs keep their last checkpoint", file=sys.stderr)
        sys.exit(130)
    if job_dirs and requested():
        _report_stopped_sweep(job_dirs, requested(), pins)
    _exit_for_unfinished_jobs(job_dirs)


def _exit_for_unfinished_jobs(job_dirs: list[Path]) -> None:
    """Exit 1 with one line if a job of the sweep did not finish: one that failed (its error.txt),
    one stopped alone with its checkpoint (a cluster's SIGTERM to that job), one whose folder another
    training held. A folder never made (a sweeper this check does not know) is no job of its own."""
    unfinished = [d for d in job_dirs if d.is_dir() and not finished(d)]
    if not unfinished:
        return
    errors = [d for d in unfinished if (d / "error.txt").is_file()]
    stopped = [d for d in unfinished if d not in errors and (d / CHECKPOINT).is_file()]
    other = [d for d in unfinished if d not in errors and d not in stopped]
    parts = [f"see {errors[0] / 'error.txt'}"] if errors else []
    if stopped:
        parts.append(
            f"{len(stopped)} stopped with a checkpoint (the same command with resume=true continues it)"
        )
    if other:
        parts.append(f"{other[0]} did not finish (the sweep's log says why)")
    print(f"error: {len(unfinished)} of {len(job_dirs)} jobs failed, {'; '.join(parts)}", file=sys.stderr)
    sys.exit(1)


if __name__ == "__main__":
    main()
