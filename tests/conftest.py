import os
import shutil
import signal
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


@pytest.fixture(autouse=True)
def _no_hydra_job_left_set():
    """After each test, Hydra's job config is unset again: a job run in a test's process (the basic
    launcher, joblib with one worker) sets it globally, and a later run in the same worker would
    read that job's overrides as its own (tests/hydra_utils.train_in_process puts it back)."""
    yield
    from hydra.core.hydra_config import HydraConfig

    assert not HydraConfig.initialized(), "this test left Hydra's job config set"


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture
def forget_mynet():
    """For a test that imports a user's `mynet` module from its own folder: none loaded before it,
    none left for the next test of the worker after it (monkeypatch puts back only what it removed)."""
    sys.modules.pop("mynet", None)
    yield
    sys.modules.pop("mynet", None)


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


#: the fast engine's kernels compiled into numba's cache, as `make install` does (snake_dqn.apps.warm:
#: one list of what compiles), then the "done" file touched
WARM_UP = (
    "import runpy, sys\n"
    "from pathlib import Path\n"
    "try:\n"
    "    runpy.run_module('snake_dqn.apps.warm', run_name='__main__')\n"
    "finally:\n"
    "    if len(sys.argv) > 1:\n"
    "        Path(sys.argv[1]).touch()\n"
)

#: the environment variable that hands the warm-up's "done" file to the pytest-xdist workers
WARM_UP_DONE = "SNAKE_DQN_TESTS_KERNELS_WARM"


def pytest_configure(config):
    """In the process that runs the tests (a pytest-xdist worker, or the one process of -n 0; never
    the controller, whose Ctrl-C stays the user's), SIGINT as a terminal gives it, for the commands
    the tests start: a non-interactive shell starts a background job (`make test &`) with SIGINT
    ignored, its children inherit that, and evaluate's Ctrl-C test saw its signal without effect
    (two fresh clones timed as background jobs, 2026-12-21). A Python handler is reset by exec."""
    runs_tests = hasattr(config, "workerinput") or not config.getoption("numprocesses", None)
    if runs_tests and signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.hookimpl(tryfirst=True)
