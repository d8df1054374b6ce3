"""The preflight's own expansion of a sweep, on Hydra's public override parser."""

import pytest
from hydra.core.override_parser.overrides_parser import OverridesParser

from snake_dqn.run.preflight import CommandLineError, sweep_jobs


def jobs(*overrides):
    return sweep_jobs(OverridesParser.create().parse_overrides(list(overrides)))


def test_a_sweep_is_the_product_of_its_keys_in_order():
    assert jobs("robot=wheeled,swimmer", "task=forward", "seed=range(0,2)") == [
        ["robot=wheeled", "task=forward", "seed=0"],
        ["robot=wheeled", "task=forward", "seed=1"],
        ["robot=swimmer", "task=forward", "seed=0"],
        ["robot=swimmer", "task=forward", "seed=1"],
    ]


def test_a_later_override_of_a_key_replaces_the_earlier_in_its_place():
    # the experiment's sweeper params come first, the command line's after them
    assert jobs("+pair=a,b", "n_seeds=32", "+pair=b", "agent.lr=choice(0.1,0.2)") == [
        ["+pair=b", "n_seeds=32", "agent.lr=0.1"],
        ["+pair=b", "n_seeds=32", "agent.lr=0.2"],
    ]


def test_a_continuous_sweep_is_refused_in_one_line():
    with pytest.raises(CommandLineError, match=r"agent.lr=interval\(0.1,0.2\) is a continuous sweep"):
        jobs("agent.lr=interval(0.1,0.2)")


QUICK = [
    "agent.episodes=1",
    "agent.iterations_per_episode=30",
    "agent.replay_start=10",
    "eval_every=0",
    "task.eval_duration=8",
    "write_gait_figure=false",
]


def counted_validate(monkeypatch) -> list:
    """Every call of config.validate, wherever the package calls it from."""
    import snake_dqn.run.config as config
    import snake_dqn.run.preflight as preflight
    import snake_dqn.run.train as train

    calls, real = [], config.validate

    def validate(cfg):
        calls.append(cfg)
        return real(cfg)

    for module in (config, preflight, train):
        monkeypatch.setattr(module, "validate", validate)
    return calls


def test_validate_runs_once_per_job(tmp_path, monkeypatch, capsys):
    """The command line validates every job before Hydra runs; train() then does not again. (The
    command's main() in this process, its signal handlers, logging and Hydra state put back after.)"""
    from hydra_utils import train_in_process

    calls = counted_validate(monkeypatch)
    code, _, err = train_in_process(monkeypatch, capsys, *QUICK, "hydra.run.dir=one", cwd=tmp_path)
    assert code == 0, err
    assert len(calls) == 1 and (tmp_path / "one" / "metrics.json").is_file()
    calls.clear()
    # a sweep's jobs in this process (Hydra's basic launcher): one validation each
    sweep = ["-m", "hydra/launcher=basic", "seed=0,1", "hydra.sweep.dir=sweep", *QUICK]
    code, _, err = train_in_process(monkeypatch, capsys, *sweep, cwd=tmp_path)
    assert code == 0, err
    assert len(calls) == 2 and len(list((tmp_path / "sweep").glob("*/metrics.json"))) == 2


def test_train_from_python_validates_what_the_command_line_did_not(tmp_path, monkeypatch):
    """train(cfg) from Python validates; a job the preflight checked for another folder does too."""
    from snake_dqn.run.config import CHECKED_ENV, checked_fingerprint, compose_train_config
    from snake_dqn.run.train import train

    calls = counted_validate(monkeypatch)
    cfg = compose_train_config(QUICK)
    monkeypatch.setenv(CHECKED_ENV, checked_fingerprint(cfg, tmp_path / "elsewhere"))
    train(cfg, tmp_path / "run")
    assert len(calls) == 1


