"""The training command line, checked before Hydra creates anything.

`python -m snake_dqn.train ARGS` runs `check(ARGS)` first. It composes every job the command would
run (each value of a `-m` sweep, the experiment's own sweep included) through Hydra's compose API
and validates each one, so that a bad key, group choice or value is refused with one line naming
the key and the value, and no folder is made. It also refuses a command whose jobs would write into
one folder, or into a folder that already holds a run, unless the run is resumed there.

Only what Hydra's own command line would run is checked: with flags other than -m (--help, --cfg,
--config-name, ...) the command goes to Hydra unchecked.
"""

from __future__ import annotations

import copy
import difflib
from pathlib import Path
from typing import NamedTuple

from omegaconf import DictConfig, OmegaConf, open_dict

from ..common.files import CHECKPOINT
from .config import (
    CONFIG_DIR,
    FREE_FORM,
    ConfigError,
    checked_fingerprint,
    field_docs,
    register_configs,
    validate,
)
from .folder_lock import in_use, in_use_message

#: What a run directory of another run holds: a folder with any of these is never written into.
RUN_FILES = (CHECKPOINT, "metrics.json", "error.txt", "train.log", ".hydra")


class CommandLineError(ConfigError):
    """A command line that cannot run; the message is the one line shown."""


class Checked(NamedTuple):
    """What `check` found: the folders of a sweep's jobs (empty for a single run), the overrides
    that pin a folder named by the clock (`${now:...}`) to the one checked, and the fingerprints of
    the jobs it validated (config.checked_fingerprint: train() does not validate them again)."""

    job_dirs: list[Path]
    pins: list[str]
    validated: list[str]


def check(argv: list[str]) -> Checked:
    """Raise CommandLineError (one line) if the training command `argv` cannot run as asked; else
    return what it checked (`Checked`)."""
    if any(a.startswith("-") and a not in ("-m", "--multirun") for a in argv):
        return Checked([], [], [])  # --help, --cfg, --config-name, ...: Hydra's own business
    from hydra import initialize_config_dir

    overrides = [a for a in argv if not a.startswith("-")]
    parsed = _parse(overrides)
    for override in parsed:
        _check_group(override)
    register_configs()
    with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3"):
        base = _compose([o.input_line for o in parsed if not o.is_sweep_override()], "")
        multirun = "-m" in argv or "--multirun" in argv or str(base.hydra.mode) == "RunMode.MULTIRUN"
        sweeps = [o for o in parsed if o.is_sweep_override()]
        if sweeps and not multirun:
            raise CommandLineError(
                f"{sweeps[0].input_line} is a sweep: add -m to run one job per value (or give one value)"
            )
        jobs = _jobs(base, parsed) if multirun else [overrides]
        where = [
            f" (sweep job {n + 1} of {len(jobs)}: {' '.join(job)})" if len(jobs) > 1 else ""
            for n, job in enumerate(jobs)
        ]
        if multirun:
            configs = [_compose(job, w) for job, w in zip(jobs, where)]
        else:  # the single job is the base
            configs = [copy.deepcopy(base)]
        dirs = [_run_dir(cfg, number, multirun) for number, cfg in enumerate(configs)]
        top = Path(str(configs[0].hydra.sweep.dir if multirun else configs[0].hydra.run.dir))
        _check_folders(dirs, jobs, base, overrides)
        if multirun and base.resume and not (top / "multirun.yaml").is_file():
            raise CommandLineError(
                f"resume=true but {top} holds no earlier sweep (no multirun.yaml): check "
                "hydra.sweep.dir, or leave resume=true out to start the sweep"
            )
        validated = [
            _check_job(cfg, job, run_dir, w, starts_over(cfg.resume, run_dir, multirun))
            for cfg, job, run_dir, w in zip(configs, jobs, dirs, where)
        ]
    pins = _pins(base, multirun, top) + (_worker_pin(base, len(jobs)) if multirun else [])
    return Checked(dirs if multirun else [], pins, validated)


