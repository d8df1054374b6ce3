"""The README's promises that a test can hold it to: its links resolve to tracked files."""

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_relative_link_and_image_in_the_readme_is_a_tracked_file():
    text = (ROOT / "README.md").read_text()
    targets = {m.split("#")[0] for m in re.findall(r"\]\(([^)\s]+)\)", text)}
    relative = sorted(
        t for t in targets if t and not re.match(r"^[a-z]+://", t) and not t.startswith("mailto:")
    )
    assert relative, "the README links nothing?"
    tracked = set(
        subprocess.run(
            ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True
        ).stdout.split()
    )
    missing = [
        t
        for t in relative
        if t not in tracked and not any(f.startswith(t.rstrip("/") + "/") for f in tracked)
    ]
    assert not missing, f"README links files git does not track: {missing}"
