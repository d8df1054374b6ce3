"""What a new user types: `python -m snake_dqn.train`, as the real command in a subprocess or as the
command's main() in this process where the process itself is not the subject. A bad input is one
line naming the key and the value, exit status 1, and no folder left behind; a sweep never writes
two jobs into one folder; a run never writes into another run's folder."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hydra_utils import train_in_process

REPO = Path(__file__).resolve().parents[1]


def train_cli(cwd: Path, *args: str, timeout: int = 300) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    return subprocess.run(
        [sys.executable, "-m", "snake_dqn.train", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def tree(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


#: Each bad input, with a part of the one line it must give.
BAD_INPUTS = [
    (["agent.gamma=1"], "agent.gamma=1.0 is invalid: must lie in (0, 1)"),
    (["agent.lrr=0.1"], "agent.lrr=0.1 is not a setting of this package; did you mean agent.lr?"),
    (["+agent.lrr=0.1"], "did you mean agent.lr?"),
    (["robot=snek"], "robot=snek is invalid: one of ['swimmer', 'wheeled']"),
    (["task=sideways"], "task=sideways is invalid: one of ['backward', 'forward', 'rotate_left'"),
    (["+experiment=relible"], "did you mean reliable?"),
    # a value Hydra or OmegaConf refuses as it composes: the line names key and value (and the
    # choices) in whatever words the libraries use after that
    (["agent.lr=abc"], ("agent.lr=abc is invalid: ",)),
    (["agent.optimizer=sgd"], ("agent.optimizer=sgd is invalid: ", "rmsprop", "adam")),
    (["robot.backend=bullet"], ("robot.backend=bullet is invalid: ", "kinematic", "mujoco")),
    (["lrr=1"], "lrr=1 is not a setting of this package"),
    # a key without its group: the key of that name in its group (difflib found none for "lr")
    (["lr=1e-3"], "lr=0.001 is not a setting of this package; did you mean agent.lr?"),
    (["learning_rate=1e-3"], "did you mean agent.lr?"),
    # another library's name for a key: the package's key, not the nearest spelling (agent.learner)
    (
        ["agent.learning_rate=1e-3"],
        "agent.learning_rate=0.001 is not a setting of this package; did you mean agent.lr? "
        "(`python -m snake_dqn.train --help` lists every key)",
    ),
    (["-m", "agent.batch_size=32,64"], "did you mean agent.minibatch_size?"),
    # a budget by another name: the budget's keys, not the nearest spelling (agent.n_step)
    (
        ["agent.total_timesteps=5000"],
        "agent.total_timesteps=5000 is not a setting of this package (`python -m snake_dqn.train "
        "--help` lists every key; the training budget is agent.episodes x agent.iterations_per_episode)",
    ),
    (["robt=swimmer"], "robt='swimmer' is not a setting of this package; did you mean robot?"),
    (["-m", "agent.lrr=1,2"], "agent.lrr=1 is not a setting of this package; did you mean agent.lr?"),
    (["agent.lr=1e-4,1e-3"], "is a sweep: add -m"),
    (["-m", "agent.lr=0.1,-1"], "agent.lr=-1.0 is invalid: must be positive (sweep job 2 of 2"),
    (["-m", "agent.gamma=0.9,1"], "agent.gamma=1.0 is invalid"),
    (["resume=true", "hydra.run.dir=new-run"], "resume=true but there is no new-run/checkpoint.pt"),
    (
        ["+experiment=reliable", "robot=wheeled", "task=forward"],
        "8 jobs of this sweep (+pair=wheeled-forward, +pair=wheeled-backward, ...) would all write "
        "into results/reliable/runs/wheeled-forward",
    ),
    (
        ["+experiment=reliable", "+pair=wheeled-forward", "robot=swimmer"],
        "robot=swimmer contradicts +pair=wheeled-forward",
    ),
]


def assert_one_line_exit_1_and_nothing_left(code, stdout, stderr, expected, root: Path):
    lines = stderr.strip().splitlines()
    assert code == 1
    assert len(lines) == 1 and lines[0].startswith("error: "), stderr
    for part in (expected,) if isinstance(expected, str) else expected:
        assert part in lines[0]
    assert stdout == ""
    assert tree(root) == []  # not even .hydra/ or an empty train.log


@pytest.mark.parametrize("args,expected", BAD_INPUTS)
def test_a_bad_input_is_one_line_exit_1_and_leaves_nothing(tmp_path, monkeypatch, capsys, args, expected):
    code, stdout, stderr = train_in_process(monkeypatch, capsys, *args, "agent.episodes=1", cwd=tmp_path)
    assert_one_line_exit_1_and_nothing_left(code, stdout, stderr, expected, tmp_path)


@pytest.mark.parametrize(
    "args,expected",
    [case for case in BAD_INPUTS if case[0][-1] in ("agent.gamma=1", "agent.lr=0.1,-1", "task=forward")],
)
def test_a_bad_input_to_the_real_command_is_one_line_exit_1_and_leaves_nothing(tmp_path, args, expected):
    """The same in a fresh interpreter, through `python -m snake_dqn.train`: a bad value of a single
    run, of a sweep's job, and a sweep whose jobs would share a folder."""
    result = train_cli(tmp_path, *args, "agent.episodes=1")
    assert_one_line_exit_1_and_nothing_left(
        result.returncode, result.stdout, result.stderr, expected, tmp_path
    )


