"""Composing the real Hydra configs of conf/ in tests."""

from snake_dqn.run.config import compose_train_config as compose_train  # noqa: F401

QUICK = [
    "agent.episodes=2",
    "agent.iterations_per_episode=100",
    "eval_every=50",
    "checkpoint_every=50",
    "log_every=10",
    "progress=false",
    "write_gait_figure=false",
    "task.eval_duration=40",
]


def train_in_process(monkeypatch, capsys, *args: str, cwd=None) -> tuple[int, str, str]:
    """`python -m snake_dqn.train ARGS` as snake_dqn.apps.train.main() in this process (from `cwd`
    when given): the exit status, stdout and stderr. The same code as the command's (main over
    sys.argv), without a new interpreter's seconds of imports; tests keep one real command per
    behaviour beside it."""
    import sys

    import pytest

    from snake_dqn.apps.train import main
    from snake_dqn.run.config import CHECKED_ENV

    if cwd is not None:
        monkeypatch.chdir(cwd)
    monkeypatch.delenv("HYDRA_FULL_ERROR", raising=False)
    monkeypatch.setenv(CHECKED_ENV, "")  # main() sets it for this process; undone after the test
    monkeypatch.setattr(sys, "argv", ["snake_dqn.train", *args])
    capsys.readouterr()
    with pytest.raises(SystemExit) as stopped:
        main()
    out = capsys.readouterr()
    return stopped.value.code, out.out, out.err
