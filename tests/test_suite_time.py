"""experiments/suite_time.py (make suite-time): its bad inputs, refused in one line before any clone is
made. Its measurement itself (a fresh clone's make install and make test) takes minutes and is run by
hand, not here."""

import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "experiments" / "suite_time.py"


def clones() -> set[str]:
    return {p.name for p in Path(tempfile.gettempdir()).glob("snake_dqn_suite_time_*")}


@pytest.mark.parametrize(
    "args, message",
    [
        (["--commit", "no-such-commit"], "suite_time: --commit='no-such-commit' is not a commit of"),
        (["--runs", "0"], "suite_time: --runs=0 is invalid: must be >= 1"),
        (
            ["--out", "/no/such/folder/t.jsonl"],
            "suite_time: --out='/no/such/folder/t.jsonl': its folder does",
        ),
    ],
)
def test_a_bad_input_is_one_line_and_no_clone_is_made(args, message):
    before = clones()
    done = subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True)
    assert done.returncode == 1
    assert done.stderr.strip().splitlines() == [done.stderr.strip()] and message in done.stderr
    assert clones() == before
