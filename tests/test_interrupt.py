"""Stopping a run or a sweep with a real signal, and continuing it: the CLI in a subprocess."""

import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from hydra_utils import compose_train, train_in_process

from snake_dqn.run.preflight import CommandLineError, check
from snake_dqn.train import train

REPO = Path(__file__).resolve().parents[1]
TIMING_KEYS = {"wall_seconds", "iterations_per_second", "peak_memory_mb", "n_seeds_in_process"}

#: as the reliable and robot_ready jobs run: no periodic checkpoint at all
RUN = [
    "agent.episodes=3",
    "agent.iterations_per_episode=400",
    "checkpoint_every=0",
    "eval_every=100",
    "progress=false",
    "write_gait_figure=false",
    "task.eval_duration=40",
    "seed=7",
]


def _wait_for(predicate, process, seconds=180):
    deadline = time.monotonic() + seconds
    while not predicate():
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "the run never got that far"
        time.sleep(0.02)


def _signal_masks(pid: int) -> str:
    """A process's blocked, ignored and caught signals (/proc/PID/status, Linux), for a message."""
    try:
        lines = Path(f"/proc/{pid}/status").read_text().splitlines()
    except OSError:
        return "unknown"
    wanted = ("SigBlk", "SigIgn", "SigCgt")
    return ", ".join(line.replace("\t", " ") for line in lines if line.startswith(wanted))


def _evaluated(log: Path, times: int = 1):
    """True once the run's train.log shows `times` periodic evaluations: it is mid-training."""
    return lambda: log.is_file() and log.read_text().count(": fraction of the optimal policy median") >= times


def _continue_command(stderr: str) -> list[str]:
    """The command the one-line message names, as a list to run."""
    assert "continue" in stderr, stderr
    words = shlex.split(stderr.split("with: ", 1)[1].strip())
    # the interpreter that ran it (`python` only where the shell would find that one), as named
    python = words[0] if words[0] != "python" else shutil.which("python")
    assert os.path.abspath(REPO / python) == os.path.abspath(sys.executable), words  # run from REPO
    assert words[1:3] == ["-m", "snake_dqn.train"], words
    return [sys.executable, *words[1:]]


def comparable(metrics: dict) -> dict:
    return {k: v for k, v in metrics.items() if k not in TIMING_KEYS}