def _check_folders(dirs: list[Path], jobs: list[list[str]], base: DictConfig, overrides) -> None:
    """No two jobs of a sweep share a folder."""
    folders: dict[Path, list[int]] = {}
    for number, run_dir in enumerate(dirs):
        folders.setdefault(run_dir, []).append(number)
    for run_dir, numbers in folders.items():
        if len(numbers) > 1:
            raise CommandLineError(_collision(run_dir, [jobs[n] for n in numbers], base, overrides))


def _pins(base: DictConfig, multirun: bool, top: Path) -> list[str]:
    """`hydra.sweep.dir=...` (or run.dir) as checked, when the configured one reads the clock."""
    key = "sweep" if multirun else "run"
    raw = OmegaConf.to_container(base.hydra, resolve=False)[key]["dir"]
    if "now:" not in str(raw) or "'" in str(top):
        return []
    return [f"hydra.{key}.dir='{top}'"]


def _worker_pin(base: DictConfig, n_jobs: int) -> list[str]:
    """`hydra.launcher.n_jobs=N` for joblib's launcher when the sweep has fewer jobs than it would
    start workers: the same jobs run at once, and no worker waits idle, where a Ctrl-C (sent to the
    whole process group) would break joblib's pool with a traceback instead of the sweep stopping."""
    launcher = base.hydra.launcher
    if not str(launcher.get("_target_", "")).endswith("JoblibLauncher"):
        return []
    from joblib import cpu_count  # the cores joblib itself counts (affinity and cgroup limits)

    asked = int(launcher.get("n_jobs") or 1)
    workers = asked if asked > 0 else max(1, cpu_count() + 1 + asked)  # -1: every core, -2: one less
    return [f"hydra.launcher.n_jobs={n_jobs}"] if n_jobs < workers else []


def _parse(overrides: list[str]):
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import OverrideParseException

    parsed = []
    for override in overrides:
        try:
            parsed += OverridesParser.create().parse_overrides([override])
        except OverrideParseException as error:
            first = str(error).strip().splitlines()[0]
            raise CommandLineError(f"{override!r} is not a Hydra override ({first})") from error
    return parsed


def groups() -> dict[str, list[str]]:
    """Each config group of conf/ and its choices (the file names without .yaml)."""
    root = Path(CONFIG_DIR)
    return {
        str(folder.relative_to(root)): sorted(p.stem for p in folder.glob("*.yaml"))
        for folder in sorted(root.rglob("*"))
        if folder.is_dir() and any(folder.glob("*.yaml"))
    }


def _check_group(override) -> None:
    """A group choice must be a file of its group. Keys are the schema's to check (`validate`, once)."""
    key = override.key_or_group
    if override.is_delete() or override.package is not None or key.startswith("hydra"):
        return  # launchers and sweepers of installed plugins: Hydra knows them
    known_groups = groups()
    if key not in known_groups and "/" not in key:
        return
    values = (
        list(override.sweep_string_iterator())
        if override.is_sweep_override()
        else [override.get_value_element_as_str()]
    )
    if key not in known_groups:
        raise CommandLineError(f"{key}={values[0]} names no config group (groups: {_group_list()})")
    choices = known_groups[key]
    for value in values:
        if value not in choices:
            raise CommandLineError(
                f"{key}={value} is invalid: one of {choices} (conf/{key}/){_close(value, choices)}"
            )


def set_or_add(overrides: list[str]) -> list[str]:
    """A plain `key=value` whose key the schema does not have as `++key=value` (set or add), so that
    the job composes and `validate` refuses the key with the one check of unknown keys, naming the
    closest key, instead of Hydra refusing it in its own words. Every other override is as given
    (a job's folder is named by its overrides)."""
    keys = set(field_docs())
    out = []
    for override in overrides:
        key = override.split("=", 1)[0]
        plain = "=" in override and not override.startswith(("+", "~", "-"))
        parents = [".".join(key.split(".")[:n]) for n in range(1, key.count(".") + 1)]
        known = (
            key in keys
            or key.startswith(tuple(f"{p}." for p in FREE_FORM))
            or any(p in keys for p in parents)
        )
        other = key.startswith("hydra") or "/" in key or "@" in key or key in groups()  # Hydra's part
        out.append(f"++{override}" if plain and not known and not other else override)
    return out