def test_the_one_line_for_overwriting_sweeps_names_the_one_job_to_run(tmp_path, monkeypatch, capsys):
    _, _, line = train_in_process(
        monkeypatch, capsys, "+experiment=reliable", "robot=wheeled", "task=forward", cwd=tmp_path
    )
    assert "run one of them (+experiment=reliable +pair=wheeled-forward robot=wheeled task=forward)" in line


def test_a_run_never_writes_into_another_runs_folder(tmp_path, monkeypatch, capsys):
    quick = [
        "hydra.run.dir=run",
        "agent.episodes=1",
        "agent.iterations_per_episode=60",
        "eval_every=0",
        "task.eval_duration=8",
        "write_gait_figure=false",
    ]
    # both commands as main() in this process: the command's own code (test_a_bad_input_to_the_real_
    # command_... runs refusals through the real one); the second is refused before Hydra runs
    code, _, stderr = train_in_process(monkeypatch, capsys, *quick, cwd=tmp_path)
    assert code == 0, stderr
    before = {p: p.read_bytes() for p in (tmp_path / "run").rglob("*") if p.is_file()}
    code, stdout, stderr = train_in_process(monkeypatch, capsys, *quick, "seed=1", cwd=tmp_path)
    lines = stderr.strip().splitlines()
    assert code == 1 and len(lines) == 1 and stdout == ""
    assert "run already holds a finished run (checkpoint.pt): train it further with resume=true" in lines[0]
    after = {p: p.read_bytes() for p in (tmp_path / "run").rglob("*") if p.is_file()}
    assert after == before  # not a byte of the first run changed, .hydra/ included
    # resume=true on the finished run: nothing to continue, said in one line, nothing rewritten
    code, stdout, stderr = train_in_process(monkeypatch, capsys, *quick, "resume=true", cwd=tmp_path)
    assert code == 0, stderr
    assert "finished already (all 60 iterations; its results in metrics.json): nothing to continue" in stdout
    assert "fraction of the optimal policy" not in stdout  # no evaluation ran again

    # (Hydra rewrites .hydra/ for every command, and the resume puts the run's config back there;
    # train.log gets the line)
    def outputs(files):
        return {p: b for p, b in files.items() if ".hydra" not in p.parts and p.name != "train.log"}

    now = {p: p.read_bytes() for p in (tmp_path / "run").rglob("*") if p.is_file()}
    assert outputs(now) == outputs(before) and len(outputs(now)) >= 4