def test_sigint_writes_a_checkpoint_and_its_command_resumes_to_the_uninterrupted_end(tmp_path):
    stopped = tmp_path / "stopped"
    process = subprocess.Popen(
        [sys.executable, "-m", "snake_dqn.train", f"hydra.run.dir={stopped}", *RUN],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait_for(_evaluated(stopped / "train.log"), process)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "Stopped by SIGINT after iteration" in err and "resume=true" in err
    saved = torch.load(stopped / "checkpoint.pt", weights_only=False)["progress"]["iteration"]
    assert 100 <= saved < 1200 and not (stopped / "metrics.json").exists()
    assert f"after iteration {saved} of 1200" in err

    resumed = subprocess.run(_continue_command(err), cwd=REPO, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    # the log names the overrides the run was started with, not the resume's own (resume=true)
    said = [line for line in (stopped / "train.log").read_text().splitlines() if " - config: " in line]
    assert len(said) == 2 and "resumed from" not in said[0], said
    started_with = said[1].split("resumed from the run started with the overrides ")[1].split(";")[0]
    assert started_with.split() == RUN, said[1]
    straight = train(compose_train(RUN), tmp_path / "straight")[0]
    after = json.loads((stopped / "metrics.json").read_text())
    assert comparable(after) == comparable(json.loads(json.dumps(straight)))


def test_a_sweep_on_sigterm_stops_every_job_with_a_checkpoint_and_names_the_command_to_continue(
    tmp_path, monkeypatch, capsys
):
    sweep = tmp_path / "sweep"
    short = [o if not o.startswith("agent.episodes=") else "agent.episodes=2" for o in RUN]
    # a named configuration, as the experiments' jobs are: the continue command repeats its +variant
    args = ["-m", "hydra/launcher=local", "+variant=reliable", "task=forward,backward"]
    args += [f"hydra.sweep.dir={sweep}", *short]
    process = subprocess.Popen(
        [sys.executable, "-m", "snake_dqn.train", *args],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # the signal goes to the sweep's process only; it passes it on
    )
    first = lambda: any(_evaluated(log)() for log in sweep.glob("*/train.log"))  # noqa: E731
    _wait_for(first, process)
    process.send_signal(signal.SIGTERM)
    out, err = process.communicate(timeout=180)
    assert process.returncode == 143, err
    assert "Traceback" not in err and "leaked" not in err, err
    assert "job 0 started" in out  # a line per job as it starts
    jobs = sorted(d for d in sweep.iterdir() if d.is_dir())
    assert len(jobs) == 2
    unfinished = [d for d in jobs if not (d / "metrics.json").exists()]
    assert unfinished and all((d / "checkpoint.pt").is_file() for d in unfinished)
    assert f"{len(unfinished)} of 2 jobs can be continued" in err.strip().splitlines()[-1], err

    # the command it names, as named, through its main() in this process: its jobs continue in
    # joblib's worker processes, as a user's would (a real command continues a stopped run in
    # test_sigint_writes_a_checkpoint_...)
    code, _, stderr = train_in_process(monkeypatch, capsys, *_continue_command(err)[3:], cwd=REPO)
    assert code == 0, stderr
    for job in jobs:
        assert json.loads((job / "metrics.json").read_text())["iterations"] == 800
    # each stopped job ends where it would have without the signal
    for job in unfinished:
        task = job.name.split("task=")[1].split(",")[0]
        straight = train(
            compose_train(["+variant=reliable", f"task={task}", *short]), tmp_path / f"straight-{task}"
        )
        after = json.loads((job / "metrics.json").read_text())
        assert comparable(after) == comparable(json.loads(json.dumps(straight[0])))


def test_evaluate_stopped_by_a_signal_leaves_its_folder_as_it_was(tmp_path):
    run_dir = tmp_path / "run"
    train(compose_train([*RUN[:1], "agent.iterations_per_episode=100", *RUN[2:]]), run_dir)
    before = sorted(p.name for p in run_dir.iterdir())
    process = subprocess.Popen(
        [sys.executable, "-m", "snake_dqn.evaluate", f"run_dir={run_dir}", "duration=2000", "video=true"],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait_for(lambda: any(run_dir.glob(".eval_2000s.partial-*")), process)
    masks = _signal_masks(process.pid)  # for a failure's message (an ignored SIGINT: conftest.py)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    assert process.returncode == 130, f"{err}\n(the command's signal masks before the SIGINT: {masks})"
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert sorted(p.name for p in run_dir.iterdir()) == before  # no eval_2000s/, no partial folder


def test_a_rerun_into_a_run_without_checkpoint_does_not_offer_resume(tmp_path):
    run_dir = tmp_path / "killed"
    (run_dir / ".hydra").mkdir(parents=True)
    (run_dir / "train.log").write_text("killed before its first checkpoint\n")
    with pytest.raises(CommandLineError) as refused:
        check([f"hydra.run.dir={run_dir}"])
    assert "resume=true" not in str(refused.value) and "cannot be continued" in str(refused.value)
    torch.save({}, run_dir / "checkpoint.pt")
    with pytest.raises(CommandLineError, match="continue it with resume=true"):
        check([f"hydra.run.dir={run_dir}"])


def test_a_checkpoint_at_an_episode_end_holds_its_n_step_returns_stored(tmp_path, monkeypatch):
    """A stop right after the checkpoint of an episode's last iteration, then resume=true: the run
    ends as an uninterrupted one (the episode's pending n-step returns were stored before it)."""
    from snake_dqn.run.harness import Harness

    quick = ["agent.n_step=3", "agent.episodes=2", "agent.iterations_per_episode=150", "checkpoint_every=150"]
    quick += ["eval_every=0", "progress=false", "write_gait_figure=false", "task.eval_duration=40", "seed=3"]
    straight = train(compose_train(quick), tmp_path / "straight")[0]

    save = Harness.save_checkpoint

    def save_then_die(self, iteration):
        save(self, iteration)
        if iteration == 150:
            raise SystemExit("killed right after the checkpoint")

    monkeypatch.setattr(Harness, "save_checkpoint", save_then_die)
    with pytest.raises(SystemExit):
        train(compose_train(quick), tmp_path / "stopped")
    monkeypatch.undo()
    resumed = train(compose_train([*quick, "resume=true"]), tmp_path / "stopped")[0]
    assert comparable(json.loads(json.dumps(resumed))) == comparable(json.loads(json.dumps(straight)))


def test_an_interrupted_atomic_write_leaves_no_temporary_file_and_a_finished_one_is_ordinary(
    tmp_path, monkeypatch
):
    """common.files.atomic_write, the writer of every metrics.json, table and CSV: Ctrl-C inside the
    write (a KeyboardInterrupt) leaves the folder as it was; a finished file has the permissions an
    ordinary new file gets (0o666 less the umask), not a temporary file's 0o600."""
    import stat

    from snake_dqn.common.files import atomic_write

    (tmp_path / "old.json").write_text("{}")

    def interrupted(tmp):
        tmp.write_text('{"half')
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_write(tmp_path / "old.json", interrupted)
    assert [p.name for p in tmp_path.iterdir()] == ["old.json"]
    assert (tmp_path / "old.json").read_text() == "{}"
    umask = os.umask(0o022)
    try:
        atomic_write(tmp_path / "new.csv", lambda tmp: tmp.write_text("a,b\n"))
    finally:
        os.umask(umask)
    assert stat.S_IMODE((tmp_path / "new.csv").stat().st_mode) == 0o644
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new.csv", "old.json"]
    # a temporary name that is taken (a random one: never in practice) is refused, the file there kept
    import uuid

    from snake_dqn.run.evaluation import _write_all_or_nothing

    fixed = uuid.UUID(int=7)
    monkeypatch.setattr(uuid, "uuid4", lambda: fixed)
    taken = tmp_path / f".old.json.{fixed.hex[:16]}.json"
    taken.write_text("someone else's")
    (tmp_path / f".eval.partial-{fixed.hex[:16]}").mkdir()
    (tmp_path / f".eval.partial-{fixed.hex[:16]}" / "theirs.txt").write_text("kept")
    with pytest.raises(FileExistsError):
        atomic_write(tmp_path / "old.json", lambda tmp: tmp.write_text("[]"))
    with pytest.raises(FileExistsError):
        _write_all_or_nothing(tmp_path / "eval", lambda folder: None)
    assert taken.read_text() == "someone else's" and (tmp_path / "old.json").read_text() == "{}"
    assert (tmp_path / f".eval.partial-{fixed.hex[:16]}" / "theirs.txt").read_text() == "kept"
