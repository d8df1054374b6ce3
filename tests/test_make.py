"""The Makefile's studies never delete a folder: a study's sweep continues what an earlier run of
its target left (resume=true), and a folder is removed only by its owner."""

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_no_target_deletes_a_results_folder():
    recipes = (ROOT / "Makefile").read_text()
    assert not re.search(r"rm -rf?\s+[^\n]*results", recipes)


def test_every_study_sweep_continues_its_folder():
    """Each `snake_dqn.train` line of a study target passes the continue call for its folder."""
    lines = [
        line
        for line in (ROOT / "Makefile").read_text().splitlines()
        if "-m snake_dqn.train +experiment=" in line or "-m snake_dqn.train -m +experiment=" in line
    ]
    assert lines
    for line in lines:
        assert "$(call continue,results/" in line, line


def continue_args(cwd: Path) -> subprocess.CompletedProcess:
    probe = "probe: ; @echo args: $(call continue,results/x/runs)"
    return subprocess.run(
        ["make", "-s", "-f", str(ROOT / "Makefile"), "--eval", probe, "probe"],
        cwd=cwd,
        capture_output=True,
        text=True,
        check=True,
    )


def test_the_continue_call_adds_resume_only_where_the_folder_is(tmp_path):
    fresh = continue_args(tmp_path)
    assert fresh.stdout.strip() == "args:" and fresh.stderr == ""
    (tmp_path / "results" / "x" / "runs").mkdir(parents=True)
    again = continue_args(tmp_path)
    assert again.stdout.strip() == "args: resume=true"
    assert "continuing results/x/runs (remove it to start afresh)" in again.stderr
