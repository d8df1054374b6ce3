"""The README's quickstart runs as written (its links: tests/test_docs.py)."""

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def quickstart_lines() -> list[str]:
    """The README's quickstart: the bash block after its `<!-- quickstart -->` marker."""
    text = (ROOT / "README.md").read_text()
    block = text.split("<!-- quickstart -->", 1)[1].split("```bash\n", 1)[1].split("```", 1)[0]
    return [line for line in block.splitlines() if line.strip()]


def test_the_readme_quickstart_runs_as_written_in_a_fresh_shell(tmp_path):
    """Each line as the README shows it, in one bash started without the venv on its PATH, from a
    folder laid out as the clone (its .venv); the outputs land in that folder, not the repository."""
    import os
    import sys

    lines = quickstart_lines()
    assert lines[0].startswith("source .venv/bin/activate")
    assert any("+experiment=reliable +pair=" in line for line in lines)
    venv = Path(sys.executable).parent.parent
    (tmp_path / ".venv").symlink_to(venv)
    path = ":".join(p for p in os.environ["PATH"].split(":") if not p.startswith(str(venv)))
    env = {"PATH": path, "HOME": os.environ.get("HOME", "/root"), "MPLBACKEND": "Agg"}
    env["SNAKE_DQN_CACHE"] = os.environ["SNAKE_DQN_CACHE"]  # the session's (conftest), not the user's
    script = "set -euo pipefail\n" + "\n".join(lines) + "\n"
    done = subprocess.run(
        ["bash", "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    assert (tmp_path / "outputs" / "my-run" / "metrics.json").is_file()
    # evaluate says where it wrote, and that folder holds the gait and the animation
    wrote = "outputs in outputs/my-run/eval_200s (gait.png, metrics.json, rollout.csv, rollout.gif"
    assert wrote in done.stderr
    assert (tmp_path / "outputs" / "reliable" / "wheeled-forward" / "seed_107" / "metrics.json").is_file()