def test_an_unknown_key_is_refused_by_the_schema_in_one_wording_however_it_is_given(
    tmp_path, monkeypatch, capsys
):
    """One check of unknown keys (config.unknown_keys, in validate): a plain key, a +key, a sweep's
    key and a config from Python get the same line."""
    from hydra_utils import train_in_process

    from snake_dqn.run.config import ConfigError, compose_train_config, validate

    line = "agent.lrr=1 is not a setting of this package; did you mean agent.lr?"
    with pytest.raises(ConfigError) as from_python:
        validate(compose_train_config(["+agent.lrr=1"]))
    assert str(from_python.value).startswith(line)
    for args in (["agent.lrr=1"], ["+agent.lrr=1"], ["-m", "agent.lrr=1,2"]):
        code, _, err = train_in_process(monkeypatch, capsys, *args, cwd=tmp_path)
        assert code == 1 and err.startswith(f"error: {str(from_python.value)}"), err


def test_a_sweep_continued_starts_the_jobs_that_never_wrote_a_checkpoint(tmp_path, monkeypatch, capsys):
    """resume=true on a sweep: a finished job is kept, a job that never started or failed before
    its first checkpoint starts from the beginning in its folder, and ends as it would have."""
    import json
    import shutil

    from hydra_utils import train_in_process

    sweep = [
        "-m",
        "hydra/launcher=basic",
        "seed=0,1,2",
        "hydra.sweep.dir=sweep",
        "hydra.sweep.subdir=s${seed}",
    ]
    code, _, err = train_in_process(monkeypatch, capsys, *sweep, *QUICK, cwd=tmp_path)
    assert code == 0, err
    runs = tmp_path / "sweep"
    first = {s: json.loads((runs / f"s{s}" / "metrics.json").read_text()) for s in range(3)}
    kept = (runs / "s0" / "metrics.json").read_bytes()
    shutil.rmtree(runs / "s2")  # never started
    for name in ("checkpoint.pt", "metrics.json"):  # failed before its first checkpoint
        (runs / "s1" / name).unlink()
    (runs / "s1" / "error.txt").write_text("a failure of the earlier attempt\n")
    code, _, err = train_in_process(monkeypatch, capsys, *sweep, *QUICK, "resume=true", cwd=tmp_path)
    assert code == 0, err
    assert (runs / "s0" / "metrics.json").read_bytes() == kept  # finished: not run again
    assert not (runs / "s1" / "error.txt").exists()
    for s in (1, 2):
        again = json.loads((runs / f"s{s}" / "metrics.json").read_text())
        assert again["eval"] == first[s]["eval"]
    # what the refusal to rerun a finished sweep advises: a larger budget trains every job further
    more = [*QUICK[1:], "agent.episodes=3", "resume=true"]
    assert QUICK[:2] == ["agent.episodes=1", "agent.iterations_per_episode=30"]
    code, _, err = train_in_process(monkeypatch, capsys, *sweep, *more, cwd=tmp_path)
    assert code == 0, err
    for s in range(3):
        assert json.loads((runs / f"s{s}" / "metrics.json").read_text())["iterations"] == 90


def test_a_joblib_sweep_of_fewer_jobs_than_workers_starts_a_worker_per_job(tmp_path):
    """No idle joblib worker: a Ctrl-C reaches every process of the group, and an idle loky worker
    would break the pool with a traceback instead of the sweep stopping with its continue line."""
    import joblib

    from snake_dqn.run.preflight import check

    sweep = [f"hydra.sweep.dir={tmp_path / 'runs'}"]
    one = check(["+experiment=reliable", "+pair=wheeled-forward", *sweep])
    assert "hydra.launcher.n_jobs=1" in one.pins
    assert not [p for p in check(["-m", "task=forward,backward", *sweep]).pins if "n_jobs" in p]  # basic
    cores = joblib.cpu_count()  # what the launcher starts with n_jobs=-1
    many = check(["-m", "hydra/launcher=local", "robot=wheeled,swimmer", "task=forward,backward", *sweep])
    assert ("hydra.launcher.n_jobs=4" in many.pins) == (4 < cores)
