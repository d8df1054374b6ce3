"""`make test-cluster` as part of the suite: a real one-node SLURM on this machine, a two-job sweep
through hydra/launcher=slurm (sbatch via hydra-submitit-launcher), its checks and its report.

It needs root and either SLURM and munge installed or apt-get to install them; elsewhere it is
skipped with the reason. About 30 s here."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HAVE_SLURM = all(shutil.which(tool) for tool in ("slurmctld", "slurmd", "munged"))

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux") or os.geteuid() != 0 or not (HAVE_SLURM or shutil.which("apt-get")),
    reason="a one-node SLURM needs Linux, root, and slurm-wlm/munge or apt-get",
)


def test_a_two_job_sweep_runs_through_a_real_slurm(tmp_path):
    env = {
        **os.environ,
        "PYTHON": sys.executable,
        "SLURM_ONE_NODE_DIR": str(tmp_path / "slurm"),
        "TEST_CLUSTER_OUT": str(tmp_path / "out"),
    }
    done = subprocess.run(
        [str(ROOT / "experiments" / "test_cluster.sh")],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert done.stdout.count(": COMPLETED") == 2
    assert "test-cluster passed" in done.stdout
    # The daemons it started are stopped again.
    assert "stopped slurmctld" in done.stdout and "stopped slurmd" in done.stdout
    for name in ("slurmd", "slurmctld"):
        assert not (tmp_path / "slurm" / f"{name}.started").exists()
    study = (tmp_path / "out" / "sweep.md").read_text()
    assert "wheeled-forward" in study and "swimmer-forward" in study