def _close(word: str, choices) -> str:
    match = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f"; did you mean {match[0]}?" if match else ""


def _group_list() -> str:
    return ", ".join(g for g in groups() if not g.startswith("hydra"))


def _compose(overrides: list[str], where: str) -> DictConfig:
    from hydra import compose
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    composed = set_or_add(list(overrides))
    try:
        return compose(config_name="train", overrides=composed, return_hydra_config=True)
    except (HydraException, OmegaConfBaseException) as error:
        line = _one_line(error)
        for given, used in zip(overrides, composed):  # the message names what the user typed
            line = line.replace(used, given) if used != given else line
        raise CommandLineError(line + where) from error


def _one_line(error: Exception) -> str:
    """Hydra's and OmegaConf's several-line messages as one line naming the key and the value."""
    text = "\n".join(str(e) for e in (error, error.__cause__) if e is not None)
    lines = [line.strip() for line in text.strip().splitlines() if line.strip()]
    lines = [line for line in lines if not line.startswith(("reference_type", "object_type"))]
    full_key = next((line.split(":", 1)[1].strip() for line in lines if line.startswith("full_key:")), None)
    lines = [line for line in lines if not line.startswith("full_key:")] or [type(error).__name__]
    if lines[0].startswith("Could not override") and len(lines) > 1 and lines[1].startswith("To append"):
        return f"{lines[0].rstrip('.')}: it is not in the config ({lines[1][0].lower()}{lines[1][1:]})"
    if lines[0].startswith("Error merging override") and len(lines) > 1:
        return f"{lines[0].removeprefix('Error merging override').strip()} is invalid: {lines[1]}"
    return f"{full_key}: {lines[0]}" if full_key and full_key not in lines[0] else lines[0]


