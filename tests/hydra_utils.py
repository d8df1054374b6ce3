"""Composing the real Hydra configs of conf/ in tests."""

import logging
from contextlib import contextmanager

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
    behaviour beside it. A run or a sweep that Hydra starts configures logging for its job (handlers
    on the root logger, onto this test's captured streams and the run's train.log): put back as it
    was afterwards, so that the next test logs as before. So is Hydra's global state (a job run in
    this process, by the basic launcher or by joblib with one worker, leaves its HydraConfig set,
    which a later run would read as its own), and the command's start time is this call's, as a new
    process's would be."""
    import sys
    import time

    from hydra.core.singleton import Singleton

    import snake_dqn.apps.train as app
    from snake_dqn.run.config import CHECKED_ENV

    if cwd is not None:
        monkeypatch.chdir(cwd)
    monkeypatch.delenv("HYDRA_FULL_ERROR", raising=False)
    monkeypatch.setenv(CHECKED_ENV, "")  # main() sets it for this process; undone after the test
    monkeypatch.setattr(sys, "argv", ["snake_dqn.train", *args])
    monkeypatch.setattr(app, "_STARTED", time.time())
    capsys.readouterr()
    import signal

    from snake_dqn.run import interrupt

    # main() leaves its stop handler installed for the rest of a command's process: put back the
    # test process's own handlers and the stop state afterwards, so Ctrl-C stops pytest as before
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    state = dict(interrupt._state)
    hydra_state = Singleton.get_state()
    with _logging_put_back():
        try:
            app.main()
            code = 0
        except SystemExit as stopped:
            code = stopped.code
        finally:
            for s, handler in handlers.items():
                signal.signal(s, handler)
            interrupt._state.clear()
            interrupt._state.update(state)
            Singleton.set_state(hydra_state)
    out = capsys.readouterr()
    return code, out.out, out.err


@contextmanager
def _logging_put_back():
    """Every logger's handlers, level, propagate and disabled flag as they were; the handlers added
    meanwhile closed."""
    loggers = [
        logging.getLogger(),
        *(logging.getLogger(name) for name in list(logging.Logger.manager.loggerDict)),
    ]
    saved = {id(lg): (lg, list(lg.handlers), lg.level, lg.propagate, lg.disabled) for lg in loggers}
    try:
        yield
    finally:
        for lg in [
            logging.getLogger(),
            *(logging.getLogger(n) for n in list(logging.Logger.manager.loggerDict)),
        ]:
            if id(lg) in saved:
                _, handlers, level, propagate, disabled = saved[id(lg)]
            else:
                handlers, level, propagate, disabled = [], logging.NOTSET, True, False
            for handler in lg.handlers:
                if handler not in handlers:
                    handler.close()
            lg.handlers[:] = handlers
            lg.setLevel(level)
            lg.propagate, lg.disabled = propagate, disabled
