"""experiments/suite_time.py (make suite-time): its bad inputs, refused in one line before any folder
is made. Its measurement itself (a fresh clone's make install and make test) takes minutes and is run
by hand, not here."""

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "experiments" / "suite_time.py"
sys.path.insert(0, str(SCRIPT.parent))
import suite_time  # noqa: E402

BAD = [
    (["--commit", "no-such-commit"], "suite_time: --commit='no-such-commit' is not a commit of"),
    (["--runs", "0"], "suite_time: --runs=0 is invalid: must be >= 1"),
    (["--out", "/no/such/folder/t.jsonl"], "--out='/no/such/folder/t.jsonl': need a file in an existing"),
    (["--out", "/"], "suite_time: --out='/': need a file in an existing folder"),
    (["--baseline", "HEAD"], "suite_time: --baseline='HEAD' is --commit='HEAD': nothing to compare"),
    (["--baseline", "no-such"], "suite_time: --baseline='no-such' is not a commit of"),
]


@pytest.mark.parametrize("args, message", BAD)
def test_a_bad_input_is_refused_before_any_folder_is_made(args, message, monkeypatch):
    def no_folder(*args, **kwargs):
        raise AssertionError("a folder was made for a bad input")

    monkeypatch.setattr(suite_time.tempfile, "mkdtemp", no_folder)
    with pytest.raises(SystemExit) as stop:
        suite_time.main(args)
    assert message in str(stop.value)


def test_the_command_says_it_in_one_line_with_exit_1():
    done = subprocess.run([sys.executable, str(SCRIPT), *BAD[0][0]], capture_output=True, text=True)
    assert done.returncode == 1 and len(done.stderr.strip().splitlines()) == 1
    assert BAD[0][1] in done.stderr
