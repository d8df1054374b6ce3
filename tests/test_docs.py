"""The docs site: every link resolves to a tracked file, the configuration reference is the schema's,
and every example of the Extending page runs as written."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from snake_dqn.run.config import configuration_reference

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def tracked() -> set[str]:
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def links(path: Path) -> list[str]:
    """The relative links and images of a markdown file, resolved against the repository."""
    targets = {m.split("#")[0] for m in re.findall(r"\]\(([^)\s]+)\)", path.read_text())}
    relative = [t for t in targets if t and not re.match(r"^[a-z]+://", t) and not t.startswith("mailto:")]
    return sorted(str((path.parent / t).resolve().relative_to(ROOT)) for t in relative)


@pytest.mark.parametrize(
    "page", ["README.md", "CHANGELOG.md", *sorted(str(p.relative_to(ROOT)) for p in DOCS.glob("*.md"))]
)
def test_every_link_and_image_of_a_page_is_a_tracked_file(page):
    files = tracked()
    assert page in files, f"{page} is not tracked"
    missing = [
        t for t in links(ROOT / page) if t not in files and not any(f.startswith(t + "/") for f in files)
    ]
    assert not missing, f"{page} links files git does not track: {missing}"


def test_the_readme_is_a_front_page():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 200
    for page in ("docs/learning.md", "docs/extending.md", "docs/configuration.md", "CHANGELOG.md"):
        assert f"]({page})" in text


def test_the_configuration_reference_is_the_schemas():
    # regenerate with: python -m snake_dqn.run.config > docs/configuration.md
    assert (DOCS / "configuration.md").read_text() == configuration_reference()
    assert "| `agent.lr` | `float` | `0.0002` |" in configuration_reference()


def examples() -> list[str]:
    return re.findall(r"```python\n(.*?)```", (DOCS / "extending.md").read_text(), re.S)


def test_the_extending_page_has_its_four_examples():
    assert len(examples()) == 4


@pytest.mark.parametrize("index", range(4), ids=["robot", "task", "dqn_option", "network"])
def test_each_extending_example_runs_as_written(index, tmp_path):
    script = tmp_path / "example.py"
    script.write_text(examples()[index])
    done = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.strip(), "an example prints what it did"


def test_every_page_shows_its_snapshots_tables():
    # a table under a `<!-- table: results/...md#Heading -->` marker is the snapshot's (sync_docs.py)
    sys.path.insert(0, str(ROOT / "experiments"))
    import sync_docs

    marked = [p for p in DOCS.glob("*.md") if "<!-- table: " in p.read_text()]
    assert len(marked) >= 2
    for page in marked:
        assert sync_docs.synced(page) == page.read_text(), f"{page.name}: python experiments/sync_docs.py"


@pytest.mark.parametrize(
    ("script", "snapshot", "page"),
    [("ablation_tables", "ablation", "learning.md"), ("robustness_tables", "robustness", "robustness.md")],
)
def test_a_pages_generated_tables_are_its_snapshots(script, snapshot, page):
    # the tables a script builds from a snapshot's CSVs appear on the page line for line
    done = subprocess.run(
        [sys.executable, str(ROOT / "experiments" / f"{script}.py"), str(DOCS / "results" / snapshot)],
        capture_output=True,
        text=True,
        check=True,
    )
    lines = [line for line in done.stdout.splitlines() if line.strip()]
    text = (DOCS / page).read_text()
    missing = [line for line in lines if line not in text]
    assert lines and not missing, f"{page} lacks ({script}.py): {missing[:2]}"
