"""The package's shape: every file of conf/ composes, no import cycle, no function over a screen."""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest
from hydra_utils import compose_train
from omegaconf import OmegaConf

from snake_dqn.run.config import validate

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "experiments"))
import import_graph  # noqa: E402

CONF = REPO / "conf"
#: what each group's files are composed with (a variant or a pair on its own robot and task)
GROUPS = {
    "variant": lambda name: [f"+variant={name}"],
    "pair": lambda name: [f"+pair={name}"],
    "ready": lambda name: [f"+ready={name}"],
    "released": lambda name: [f"+released={name}"],
    "experiment": lambda name: [f"+experiment={name}"],
    "robot": lambda name: [f"robot={name}"],
    "task": lambda name: [f"task={name}"],
    "latency": lambda name: ["+pair=swimmer-forward", f"+latency={name}"],
    "efficiency": lambda name: ["+pair=wheeled-forward", f"+efficiency={name}"],
}
FILES = [(group, path.stem) for group in GROUPS for path in sorted((CONF / group).glob("*.yaml"))]


@pytest.mark.parametrize(("group", "name"), FILES, ids=[f"{g}/{n}" for g, n in FILES])
def test_every_conf_file_composes_and_validates(group, name):
    cfg = compose_train(GROUPS[group](name))
    validate(cfg)
    if group in ("pair", "ready", "released"):  # a pair is its robot and task
        robot, task = name.split("-", 1)
        assert (cfg.robot.name, cfg.task.name) == (robot, task)
    if group in ("latency", "efficiency"):  # on top of a pair: the file's own tag names the row
        assert cfg.tag == OmegaConf.load(CONF / group / f"{name}.yaml").tag


TORQUE = sorted(p.stem for p in (CONF / "swimmer_v5").glob("*.yaml"))


@pytest.mark.parametrize("name", TORQUE)
def test_every_swimmer_v5_torque_config_composes_and_validates(name):
    """conf/swimmer_v5/ is not a group of the train config: experiments/swimmer_v5.py reads each file
    (its `base:` first, when it names one) and composes its overrides onto the train config, which
    must validate."""
    import swimmer_v5

    raw = OmegaConf.to_container(OmegaConf.load(CONF / "swimmer_v5" / f"{name}.yaml"))
    assert set(raw) <= {"base", "bins", "repeat", "env_steps", "previous_action", "overrides"}
    c = swimmer_v5.torque_config(name)
    assert set(c) == {"bins", "repeat", "env_steps", "previous_action", "overrides"}
    assert c["env_steps"] <= 1_000_000 and 1000 % c["repeat"] == 0
    validate(
        compose_train(
            [*c["overrides"], "agent.episodes=2", f"agent.iterations_per_episode={1000 // c['repeat']}"]
        )
    )


def test_a_swimmer_v5_config_on_a_base_is_the_base_with_its_own_keys_and_overrides_after(
    tmp_path, monkeypatch
):
    """`base: OTHER`: OTHER's keys unless the file gives them, OTHER's overrides then its own (the
    later override of a key wins when composed); a base that is not a file is refused by its name."""
    import swimmer_v5

    (tmp_path / "a.yaml").write_text(
        "bins: 3\nrepeat: 4\nenv_steps: 1000\noverrides: [agent.lr=0.1, agent.gamma=0.9]\n"
    )
    (tmp_path / "b.yaml").write_text("base: a\nrepeat: 2\noverrides: [agent.lr=0.2]\n")
    (tmp_path / "c.yaml").write_text("base: b\n")
    (tmp_path / "d.yaml").write_text("base: nope\n")
    monkeypatch.setattr(swimmer_v5, "TORQUE_CONFIGS", tmp_path)
    b = swimmer_v5.torque_config("b")
    assert b == {
        "previous_action": False,
        "bins": 3,
        "repeat": 2,
        "env_steps": 1000,
        "overrides": ["agent.lr=0.1", "agent.gamma=0.9", "agent.lr=0.2"],
    }
    assert swimmer_v5.torque_config("c") == b
    assert compose_train(b["overrides"]).agent.lr == 0.2
    with pytest.raises(SystemExit, match=r"swimmer_v5 config='nope' \(the base of d.yaml\)"):
        swimmer_v5.torque_config("d")
    bad = {
        "e": ("base: f\n", "swimmer_v5 config='e': its bases lead back to it (e -> f -> e)"),
        "f": ("base: e\n", None),
        "g": ("base: a\nrepaet: 2\n", "conf/swimmer_v5/g.yaml: unknown key 'repaet'"),
        "h": ("base: a\nrepeat: 3\n", "conf/swimmer_v5/h.yaml: repeat=3: need a divisor of 1000"),
        "i": (
            "base: a\nprevious_action: yes please\n",
            "conf/swimmer_v5/i.yaml: previous_action='yes please'",
        ),
        "j": (
            "base: a\noverrides: agent.lr=1\n",
            "conf/swimmer_v5/j.yaml: overrides='agent.lr=1': need a list",
        ),
        "k": ("bins: 3\nrepeat: 4\n", "conf/swimmer_v5/k.yaml: no env_steps (nor in its bases)"),
        "l": ("base: a\nrepeat: true\n", "conf/swimmer_v5/l.yaml: repeat=True: need a divisor of 1000"),
        "m": ("base: a\noverrides: [5]\n", "conf/swimmer_v5/m.yaml: overrides=[5]: need a list"),
        "n": ("base: null\n", "conf/swimmer_v5/n.yaml: base=None: need the name of a config"),
    }
    for name, (text, _) in bad.items():
        (tmp_path / f"{name}.yaml").write_text(text)
    for name, (_, message) in bad.items():
        if message:
            with pytest.raises(SystemExit) as refused:
                swimmer_v5.torque_config(name)
            assert message in str(refused.value.code)


