"""The docs site: every link resolves to a tracked file, the configuration reference is the schema's,
and every example of the Extending page runs as written."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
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


def test_the_extending_page_has_its_five_examples():
    assert len(examples()) == 5


@pytest.mark.parametrize("index", range(5), ids=["robot", "task", "dqn_option", "algorithm", "network"])
def test_each_extending_example_runs_as_written(index, tmp_path, monkeypatch, capsys):
    """Each example as a script, `python example.py` from an empty folder: run as __main__ (so its
    `__main__.Name` targets resolve to it), in a namespace of its own, so that anything it uses and
    does not import fails, but in this process, without a new interpreter's seconds of imports. The
    loggers and signal handlers a training sets are put back afterwards."""
    import faulthandler
    import runpy
    import signal

    from hydra_utils import _logging_put_back

    script = tmp_path / "example.py"
    script.write_text(examples()[index])
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", [str(script)])
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    capsys.readouterr()
    # a hung example prints its stack and ends its worker, as the subprocess's timeout did
    faulthandler.dump_traceback_later(300, exit=True, file=sys.__stderr__)
    with _logging_put_back():
        try:
            runpy.run_path(str(script), run_name="__main__")
        finally:
            faulthandler.cancel_dump_traceback_later()
            for s, handler in handlers.items():
                signal.signal(s, handler)
    assert capsys.readouterr().out.strip(), "an example prints what it did"


def test_a_network_of_your_own_from_the_command_line_as_the_page_shows(
    tmp_path, monkeypatch, capsys, forget_mynet
):
    """The network section's two commands as written, from a folder holding `mynet.py` (the
    example's function and its import): the training through its main() in this process, from that
    folder on sys.path as `python -m` puts it; evaluate scores the run it wrote."""
    from hydra_utils import train_in_process

    from snake_dqn.apps.evaluate import main as evaluate_main

    text = (DOCS / "extending.md").read_text()
    block = text.split("<!-- network-command-line -->", 1)[1].split("```bash\n", 1)[1].split("```", 1)[0]
    train_line, evaluate_line = block.strip().splitlines()
    function = re.search(r"^def wide_tanh\(.*?(?=\n\n)", examples()[4], re.S | re.M).group(0)
    (tmp_path / "mynet.py").write_text("from torch import nn\n\n\n" + function + "\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    train_args = train_line.split()[3:]
    assert train_line.split()[:3] == ["python", "-m", "snake_dqn.train"]
    code, _, err = train_in_process(monkeypatch, capsys, *train_args, cwd=tmp_path)
    assert code == 0, err
    assert evaluate_line.split()[:3] == ["python", "-m", "snake_dqn.evaluate"]
    evaluate_main(evaluate_line.split()[3:])
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["iteration"] == 100 and np.isfinite(out["fraction_of_optimal"])


@pytest.mark.slow
@pytest.mark.parametrize("index", range(5), ids=["robot", "task", "dqn_option", "algorithm", "network"])
def test_each_extending_example_runs_in_a_fresh_interpreter(index, tmp_path):
    """The same scripts as `python example.py` in a process of their own (`make test-slow`): an
    example that leans on a module the test process happens to have loaded fails here."""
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
def test_a_pages_generated_tables_are_its_snapshots(script, snapshot, page, monkeypatch, capsys):
    # the tables a script builds from a snapshot's CSVs appear on the page line for line; the script
    # run as its command line would run it (as __main__, on sys.argv), in this process
    import runpy

    path = ROOT / "experiments" / f"{script}.py"
    monkeypatch.setattr(sys, "argv", [str(path), str(DOCS / "results" / snapshot)])
    capsys.readouterr()
    runpy.run_path(str(path), run_name="__main__")
    lines = [line for line in capsys.readouterr().out.splitlines() if line.strip()]
    text = (DOCS / page).read_text()
    missing = [line for line in lines if line not in text]
    assert lines and not missing, f"{page} lacks ({script}.py): {missing[:2]}"


# --- lists that mirror the code: each is tested against it ------------------------------------

CONF = ROOT / "conf"


def table_rows(page: str, marker: str) -> list[list[str]]:
    """The cells of the markdown table right after `<!-- marker -->` on a docs page."""
    text = (DOCS / page).read_text().split(f"<!-- {marker} -->\n", 1)[1]
    rows = []
    for line in text.splitlines()[2:]:
        if not line.startswith("|"):
            break
        rows.append([cell.strip() for cell in line.strip("|").split("|")])
    return rows


def choices(group: str) -> set[str]:
    return {p.stem for p in (CONF / group).glob("*.yaml")}


def sweep_jobs(name: str) -> int:
    """The number of jobs of conf/experiment/NAME.yaml: the product of its sweeper's value lists,
    following a default on another experiment (table1_tuned on table1); 1 without a sweep."""
    import yaml

    spec = yaml.safe_load((CONF / "experiment" / f"{name}.yaml").read_text())
    params = ((spec.get("hydra") or {}).get("sweeper") or {}).get("params")
    if params is None:
        parents = [d for d in spec.get("defaults", []) if isinstance(d, str) and d in choices("experiment")]
        return sweep_jobs(parents[0]) if parents else 1
    jobs = 1
    for values in params.values():
        jobs *= len(str(values).split(","))
    return jobs


def test_the_sweeps_page_lists_every_experiment_with_its_jobs_and_make_target():
    rows = table_rows("sweeps.md", "experiments")
    listed = {row[0].strip("`"): row for row in rows}
    assert set(listed) == choices("experiment"), "docs/sweeps.md's experiments are conf/experiment/'s"
    targets = make_targets()
    for name, (_, purpose, jobs, target) in listed.items():
        assert purpose, f"{name}: say what it is for"
        assert int(jobs) == sweep_jobs(name), f"{name}: {jobs} jobs on the page, {sweep_jobs(name)} in conf"
        assert target.strip("`") in targets, f"{name}: {target} is not a make target"


@pytest.mark.parametrize("group", ["pair", "ready", "released", "efficiency", "latency"])
def test_the_configuration_page_lists_every_choice_of_a_group(group):
    rows = table_rows("configuring.md", f"group: {group}")
    listed = [row[0].strip("`") for row in rows]
    assert all(item.startswith(f"+{group}=") for item in listed), listed
    assert sorted(item.split("=", 1)[1] for item in listed) == sorted(choices(group))
    assert all(len(row) > 1 and all(row[1:]) for row in rows), f"+{group}: say what each choice is for"


def make_targets() -> set[str]:
    """The targets of the Makefile that carry a `## ` help comment (what `make help` lists)."""
    text = (ROOT / "Makefile").read_text()
    return set(re.findall(r"^([a-zA-Z0-9_-]+):.*## ", text, re.M))


def test_the_make_page_lists_every_target():
    text = (DOCS / "make.md").read_text()
    listed = set(re.findall(r"^\| `make ([a-zA-Z0-9_-]+)` \|", text, re.M))
    assert listed == make_targets(), "docs/make.md's rows are the Makefile's `## ` targets"


# --- guide and reference pages carry no history; results keep it in one block at the end -------


def commit_hashes(text: str) -> list[str]:
    """The hex words of 7-12 characters in `text` that name a commit of this repository."""
    found = []
    for word in sorted(set(re.findall(r"\b[0-9a-f]{7,12}\b", text))):
        done = subprocess.run(["git", "cat-file", "-e", f"{word}^{{commit}}"], cwd=ROOT, capture_output=True)
        if done.returncode == 0:
            found.append(word)
    return found


@pytest.mark.parametrize("page", sorted(p.name for p in DOCS.glob("*.md")))
def test_no_commit_hash_before_a_pages_last_section(page):
    # a results page keeps its provenance (command, commit, machine, wall time) in a final section
    lines = (DOCS / page).read_text().splitlines()
    headings = [i for i, line in enumerate(lines) if line.startswith("## ")]
    body = "\n".join(lines[: headings[-1]] if headings else lines)
    assert not commit_hashes(body), f"{page}: move {commit_hashes(body)} to its final ## Provenance"


GUIDE = ["index.md", "first_results.md", "training.md", "configuring.md", "sweeps.md", "evaluation.md",
         "environments.md", "extending.md", "configuration.md", "api.md", "layers.md", "make.md"]  # fmt: skip


@pytest.mark.parametrize("page", GUIDE)
def test_a_guide_or_reference_page_carries_no_history(page):
    text = (DOCS / page).read_text()
    assert not commit_hashes(text), f"{page} names commits {commit_hashes(text)}"
    assert not re.search(r"\bissue \d+|#\d+\b", text, re.I), f"{page} names an issue"
    loads = (
        r"beside (another|other|a second) sweep|other (work|sweeps) on the cores|this machine's|\(\d+ s here"
    )
    assert not re.search(loads, text), f"{page} reports a machine load"


def test_the_nav_has_the_four_sections_and_every_page():
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    Loader.add_multi_constructor("", lambda loader, suffix, node: None)  # mkdocs' !!python tags
    nav = yaml.load((ROOT / "mkdocs.yml").read_text(), Loader=Loader)["nav"]
    assert [next(iter(section)) for section in nav] == [
        "Getting started",
        "User guide",
        "Results",
        "Reference",
    ]

    def pages(node) -> list[str]:
        if isinstance(node, str):
            return [node]
        if isinstance(node, dict):
            return [p for value in node.values() for p in pages(value)]
        return [p for item in node for p in pages(item)]

    assert sorted(pages(nav)) == sorted(p.name for p in DOCS.glob("*.md"))


# --- the API page: every entry has a docstring, the public API Google-style sections -----------

#: The public API whose entries must show a parameter table: `Args:` naming every parameter, and
#: `Returns:` for a function that returns something.
GOOGLE_STYLE = {
    "snake_dqn.run.train.train",
    "snake_dqn.run.checkpoint.load_policy",
    "snake_dqn.run.checkpoint.Policy",
    "snake_dqn.run.interrupt.RunInterrupted",
    "snake_dqn.run.evaluation.evaluate_run",
    "snake_dqn.run.config.compose_train_config",
    "snake_dqn.run.config.validate",
    "snake_dqn.dqn.engines.make_agent",
    "snake_dqn.dqn.network.QNetwork",
    "snake_dqn.envs.SnakeEnv",
    "snake_dqn.envs.SnakeVectorEnv",
    "snake_dqn.networks.layernorm_mlp",
    "snake_dqn.networks.per_action_mlp",
}


def api_entries() -> list[str]:
    return re.findall(r"^::: ([\w.]+)$", (DOCS / "api.md").read_text(), re.M)


def resolve(path: str):
    import importlib

    module, _, name = path.rpartition(".")
    return getattr(importlib.import_module(module), name)


@pytest.mark.parametrize("entry", api_entries())
def test_every_api_entry_has_a_docstring(entry):
    import inspect

    assert inspect.getdoc(resolve(entry)), f"{entry} has an empty entry on docs/api.md"


@pytest.mark.parametrize("entry", sorted(GOOGLE_STYLE))
def test_the_public_api_has_google_style_args_and_returns(entry):
    import inspect

    assert entry in api_entries(), f"{entry} is not on docs/api.md"
    obj = resolve(entry)
    doc = inspect.getdoc(obj)
    signature = inspect.signature(obj.__init__ if inspect.isclass(obj) else obj)
    names = [n for n in signature.parameters if n != "self"]
    if names:
        assert "\nArgs:\n" in doc, f"{entry}: no Args section"
        args = doc.split("\nArgs:\n", 1)[1]
        for name in names:
            kind = signature.parameters[name].kind
            shown = {inspect.Parameter.VAR_KEYWORD: f"**{name}", inspect.Parameter.VAR_POSITIONAL: f"*{name}"}
            assert re.search(rf"^\s+{re.escape(shown.get(kind, name))}:", args, re.M), (
                f"{entry}: {name} not in Args"
            )
    if not inspect.isclass(obj) and signature.return_annotation not in (
        None,
        "None",
        inspect.Signature.empty,
    ):
        assert "\nReturns:\n" in doc, f"{entry}: no Returns section"
