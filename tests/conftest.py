import os
import shutil
import sys
from pathlib import Path

# One thread per process: pytest-xdist runs a worker per core, and the subprocesses the tests start
# (examples, commands) inherit this; a training sets torch_threads=1 itself. Set before numpy and
# torch are imported.
os.environ.setdefault("OMP_NUM_THREADS", "1")

# The yardstick's solves are stored on disk once computed (snake_dqn.common.disk_cache): the suite
# uses a cache of its own, new each session, shared by its workers and the commands they start (they
# inherit this), never the user's. The controller makes it; the workers find it set.
if "SNAKE_DQN_CACHE" not in os.environ:
    import tempfile

    os.environ["SNAKE_DQN_CACHE"] = tempfile.mkdtemp(prefix="snake_dqn_test_cache_")
    _OWN_CACHE = os.environ["SNAKE_DQN_CACHE"]
else:
    _OWN_CACHE = None

import numpy as np
import pytest
from filelock import FileLock
from hypothesis import settings

sys.path.insert(0, str(Path(__file__).parent))

# tests/test_properties.py: the same cases on every run and every machine (derandomize: the examples
# follow from the test itself), no example database written into the tree, no deadline (a loaded
# 2-core machine is not a failure), and few enough examples to keep the suite fast.
settings.register_profile("snake_dqn", derandomize=True, database=None, deadline=None, max_examples=60)
settings.load_profile("snake_dqn")


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture(scope="session")
def shared_folder(tmp_path_factory, request):
    """shared_folder(name, make) -> a folder that make(folder) fills once for the whole session, under
    pytest-xdist too: the workers share the run's base temporary folder, and a file lock lets the
    first worker that needs it build it while another waits. For trained runs that tests only read;
    a test that writes into one copies it first (shutil.copytree)."""
    root = tmp_path_factory.getbasetemp()
    if hasattr(request.config, "workerinput"):  # an xdist worker's basetemp is a folder of the session's
        root = root.parent
    root = root / "shared"
    root.mkdir(exist_ok=True)

    def get(name: str, make) -> Path:
        folder, done = root / name, root / f"{name}.done"
        with FileLock(str(root / f"{name}.lock")):
            if not done.exists():
                shutil.rmtree(folder, ignore_errors=True)  # what a failed make left
                make(folder)
                done.touch()
        return folder

    return get


@pytest.hookimpl(tryfirst=True)
def pytest_sessionstart(session):
    """Compile the fast engine's kernels once, before pytest-xdist starts its workers: on a fresh
    clone every process that trains would otherwise compile them itself (about 13 s each) until one
    had written numba's cache. The workers and the commands the tests start then load the cache."""
    if hasattr(session.config, "workerinput"):
        return
    import subprocess

    warm = (
        "from snake_dqn.run.config import compose_train_config as c\n"
        "from snake_dqn.train import train\n"
        "import tempfile\n"
        "quick = ['agent.episodes=1', 'agent.iterations_per_episode=60', 'agent.replay_start=20',\n"
        "         'eval_every=0', 'checkpoint_every=0', 'progress=false', 'write_gait_figure=false',\n"
        "         'task.eval_duration=8']\n"
        "for extra in ([], ['agent.optimizer=adam', 'agent.double=true', 'agent.loss=huber'],\n"
        "              ['agent.update=per_sample', 'agent.mask_null_actions=true', 'robot=wheeled']):\n"
        "    with tempfile.TemporaryDirectory() as d:\n"
        "        train(c(quick + extra), d)\n"
    )
    subprocess.run(
        [sys.executable, "-c", warm], cwd=Path(__file__).parents[1], check=False, capture_output=True
    )


def pytest_unconfigure(config):
    """The session's own yardstick cache goes with the session (only the folder this conftest made)."""
    if _OWN_CACHE and not hasattr(config, "workerinput"):
        shutil.rmtree(_OWN_CACHE, ignore_errors=True)