def test_every_conf_file_is_in_the_test():
    groups = {p.parent.name for p in CONF.glob("*/*.yaml")} - {"launcher", "agent", "swimmer_v5"}
    assert groups == set(GROUPS)
    assert len(FILES) == sum(1 for g in GROUPS for _ in (CONF / g).glob("*.yaml")) > 60


def test_no_function_is_longer_than_a_screen():
    long = []
    for path in sorted((REPO / "snake_dqn").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > 60:
                    long.append(f"{path.relative_to(REPO)}:{node.lineno} {node.name} ({lines} lines)")
    assert long == []


def test_the_import_graph_has_no_cycle_and_would_show_one():
    edges = import_graph.graph()
    assert len(edges) > 60 and "snake_dqn.run.train" in edges
    assert "snake_dqn.dqn.agent" in edges["snake_dqn.run.learner"] or edges["snake_dqn.run.learner"]
    assert import_graph.cycles(edges) == []
    # the same search on a graph with a deferred-import cycle a -> b -> c -> a, and a tail d -> a
    toy = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert import_graph.cycles(toy) == [["a", "b", "c"]]


def test_the_graph_reads_imports_inside_functions(tmp_path, monkeypatch):
    package = tmp_path / "snake_dqn"
    (package / "low").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "low" / "__init__.py").write_text("")
    (package / "low" / "a.py").write_text("def f():\n    from ..high import b\n")
    (package / "high.py").write_text("from .low import a\n")
    monkeypatch.setattr(import_graph, "PACKAGE", package)
    edges = import_graph.graph()
    assert edges["snake_dqn.low.a"] == {"snake_dqn.high"}
    assert import_graph.cycles(edges) == [["snake_dqn.high", "snake_dqn.low.a"]]


def test_conf_repeats_the_papers_constants_exactly():
    import math

    from omegaconf import OmegaConf

    from snake_dqn.common import paper

    agent = OmegaConf.load(CONF / "agent" / "dqn.yaml")
    for key, value in paper.TABLE1.items():
        assert math.isclose(agent[key], value, rel_tol=1e-15), key
    assert list(agent.hidden) == list(paper.HIDDEN)
    for robot, seconds in paper.T_INTERVAL.items():
        cfg = OmegaConf.load(CONF / "robot" / f"{robot}.yaml")
        assert (cfg.t_interval, cfg.link_length) == (seconds, paper.LINK_LENGTH[robot])
    for task, seconds in paper.EVAL_DURATION.items():
        cfg = OmegaConf.load(CONF / "task" / f"{task}.yaml")
        assert cfg.eval_duration == seconds
        assert {k: cfg[k] for k in paper.REWARD_WEIGHTS} == paper.REWARD_WEIGHTS
    cfg = compose_train(["robot=wheeled", "task=rotate_left"])  # and the composed defaults are the paper's
    assert cfg.agent.lr == paper.TABLE1["lr"] and cfg.robot.t_interval == paper.T_INTERVAL["wheeled"]


def test_conf_readme_names_every_variant_in_a_family():
    text = (CONF / "README.md").read_text()
    named = set(re.findall(r"`([a-z0-9_.-]+)`", text))
    variants = {p.stem for p in (CONF / "variant").glob("*.yaml")}
    assert variants <= named, f"conf/README.md does not name {sorted(variants - named)}"


def _tool(name: str) -> str:
    """A console script of the environment this suite runs in (`make install` puts them in
    .venv/bin), else the one on PATH; one line if there is none."""
    import shutil
    import sysconfig

    found = Path(sysconfig.get_path("scripts")) / name
    path = str(found) if found.is_file() else shutil.which(name)
    if path is None:
        pytest.fail(f"{name} not found beside {sys.executable} or on PATH: run make install", pytrace=False)
    return path


def test_the_layer_contracts_hold():
    """import-linter's contracts of pyproject.toml ([tool.importlinter]): each layer imports only
    those below it. Its own report is the failure message."""
    import subprocess

    done = subprocess.run([_tool("lint-imports")], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    assert "0 broken" in done.stdout, done.stdout[-4000:]


def test_the_docs_site_builds_without_a_warning(tmp_path):
    """`mkdocs build --strict` (what `make docs` runs), into this test's own folder: a broken link,
    a missing page of the nav or an API page that cannot be rendered is a warning, and fails it."""
    import os
    import subprocess

    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    command = [_tool("mkdocs"), "build", "--strict", "--site-dir", str(tmp_path / "site")]
    done = subprocess.run(command, cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-4000:]
    assert (tmp_path / "site" / "index.html").is_file()