def pytest_sessionstart(session):
    """For the whole session, before pytest-xdist starts its workers (they and every command the
    tests start inherit the environment set here; the yardstick's cache is set at the top):

    - the fast engine's kernels compiled once, in a process of its own: on a fresh clone every
      process that trains would otherwise compile them itself (about 30 s of CPU each) until one
      had written numba's cache. Left out when a warm-up already finished for these kernel
      sources and versions (its stamp: `snake_dqn.apps.warm.is_warm`). With pytest-xdist the
      warm-up runs beside the workers' start and collection, and a worker waits for it only before
      the first thing that needs the kernels: an import of snake_dqn.dqn.kernels, or a child
      process (a command may train). Without xdist the session waits for it here."""
    if hasattr(session.config, "workerinput"):
        _spare_worker_yields(session.config.workerinput)
        done = os.environ.get(WARM_UP_DONE)
        if done:
            _wait_for_the_warm_up_before_kernels_or_children(Path(done))
        return
    import subprocess
    import tempfile

    from snake_dqn.apps.warm import is_warm

    if is_warm():  # make install's warm-up, or an earlier session's, finished for these sources
        return
    folder = Path(tempfile.mkdtemp(prefix="snake_dqn_tests_"))
    session.config._snake_dqn_folder = folder
    root = Path(__file__).parents[1]
    if session.config.pluginmanager.getplugin("dsession") is None:  # no xdist: wait here
        subprocess.run([sys.executable, "-c", WARM_UP], cwd=root, check=False, capture_output=True)
        return
    done = folder / "kernels_warm"
    session.config._snake_dqn_warm_up = subprocess.Popen(
        [sys.executable, "-c", WARM_UP, str(done)],
        cwd=root,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.environ[WARM_UP_DONE] = str(done)


def pytest_sessionfinish(session):
    warm_up = getattr(session.config, "_snake_dqn_warm_up", None)
    if warm_up is not None:
        warm_up.wait()
    folder = getattr(session.config, "_snake_dqn_folder", None)
    if folder is not None:
        shutil.rmtree(folder, ignore_errors=True)
    if _OWN_CACHE and not hasattr(session.config, "workerinput"):  # only the folder made above
        shutil.rmtree(_OWN_CACHE, ignore_errors=True)


def _wait_for_the_warm_up_before_kernels_or_children(done: Path, seconds: float = 900) -> None:
    """In a pytest-xdist worker: block the first import of snake_dqn.dqn.kernels and the first child
    process until the warm-up has written numba's cache (or given up), then get out of the way."""
    import importlib.abc
    import subprocess
    import time

    popen_init = subprocess.Popen.__init__

    def wait():
        deadline = time.monotonic() + seconds
        while not done.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        subprocess.Popen.__init__ = popen_init
        if finder in sys.meta_path:
            sys.meta_path.remove(finder)

    class KernelsWait(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name in ("snake_dqn.dqn.kernels", "snake_dqn.envs.kernels"):
                wait()
            return None  # the ordinary finders import it

    def popen_after_the_warm_up(self, *args, **kwargs):
        wait()
        popen_init(self, *args, **kwargs)

    finder = KernelsWait()
    sys.meta_path.insert(0, finder)
    subprocess.Popen.__init__ = popen_after_the_warm_up


#: the slowest tests (node id or its start, seconds on this 2-core machine, from `--durations`):
#: started first, so that with pytest-xdist neither worker is left with a long test at the end
SLOW = {
    "tests/test_readme.py::test_the_readme_quickstart_runs_as_written_in_a_fresh_shell": 38,
    "tests/test_interrupt.py::test_a_sweep_on_sigterm_stops_every_job": 22,
    "tests/test_interrupt.py::test_sigint_writes_a_checkpoint": 15,
    "tests/test_sweeps.py::test_tinterval_sweep_through_submitit_local": 14,
    "tests/test_sweeps.py::test_a_failed_job_loses_none_of_the_others": 12,
    "tests/test_sweeps.py::test_table1_sweep_through_joblib_and_its_report": 12,
    "tests/test_algorithms.py::test_qr_dqn_trains_checkpoints_resumes_and_evaluates": 10,
    "tests/test_sweeps.py::test_robot_ready_is_each_pair": 8,
    "tests/test_newcomer.py::test_evaluate_of_a_network_that_cannot_be_built_is_one_line": 8,
    "tests/test_physics.py::test_training_in_mujoco_seed_k_equals_the_single_run": 8,
    "tests/test_goal_nav.py::test_the_command_runs_end_to_end[wheeled-fresh_process]": 7,
    "tests/test_perturb.py::test_the_robustness_study_measures_every_perturbation": 7,
    "tests/test_train.py::test_sigkill_and_resume": 6,
    "tests/test_interrupt.py::test_evaluate_stopped_by_a_signal_leaves_its_folder_as_it_was": 6,
    "tests/test_train.py::test_resume_takes_the_runs_config_and_refuses_what_would_mix_runs": 6,
}

#: tests that mostly wait (on a SLURM daemon's poll, on a timeout), seconds as in SLOW: with a spare
#: worker (below) they are its first tests, so the busy workers never sit in them
WAITS = {
    "tests/test_cluster.py::test_a_two_job_sweep_runs_through_a_real_slurm": 30,
    "tests/test_command_line.py::test_the_cluster_check_waits_while_a_job_is_completing": 2,
    "tests/test_command_line.py::test_the_cluster_check_gives_up_after_its_timeout": 2,
}

#: the fixtures of a test that writes files or reads a trained run (the spare worker is given the others)
HEAVY_FIXTURES = {"tmp_path", "tmp_path_factory", "shared_folder", "monkeypatch", "capsys"}


def pytest_xdist_auto_num_workers(config):
    """`-n auto`: a worker per core and one spare. Some tests wait rather than compute (a SLURM
    daemon's poll, a signalled command), and the spare worker runs tests meanwhile; it runs at a low
    priority (`_spare_worker_yields`), so that it takes mostly what the others leave and slows them
    little. PYTEST_XDIST_AUTO_NUM_WORKERS, as in pytest-xdist, sets the count; the cores are
    those this process may run on (its affinity), as xdist counts them."""
    if os.environ.get("PYTEST_XDIST_AUTO_NUM_WORKERS"):
        return int(os.environ["PYTEST_XDIST_AUTO_NUM_WORKERS"])
    return _cores() + 1


def _cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def _spare_worker_yields(workerinput: dict) -> None:
    """In a pytest-xdist worker numbered at or past the core count: a low scheduling priority
    (nice 10: about a tenth of a core shared with a busy worker, so that its commands, which the tests
    wait for with timeouts of minutes, are slowed at most tenfold, never starved) for it and the
    commands it starts. A third worker at full priority cost more CPU on
    this 2-core machine than it filled (two fresh clones of one commit, back to back: 186.9 s and
    347 s of CPU with three equal workers, 172.1 s and 303 s with two); with the third at nice 19,
    back to back in one folder at 5a77669, 199.0 s (368 s of CPU) against 210.3 s (388 s) with two
    workers, the machine in a slow phase."""
    if _number(str(workerinput.get("workerid", "gw0"))) >= _cores() and hasattr(os, "nice"):
        os.nice(10)


def pytest_xdist_make_scheduler(config, log):
    """pytest-xdist's worksteal, with worker k handed part k of the collection (below): worksteal
    cuts the collection in the order the workers came up, which varies from run to run, and the
    spare worker's part must be the one made for it. Another --dist keeps its own scheduler; an
    xdist whose worksteal keeps no `node2pending` dict gets plain worksteal (pyproject pins <4)."""
    if config.getoption("dist") != "worksteal":
        return None
    from xdist.scheduler import WorkStealingScheduling

    class ByWorkerNumber(WorkStealingScheduling):
        def add_node(self, node):
            super().add_node(node)
            if isinstance(getattr(self, "node2pending", None), dict):
                self.node2pending = dict(
                    sorted(self.node2pending.items(), key=lambda kv: _number(kv[0].gateway.id))
                )

    return ByWorkerNumber(config, log)


def _number(worker_id: str) -> int:
    """A worker's number from its id, gwN (0 for an id of another form, as `--tx id=...` gives)."""
    number = worker_id.removeprefix("gw")
    return int(number) if number.isdigit() else 0


@pytest.hookimpl(trylast=True)  # after -m and -k have deselected theirs: the parts are of what runs
def pytest_collection_modifyitems(session, config, items):
    """The collection cut into one part per worker, each part's long tests first (`_parts`).
    pytest-xdist's worksteal (in worker order: pytest_xdist_make_scheduler) hands worker k part k
    and, once a worker has run out, steals from the end of another's, so the long tests start at
    once and the short ones fill in. With one process (-n 0) the long tests simply run first.
    (Every worker collects, and all must order alike: the counts are the session's, not the
    worker's own.)"""
    workers = getattr(config, "workerinput", {}).get("workercount", 1)
    busy = min(workers, _cores())
    parts = _parts(items, workers, busy, spare=workers > busy)
    ordered = [item for part in parts for item in part]
    assert len(ordered) == len(items) and len(set(map(id, ordered))) == len(items)
    items[:] = ordered


def _seconds(item, table: dict) -> float:
    return next((s for name, s in table.items() if item.nodeid.startswith(name)), 0)


def _parts(items: list, workers: int, busy: int, spare: bool) -> list[list]:
    """One part per worker, of the size worksteal's first cut gives it. The SLOW tests go to the busy
    workers (one per core), longest first, each to the part with the least so far; with a `spare`
    worker, the WAITS tests go to it and its part is filled first with the tests that look light (no
    folder to write, no trained run to share: it runs at a low priority and must never build a
    shared run the busy workers wait for); without, WAITS count as SLOW. The short tests fill each
    part to its share. A selection of a few tests with more long ones than the busy parts' shares
    (`-k`) overflows them, and worksteal's cut, by count, then hands some long tests to the spare
    worker: each test still runs once."""
    slow_table = SLOW if spare else {**SLOW, **WAITS}
    slow = sorted((i for i in items if _seconds(i, slow_table)), key=lambda i: -_seconds(i, slow_table))
    waits = [i for i in items if spare and _seconds(i, WAITS)]
    rest = [i for i in items if not _seconds(i, {**SLOW, **WAITS})]  # neither long nor waiting
    parts, load = [[] for _ in range(workers)], [0] * workers
    for item in slow:
        k = load.index(min(load[:busy]))
        parts[k].append(item)
        load[k] += _seconds(item, slow_table)
    for k, item in enumerate(waits):
        parts[busy + k % (workers - busy)].append(item)
    sizes = []  # worker k's share as worksteal cuts the collection: 1/(n - k) of what is left
    for k in range(workers):
        sizes.append((len(items) - sum(sizes)) // (workers - k))
    light = [i for i in rest if spare and not HEAVY_FIXTURES & set(i.fixturenames)]
    for k in range(busy, workers):
        take = {id(i) for i in light[: max(0, sizes[k] - len(parts[k]))]}
        parts[k] += [i for i in light if id(i) in take]
        light = [i for i in light if id(i) not in take]
        rest = [i for i in rest if id(i) not in take]
    for k in range(workers):
        fill = len(rest) if k == workers - 1 else max(0, sizes[k] - len(parts[k]))
        parts[k] += rest[:fill]
        rest = rest[fill:]
    return parts


#: tests between two full collections of what gc.freeze() set aside (below)
GC_ROUND = 100
_tests_since_collected = [0]


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    """Before each test, what the process holds so far (torch, Hydra, matplotlib and the earlier
    tests' objects) is set aside from the garbage collector's generations (gc.freeze), so that
    the test's own collections no longer walk it: measured on six of the suite's files, the time in
    the collector fell from 11.4 s to 5.0 s over two runs. Every GC_ROUND tests the frozen objects
    are handed back and collected once, so cycles the tests left behind are freed, not kept longer
    than that (a worker's peak memory in two whole runs: 0.8-1.2 GB)."""
    import gc

    _tests_since_collected[0] += 1
    if _tests_since_collected[0] >= GC_ROUND:
        _tests_since_collected[0] = 0
        gc.unfreeze()
        gc.collect()
    gc.freeze()
