"""A training run's memory: the large libraries are imported where they are used, not with the
package. numba only where the fast engine runs, matplotlib only where a figure is drawn, scipy's
sparse solver only where the yardstick is solved (not when it comes from the disk cache). The
memory itself is measured by `make bench` (experiments/bench.py), not here."""

import json
import subprocess
import sys

import scipy

from snake_dqn.common import disk_cache

#: what importing the training app (python -m snake_dqn.train) must leave unloaded
LAZY = ("numba", "llvmlite", "matplotlib", "scipy.sparse", "scipy.linalg")


def test_importing_the_training_app_loads_no_numba_matplotlib_or_scipy_solver():
    probe = (
        "import json, sys; import snake_dqn.train, snake_dqn.run.harness, snake_dqn.analysis.oracle; "
        f"print(json.dumps([m for m in {list(LAZY)!r} if m in sys.modules]))"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert json.loads(done.stdout.strip().splitlines()[-1]) == []


def test_the_cache_key_names_scipys_version_as_before():
    """Read from the package metadata now (no import): the same text as scipy.__version__, so the
    entries stored before stay valid."""
    disk_cache._platform.cache_clear()
    assert f" scipy {scipy.__version__} " in disk_cache._platform()


def test_the_commands_answer_a_bad_input_before_torch_loads():
    """python -m snake_dqn.train, snake_dqn.evaluate and snake_dqn.apps.goal_nav: their modules import
    no torch, and a bad input is refused with torch still unloaded (the learner and the rollout load
    once a job runs)."""
    probe = (
        "import sys\n"
        "import snake_dqn.train, snake_dqn.evaluate, snake_dqn.apps.goal_nav\n"
        "assert 'torch' not in sys.modules, 'imported with the commands'\n"
        "from snake_dqn.apps import evaluate, goal_nav, train\n"
        "bad = ((train.main, ['agent.gamma=1']), (evaluate.main, ['run_dir=.', 'duration=-1']),\n"
        "       (goal_nav.main, ['robot=wheeled', 'out=.', 'goal_features=polar']))\n"
        "for main, argv in bad:\n"
        "    sys.argv = ['x', *argv]\n"
        "    try:\n"
        "        main(argv) if main is not train.main else main()\n"
        "    except SystemExit as stop:\n"
        "        assert stop.code == 1, stop.code\n"
        "    assert 'torch' not in sys.modules, argv\n"
        "print('torch not loaded')\n"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert done.returncode == 0 and "torch not loaded" in done.stdout, done.stderr[-2000:]
    assert "error: agent.gamma=1.0 is invalid" in done.stderr and "run_dir='.' holds no" in done.stderr
    assert "error: goal_features='polar' is invalid" in done.stderr
