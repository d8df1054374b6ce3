"""The authors'-runner study's own code: the patch it applies, the driver's input checks, reading the
runner's rollout, and scoring a real released_code run beside runner seeds (no TensorFlow here)."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "experiments"))
sys.path.insert(0, str(REPO / "experiments" / "authors_runner"))
import authors_runner_table  # noqa: E402
import run_seed  # noqa: E402

PATCH = REPO / "experiments" / "authors_runner" / "deeprobots_6402b0b.patch"


def test_the_patch_changes_only_imports_the_backend_and_the_batched_predicts():
    text = PATCH.read_text()
    files = {line.split(" b/")[1] for line in text.splitlines() if line.startswith("diff --git")}
    assert files == {"DQN/DQN_agent.py", "Robots/ContinuousSwimmingBot.py", "Robots/ContinuousDeepRobots.py"}
    removed = [
        line[1:].strip() for line in text.splitlines() if line.startswith("-") and not line.startswith("---")
    ]
    allowed = (
        "from keras.",
        "mpl.use('TkAgg')",
        "for action in self.actions:",
        "for next_action in self.actions:",
        "input_data = np.asarray(state + action)",
        "Q = self.model.predict(input_data)",
        "next_input = np.asarray(next_state + next_action)",
        "current_Q = self.model_clone.predict(next_input)",
        "# print(",
    )
    assert removed and all(line.startswith(allowed) for line in removed), removed
    added = [
        line[1:].strip() for line in text.splitlines() if line.startswith("+") and not line.startswith("+++")
    ]
    # the training step itself is untouched: one train_on_batch per sample, as committed
    assert not any("train_on_batch" in line or "fit(" in line for line in added + removed)
    assert sum("predict_on_batch" in line for line in added) == 2


@pytest.mark.parametrize(("args", "key"), [(["x"], "first_seed"), (["0", "1.5"], "last_seed")])
def test_the_driver_refuses_a_bad_seed_with_one_line_naming_it(args, key, tmp_path):
    done = subprocess.run(
        ["bash", str(REPO / "experiments" / "authors_runner.sh"), *args],
        capture_output=True,
        text=True,
        env={"PATH": "/usr/bin:/bin", "OUT": str(tmp_path / "o")},
    )
    assert done.returncode == 2 and done.stderr.startswith(f"{key}:") and len(done.stderr.splitlines()) == 1
    assert not (tmp_path / "o").exists()


def write_runner_seed(folder: Path, seed: int, alphas: np.ndarray, xs: np.ndarray):
    """A seed as run_seed.py writes it, from a rollout CSV in the runner's own row format."""
    path = folder / f"rollout_{seed}.csv"
    with path.open("w") as f:
        csv.writer(f).writerows([[x, 0.0, 0.0, a1, a2, 0.0, 0.0] for x, (a1, a2) in zip(xs, alphas)])
    result = {"seed": seed, "training_error": None, **run_seed.rollout_result(path)}
    (folder / f"seed_{seed}.json").write_text(json.dumps(result))


def test_runner_seeds_are_read_with_their_loop(tmp_path):
    q = np.pi / 8
    square = np.array([(-4, -4), (-4, 4), (4, 4), (4, -4)]) * q
    alphas = np.vstack([[(0.0, 0.0)], np.tile(square, (50, 1))])
    write_runner_seed(tmp_path, 3, alphas, np.linspace(0.0, 40.0, len(alphas)))
    write_runner_seed(tmp_path, 1, np.zeros((201, 2)), np.zeros(201))
    seeds = authors_runner_table.runner_seeds(tmp_path)
    assert [s["seed"] for s in seeds] == [1, 3]
    assert seeds[1]["dx"] == pytest.approx(40.0) and seeds[1]["period"] == 4
    assert sorted(seeds[1]["loop"]) == sorted(tuple(r) for r in (square / q).astype(int))
    assert seeds[0]["dx"] == 0.0


def test_a_real_released_code_run_is_scored_beside_the_runner(tmp_path):
    from hydra_utils import compose_train

    from snake_dqn.train import train

    cfg = compose_train(
        [
            "+released=swimmer-forward",
            "seeds=[0,1]",
            "agent.episodes=1",
            "agent.iterations_per_episode=40",
            "agent.hidden=[16]",
            "eval_every=40",
            "write_gait_figure=false",
        ]
    )
    job = tmp_path / "job"
    train(cfg, job)
    (job / ".hydra").mkdir()
    (job / ".hydra" / "config.yaml").write_text(OmegaConf.to_yaml(cfg))
    package, optimum = authors_runner_table.package_seeds(job)
    # the middle-link frame's optimal square over 200 actions of 8 s (the proximal frame's is 44.58)
    assert optimum == pytest.approx(42.98, abs=0.01)
    assert [s["seed"] for s in package] == [0, 1] and all(np.isfinite(s["dx"]) for s in package)
    runner = tmp_path / "runner"
    runner.mkdir()
    write_runner_seed(runner, 0, np.zeros((201, 2)), np.linspace(0.0, 30.0, 201))
    write_runner_seed(runner, 1, np.zeros((201, 2)), np.linspace(0.0, 10.0, 201))
    lines, summary = authors_runner_table.table(authors_runner_table.runner_seeds(runner), package, optimum)
    assert summary["runner"] == {"seeds": 2, "learned": 1, "at_0.9": 0}
    learned = sum(s["dx"] >= 0.5 * optimum for s in package)
    assert summary["released_code"]["learned"] == learned
    assert 0.0 < summary["fisher_p"] <= 1.0 and any("| runner | 0 | 30 |" in line for line in lines)


def test_the_runner_side_refreshed_beside_the_committed_released_code_side(tmp_path, monkeypatch, capsys):
    """--released-from takes released_code's seeds and optimum from a table written before: on the
    committed snapshot's own runner seeds it writes that snapshot again, byte for byte. The script
    runs as its command line runs it (as __main__ on sys.argv), in this process."""
    import runpy

    snapshot = REPO / "docs" / "results" / "authors_runner"
    script = REPO / "experiments" / "authors_runner_table.py"
    args = ["--runner", str(snapshot / "runner"), "--out", str(tmp_path)]

    def run_script(*more):
        monkeypatch.setattr(sys, "argv", [str(script), *args, *more])
        capsys.readouterr()
        try:
            runpy.run_path(str(script), run_name="__main__")
            code = 0
        except SystemExit as stopped:
            code = stopped.code
        return code, capsys.readouterr().err

    code, err = run_script("--released-from", str(snapshot / "authors_runner.json"))
    assert code in (0, None), err
    for name in ("authors_runner.md", "authors_runner.json"):
        assert (tmp_path / name).read_text() == (snapshot / name).read_text()
    code, err = run_script("--released-from", str(tmp_path / "nope.json"))
    assert code == 2 and "--released-from: no file" in err