def test_one_job_of_the_reliable_experiment_runs_in_its_own_folder(tmp_path, monkeypatch, capsys):
    """The recommended form for one task: +experiment=reliable +pair=<robot>-<task> (the command's
    main() in this process; the README's quickstart runs it as a real command)."""
    code, _, stderr = train_in_process(
        monkeypatch,
        capsys,
        "+experiment=reliable",
        "+pair=wheeled-forward",
        "n_seeds=2",
        "agent.episodes=1",
        "agent.iterations_per_episode=100",
        "eval_every=0",
        "task.eval_duration=8",
        cwd=tmp_path,
    )
    assert code == 0, stderr[-2000:]
    runs = tmp_path / "results" / "reliable" / "runs"
    assert sorted(p.name for p in runs.iterdir() if p.is_dir()) == ["wheeled-forward"]
    assert "+pair=wheeled-forward" in (runs / "wheeled-forward" / ".hydra" / "overrides.yaml").read_text()
    assert (runs / "wheeled-forward" / "seed_101" / "metrics.json").is_file()


@pytest.fixture
def scontrol(tmp_path):
    """A stand-in for SLURM's scontrol that answers each call with the next state of a list: the
    wait logic of experiments/slurm_wait_job.sh, without a cluster (tests/test_cluster.py runs the
    real one)."""

    def make(*states: str) -> dict:
        bin_dir = tmp_path / "bin"
        bin_dir.mkdir(exist_ok=True)
        (tmp_path / "states").write_text("\n".join(states) + "\n")
        script = bin_dir / "scontrol"
        script.write_text(
            "#!/usr/bin/env bash\n"
            f"f={tmp_path / 'states'}\n"
            'state=$(head -1 "$f"); [ "$(wc -l < "$f")" -gt 1 ] && sed -i 1d "$f"\n'
            'echo "JobId=1 JobName=x"; echo "   JobState=$state Reason=None"\n'
        )
        script.chmod(0o755)
        return {**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}"}

    return make


def wait_job(env, timeout="5"):
    return subprocess.run(
        [str(REPO / "experiments" / "slurm_wait_job.sh"), "1_0", timeout],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )


def test_the_cluster_check_waits_while_a_job_is_completing(scontrol):
    done = wait_job(scontrol("COMPLETING", "COMPLETING", "COMPLETED"))
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "SLURM job 1_0: COMPLETED (after 2 s in a non-terminal state)"


def test_the_cluster_check_fails_on_a_terminal_state_other_than_completed(scontrol):
    done = wait_job(scontrol("RUNNING", "FAILED"))
    assert done.returncode == 1 and "SLURM job 1_0: FAILED" in done.stderr


def test_the_cluster_check_gives_up_after_its_timeout(scontrol):
    done = wait_job(scontrol("COMPLETING"), timeout="2")
    assert done.returncode == 1 and "still COMPLETING after 2 s" in done.stderr


def test_a_sweep_folder_named_by_the_clock_is_the_one_checked_and_scanned(tmp_path, monkeypatch, capsys):
    """With hydra.sweep.dir read off the clock and a two-level subdir, the folder the check looked at
    is the one Hydra writes (pinned), so a job that fails in training is found there: exit 1 (the
    command's main() in this process)."""
    code, _, stderr = train_in_process(
        monkeypatch,
        capsys,
        "-m",
        "hydra.sweep.dir=runs/${now:%H-%M-%S}",
        "hydra.sweep.subdir=${robot.name}/${task.name}",
        "robot=wheeled",
        "agent.lr=1e9",
        "agent.episodes=1",
        "agent.iterations_per_episode=100",
        "eval_every=0",
        "task.eval_duration=8",
        cwd=tmp_path,
    )
    assert code == 1, stderr[-2000:]
    (error,) = (tmp_path / "runs").glob("*/wheeled/forward/error.txt")
    assert "agent.lr=1000000000.0 is likely too large" in error.read_text()
    assert stderr.strip().splitlines()[-1] == f"error: 1 of 1 jobs failed, see {error.relative_to(tmp_path)}"
