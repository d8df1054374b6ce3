"""Resuming a run must never mix runs: the configuration comes from the checkpoint, and an override
that would change what was trained is refused, naming the keys.

What may change on resume: progress, logging, evaluation and checkpoint cadence, threads, figures,
and the budget growing (agent.episodes, never below the iterations already done)."""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

from omegaconf import DictConfig, OmegaConf

from .config import ConfigError, run_seeds

#: Keys that only change how a run is watched, never what it learns.
FREE_KEYS = {
    "resume",
    "progress",
    "log_every",
    "eval_every",
    "checkpoint_every",
    "torch_threads",
    "write_gait_figure",
    "tag",
    "agent.episodes",
}


def _flat(node, prefix=""):
    out = {}
    for key, value in node.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flat(value, f"{name}."))
        else:
            out[name] = value
    return out


def finished(job_dir: Path) -> bool:
    """Every seed of the run wrote its metrics.json (the final evaluation is done)."""
    job_dir = Path(job_dir)
    seeds = sorted(job_dir.glob("seed_*/"))
    if seeds:
        return all((d / "metrics.json").is_file() for d in seeds)
    return (job_dir / "metrics.json").is_file()


def _with_defaults(saved: dict) -> dict:
    """A saved configuration with the schema's defaults for keys added since it was saved (a run from
    before agent.engine trained on the fast engine, its default)."""
    from .config import TrainConfig

    merged = OmegaConf.merge(OmegaConf.structured(TrainConfig), saved)
    return OmegaConf.to_container(merged, resolve=True, enum_to_str=True)


class SavedRun(NamedTuple):
    """What a resume reads of a checkpoint, read once: its path, configuration, the iterations
    done and the command line that started the run."""

    path: Path
    config: dict
    done: int
    overrides: list[str] | None


def read_saved_run(checkpoint_path: Path) -> SavedRun:
    import torch  # here, not with the command line (a broken torch is not a damaged checkpoint)

    try:
        state = torch.load(checkpoint_path, weights_only=False)
        return SavedRun(
            Path(checkpoint_path),
            state["config"],
            int(state["progress"]["iteration"]),
            state.get("overrides"),
        )
    except Exception as error:
        raise ConfigError(f"{checkpoint_path} is not a checkpoint of this package, or is damaged") from error


def load_saved_config(checkpoint_path: Path) -> dict:
    return read_saved_run(checkpoint_path).config


def conflicts(cfg: DictConfig, saved: dict) -> list[str]:
    """Keys where `cfg` would train something other than the saved run did."""
    now = _flat(OmegaConf.to_container(cfg, resolve=True, enum_to_str=True))
    before = _flat(_with_defaults(saved))
    keys = sorted((set(now) | set(before)) - FREE_KEYS - {"seed", "seeds", "n_seeds"})
    changed = [k for k in keys if now.get(k) != before.get(k)]
    if run_seeds(cfg) != run_seeds(OmegaConf.create(saved)):
        changed.append("seeds")
    return changed


def check_resume(cfg: DictConfig, checkpoint_path: Path, done: int, saved: dict | None = None) -> None:
    """Refuse (ConfigError) a resume that changes what was trained or shrinks the budget (`saved`:
    the checkpoint's configuration, when the caller has read it already)."""
    saved = load_saved_config(checkpoint_path) if saved is None else saved
    changed = conflicts(cfg, saved)
    if changed:
        before = _flat(_with_defaults(saved))
        now = _flat(OmegaConf.to_container(cfg, resolve=True, enum_to_str=True))
        first = changed[0]
        raise ConfigError(
            f"{first}={now.get(first)!r} is invalid on resume: the run in {checkpoint_path.parent} was "
            f"trained with {first}={before.get(first)!r}; resume may not change {changed} (only "
            f"{sorted(FREE_KEYS)})"
        )
    total = cfg.agent.episodes * cfg.agent.iterations_per_episode
    if total < done:
        raise ConfigError(
            f"agent.episodes={cfg.agent.episodes} is invalid on resume: {total} iterations is below the "
            f"{done} already done"
        )


def config_to_resume(run_dir: Path, overrides: list[str]) -> tuple[DictConfig, SavedRun]:
    """The configuration a resume in `run_dir` trains: the checkpoint's, with only the command
    line's own overrides on top (check_resume then refuses any that change what was trained).
    Returns it with what was read of the checkpoint (one load)."""
    path = Path(run_dir) / "checkpoint.pt"
    if not path.is_file():
        raise ConfigError(f"resume=true but there is no {path}")
    saved = read_saved_run(path)
    own = [o for o in overrides if not o.startswith(("resume=", "hydra."))]
    cfg = resumed_config(saved.config, own, saved.overrides)
    cfg.resume = True
    return cfg, saved


def resumed_config(saved: dict, overrides: list[str], started_with: list[str] | None = None) -> DictConfig:
    """The saved run's configuration with the command line's overrides applied on top (Hydra's
    `key=value` strings). A `+group=choice` (an experiment, a pair, a variant) is taken when the run
    was started with it, as a sweep's continue command repeats it, and refused otherwise; `+key=value`
    and `++key=value` of a key are `key=value`; `~key` is refused."""
    from .config import TrainConfig

    cfg = OmegaConf.merge(OmegaConf.structured(TrainConfig), saved)  # typed, as Hydra composes it
    started = {o.lstrip("+") for o in started_with or []}
    for override in overrides:
        if override.startswith("~") or "=" not in override:
            raise ConfigError(f"{override!r} is invalid on resume: only key=value overrides of the saved run")
        key, value = override.lstrip("+").split("=", 1)
        if key in _groups():  # a group's choice composes the config: it must be the run's own
            if override.lstrip("+") not in started:
                raise ConfigError(
                    f"{override!r} is invalid on resume: the run in this folder was not started with it"
                    f" (it was started with {sorted(started) or 'no group choices'})"
                )
            continue
        if key in ("robot", "task"):  # a config group: the choice must be the saved run's
            if value != saved[key]["name"]:
                raise ConfigError(
                    f"{key}.name={value!r} is invalid on resume: the run was trained with "
                    f"{key}.name={saved[key]['name']!r}"
                )
            continue
        if key == "agent" or "/" in key:  # agent=dqn, hydra/launcher=...: nothing the run learns from
            continue
        OmegaConf.update(
            cfg, key, OmegaConf.create({"v": OmegaConf.from_dotlist([f"v={value}"]).v}).v, force_add=True
        )
    return cfg


def _groups() -> set[str]:
    """conf/'s groups chosen with +group=choice (not robot/task, which name the run's own)."""
    from .config import CONFIG_DIR

    root = Path(CONFIG_DIR)
    return {
        d.name for d in root.iterdir() if d.is_dir() and d.name not in ("robot", "task", "agent", "hydra")
    }
