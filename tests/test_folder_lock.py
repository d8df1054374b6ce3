"""One training at a time in a run folder (snake_dqn.run.folder_lock): a real flock on the folder,
held by train() while it writes, refused with one line by train(), by the command before Hydra
writes anything, and by the preflight for a sweep's job."""

import pytest
from hydra_utils import QUICK, compose_train, train_in_process

import snake_dqn.run.folder_lock as folder_lock
import snake_dqn.run.train as run_train
from snake_dqn.run.config import ConfigError
from snake_dqn.run.folder_lock import FolderInUse, hold_run_folder, in_use
from snake_dqn.run.preflight import CommandLineError, check
from snake_dqn.train import train


@pytest.fixture(autouse=True)
def _short_wait(monkeypatch):
    """A refusal waits out a probe's instant for a second; a tenth is plenty here."""
    monkeypatch.setattr(folder_lock, "PROBE_WAIT_SECONDS", 0.1)


def test_a_training_holds_its_folder_while_it_runs_and_lets_go_after(tmp_path, monkeypatch):
    run_dir = tmp_path / "run"
    seen = []
    loop = run_train.algorithm1

    def algorithm1_watched(*args, **kwargs):
        seen.append(in_use(run_dir))  # another open file of the folder: the training's lock blocks it
        return loop(*args, **kwargs)

    monkeypatch.setattr(run_train, "algorithm1", algorithm1_watched)
    assert not in_use(run_dir)  # no folder yet
    train(compose_train([*QUICK, "agent.episodes=1", "checkpoint_every=0"]), run_dir)
    assert seen == [True] and not in_use(run_dir)


def test_a_second_training_into_a_folder_in_use_is_one_line_and_writes_nothing(tmp_path, monkeypatch, capsys):
    run_dir = tmp_path / "run"
    expected = f"{run_dir} is in use: another training writes into it now"
    with hold_run_folder(run_dir):  # as a running training holds it (a lock of another open file)
        assert in_use(run_dir)
        with pytest.raises(FolderInUse, match="is in use"):
            train(compose_train(QUICK), run_dir)
        code, _, err = train_in_process(monkeypatch, capsys, f"hydra.run.dir={run_dir}", *QUICK)
        assert code == 1 and err.strip().splitlines() == [f"error: {folder_lock.in_use_message(run_dir)}"]
        assert expected in err
        assert list(run_dir.iterdir()) == []  # no .hydra/, no train.log: refused before Hydra wrote
    assert not in_use(run_dir)


def test_a_sweep_with_a_job_folder_in_use_is_refused_naming_the_job(tmp_path):
    argv = ["-m", f"hydra.sweep.dir={tmp_path / 'sweep'}", *QUICK, "robot=wheeled,swimmer"]
    jobs = check(argv).job_dirs
    assert len(jobs) == 2
    with hold_run_folder(jobs[1]):
        with pytest.raises(CommandLineError, match=r"is in use: .* \(sweep job 2 of 2: .*robot=swimmer"):
            check(argv)


def test_a_training_that_finds_its_folder_taken_after_the_check_leaves_the_folder_as_it_is(
    tmp_path, monkeypatch, capsys
):
    """The race the command's check cannot close: another training takes the folder between the
    check and train(). train() refuses with the same line, and the command removes nothing of the
    folder, which is the other training's (the command's Hydra wrote .hydra/ and its log in it, which
    would otherwise mark it as a folder the command made for itself)."""
    import snake_dqn.run.preflight as preflight

    run_dir = tmp_path / "run"
    monkeypatch.setattr(preflight, "in_use", lambda folder: False)  # the check ran before the other took it
    with hold_run_folder(run_dir):
        code, _, err = train_in_process(monkeypatch, capsys, f"hydra.run.dir={run_dir}", *QUICK)
        assert code == 1 and "is in use: another training writes into it now" in err
        assert len(err.strip().splitlines()) == 1
        assert (run_dir / ".hydra").is_dir()


def test_the_lock_goes_when_a_training_fails_or_is_stopped_and_a_folder_it_made_goes_with_it(
    tmp_path, monkeypatch
):
    """A failure after the check (resume=true without a checkpoint: the folder was missing) leaves
    neither the lock nor the folders it made; a run stopped by a signal keeps its folder, its
    checkpoint, and no lock."""
    import os
    import signal

    from snake_dqn.run.interrupt import RunInterrupted, stop_on_signals

    missing = tmp_path / "a" / "b" / "run"
    with pytest.raises(ConfigError, match="resume=true but there is no"):
        train(compose_train([*QUICK, "resume=true"]), missing)
    assert not (tmp_path / "a").exists()
    run_dir = tmp_path / "stopped"
    loop = run_train.algorithm1

    def stopped_at_once(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGINT)  # train()'s handler: stop after the iteration, checkpointed
        return loop(*args, **kwargs)

    monkeypatch.setattr(run_train, "algorithm1", stopped_at_once)
    try:
        with pytest.raises(RunInterrupted):
            train(compose_train(QUICK), run_dir)
    finally:
        with stop_on_signals():  # the next block starts with no stop request
            pass
    assert (run_dir / "checkpoint.pt").is_file() and not in_use(run_dir)


def test_a_sweep_job_whose_folder_is_taken_fails_the_sweep_with_one_line(tmp_path, monkeypatch, capsys):
    """A job of a sweep that finds its folder taken when it starts (another command took it after
    this one's check) is one failed job: the others run, the command exits 1 and says so."""
    import snake_dqn.run.preflight as preflight

    sweep = tmp_path / "sweep"
    argv = ["-m", f"hydra.sweep.dir={sweep}", *QUICK, "robot=wheeled,swimmer"]
    jobs = check(argv).job_dirs
    taken = jobs[1]
    monkeypatch.setattr(preflight, "in_use", lambda folder: False)  # taken after the check
    with hold_run_folder(taken):
        code, out, err = train_in_process(monkeypatch, capsys, *argv)
    assert code == 1
    assert (
        err.strip().splitlines()[-1]
        == f"error: 1 of 2 jobs failed, {taken} did not finish (the sweep's log says why)"
    )
    assert "job failed: " + folder_lock.in_use_message(taken) in out + err
    assert (jobs[0] / "metrics.json").is_file()


def test_a_sweeps_line_for_its_unfinished_jobs_names_each_kind(tmp_path, capsys):
    """The sweep's last line: a failed job's error.txt, a job stopped alone with its checkpoint (a
    cluster's SIGTERM to that job) as one to continue, a folder another training held; a finished
    job and a folder never made (a sweeper the check does not know) are not failures."""
    from snake_dqn.apps.train import _exit_for_unfinished_jobs

    jobs = {name: tmp_path / name for name in ("done", "failed", "stopped", "taken", "never")}
    for name in ("done", "failed", "stopped", "taken"):
        jobs[name].mkdir()
    (jobs["done"] / "metrics.json").write_text("{}")
    (jobs["failed"] / "error.txt").write_text("agent.lr=1e9 is likely too large\n")
    (jobs["stopped"] / "checkpoint.pt").write_bytes(b"")
    assert _exit_for_unfinished_jobs([jobs["done"], jobs["never"]]) is None
    with pytest.raises(SystemExit) as stopped:
        _exit_for_unfinished_jobs(list(jobs.values()))
    assert stopped.value.code == 1
    assert capsys.readouterr().err.strip() == (
        f"error: 3 of 5 jobs failed, see {jobs['failed'] / 'error.txt'}; 1 stopped with a checkpoint "
        f"(the same command with resume=true continues it); {jobs['taken']} did not finish (the "
        "sweep's log says why)"
    )