def _jobs(base: DictConfig, parsed) -> list[list[str]]:
    """Every job of the sweep, as Hydra's basic sweeper makes them: the experiment's
    hydra.sweeper.params first, then the command line's overrides (a later key replaces an earlier)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    target = str(OmegaConf.select(base, "hydra.sweeper._target_", default=""))
    if not target.endswith("BasicSweeper"):
        return [[o.input_line for o in parsed]]  # another sweeper: its jobs are its own to make
    params = OmegaConf.select(base, "hydra.sweeper.params", default=None) or {}
    from_config = OverridesParser.create().parse_overrides([f"{k}={v}" for k, v in params.items()])
    return sweep_jobs(from_config + list(parsed))


def sweep_jobs(overrides) -> list[list[str]]:
    """The cartesian product of parsed Hydra overrides, in the basic sweeper's order: one value list
    per key (a sweep's values, or the one value), a later override of a key replacing the earlier.
    Written here on Hydra's public Override API rather than imported from its private sweeper."""
    import itertools

    values: dict[str, list[str]] = {}
    for override in overrides:
        key = override.get_key_element()
        if not override.is_sweep_override():
            values[key] = [f"{key}={override.get_value_element_as_str()}"]
        elif override.is_discrete_sweep():
            values[key] = [f"{key}={value}" for value in override.sweep_string_iterator()]
        else:
            raise CommandLineError(
                f"{override.input_line} is a continuous sweep, which the basic sweeper does not run: "
                "give its values as a list (a,b,c), range() or choice()"
            )
    return [list(job) for job in itertools.product(*values.values())]


def _run_dir(cfg: DictConfig, number: int, multirun: bool) -> Path:
    with open_dict(cfg):
        cfg.hydra.job.num = number
    if multirun:
        return Path(str(cfg.hydra.sweep.dir)) / str(cfg.hydra.sweep.subdir)
    return Path(str(cfg.hydra.run.dir))


def _collision(run_dir: Path, jobs: list[list[str]], base: DictConfig, overrides: list[str]) -> str:
    """One line for a sweep whose jobs share a folder: which jobs, why, and the one to run instead."""
    shared = set.intersection(*(set(job) for job in jobs))
    differ = [" ".join(o for o in job if o not in shared) for job in jobs]
    named = [d for d in differ if d.split("=")[-1] in run_dir.name] or differ
    fixed = [o for o in overrides if o in shared and not o.lstrip("+").startswith("experiment=")]
    experiment = [o for o in overrides if o.lstrip("+").startswith("experiment=")]
    subdir = OmegaConf.to_container(base.hydra.sweep, resolve=False)["subdir"]
    return (
        f"{len(jobs)} jobs of this sweep ({', '.join(differ[:2])}{', ...' if len(jobs) > 2 else ''}) would "
        f"all write into {run_dir}: hydra.sweep.subdir={subdir} does not tell them apart"
        + (f" once the command line fixes {' '.join(fixed)}" if fixed else "")
        + f"; run one of them ({' '.join(experiment + [named[0]] + fixed)}) or set hydra.sweep.subdir"
    )


def _check_pair(cfg: DictConfig, job: list[str]) -> None:
    """A conf/pair/ file fixes its robot and task: an override that changes either contradicts it."""
    pair = OmegaConf.select(cfg, "hydra.runtime.choices.pair", default=None)
    if not pair:
        return
    robot, task = str(pair).split("-", 1)
    if (cfg.robot.name, cfg.task.name) != (robot, task):
        wrong = [o for o in job if o.split("=")[0] in ("robot", "task", "robot.name", "task.name")]
        raise CommandLineError(
            f"{' '.join(wrong) or 'robot/task'} contradicts +pair={pair} (the {robot} robot's {task} "
            f"task): for {cfg.robot.name} {cfg.task.name} choose +pair={cfg.robot.name}-{cfg.task.name}"
        )


def starts_over(resume: bool, run_dir: Path, multirun: bool) -> bool:
    """A job of a sweep continued with resume=true that never wrote a checkpoint (it had not
    started, or failed before its first) starts from the beginning in its folder: what was left of
    it there is its own (a train.log, an error.txt), written over."""
    return bool(resume) and multirun and not (Path(run_dir) / CHECKPOINT).is_file()


def _check_job(cfg: DictConfig, job: list[str], run_dir: Path, where: str, again: bool = False) -> str:
    """The job's configuration validates (on resume: the checkpoint's, with the job's overrides),
    and its folder is its own (`again`: a sweep's job that starts over in its folder,
    `starts_over`). Returns the fingerprint of what was validated."""
    _check_pair(cfg, job)
    if in_use(run_dir):  # before Hydra rewrites its .hydra/ files in the folder of a running training
        raise CommandLineError(f"{in_use_message(run_dir)}{where}")
    with open_dict(cfg):
        del cfg["hydra"]
    if again:
        cfg.resume = False
    try:
        if cfg.resume:
            from .resume import check_resume, config_to_resume

            resumed, saved = config_to_resume(run_dir, job)
            validate(resumed)
            check_resume(resumed, saved.path, saved.done, saved.config)
            return checked_fingerprint(resumed, run_dir)
        validate(cfg)
    except ConfigError as error:
        raise CommandLineError(f"{error}{where}") from error
    if again:
        return checked_fingerprint(cfg, run_dir)
    taken = [name for name in RUN_FILES if (run_dir / name).exists()] + [
        str(p.relative_to(run_dir)) for p in sorted(run_dir.glob("seed_*/metrics.json"))[:1]
    ]
    if not taken:
        return checked_fingerprint(cfg, run_dir)
    elsewhere = f"write elsewhere (hydra.run.dir=... or hydra.sweep.dir=...) or remove it first{where}"
    from .resume import finished

    if (run_dir / CHECKPOINT).is_file() and finished(run_dir):
        raise CommandLineError(
            f"{run_dir} already holds a finished run ({taken[0]}): train it further with resume=true "
            f"and a larger agent.episodes, or {elsewhere}"
        )
    if (run_dir / CHECKPOINT).is_file():
        raise CommandLineError(
            f"{run_dir} already holds a run ({taken[0]}): continue it with resume=true, {elsewhere}"
        )
    raise CommandLineError(
        f"{run_dir} already holds a run that stopped before its first checkpoint ({taken[0]}), so it "
        f"cannot be continued: {elsewhere}"
    )
