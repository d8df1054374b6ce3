"""experiments/baselines.py (`make baselines`): Stable-Baselines3 on the eight tasks, scored by the
package's yardstick. Needs the `bench` extra (`make bench` installs it); skipped without it."""

from __future__ import annotations

import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "experiments"))
import baselines  # noqa: E402

from snake_dqn.analysis.oracle import Yardstick  # noqa: E402
from snake_dqn.common.paper import EVAL_DURATION  # noqa: E402
from snake_dqn.envs import SnakeEnv  # noqa: E402


def independent_fraction(model, robot: str, task: str) -> float:
    """The saved policy's greedy rollout in one SnakeEnv, stepped here (not through the package's
    vector env and rollout), from the start shape at theta 0 for the task's eval_duration; its task
    displacement over the optimal policy's, as the yardstick has it."""
    import gymnasium as gym

    kwargs = {**gym.spec(baselines.ENV_IDS[robot]).kwargs, "task": task}
    env = SnakeEnv(**kwargs)
    obs, info = env.reset(options={"alpha": env.robot.start_shape(), "theta": 0.0})
    start = info
    for _ in range(round(EVAL_DURATION[task] / env.t_interval)):
        action, _ = model.predict(obs, deterministic=True)
        obs, _, _, _, info = env.step(int(action))
    dx, dtheta = info["x"] - start["x"], info["theta_unwrapped"] - start["theta_unwrapped"]
    progress = {"forward": dx, "backward": -dx, "rotate_left": dtheta, "rotate_right": -dtheta}[task]
    optimum = Yardstick(kwargs, 0.99, EVAL_DURATION[task]).optimal_progress
    return progress / optimum


@pytest.mark.parametrize(
    ("algo", "robot", "task"), [("a2c", "swimmer", "forward"), ("dqn", "wheeled", "rotate_left")]
)
def test_the_score_written_is_the_yardsticks_score_of_the_saved_policy(
    tmp_path, capsys, monkeypatch, algo, robot, task
):
    if algo == "qrdqn":
        pytest.importorskip("sb3_contrib")
    # the system's temporary folder, as SB3's default logger finds it, is one this test watches
    system_tmp = tmp_path / "system_tmp"
    system_tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(system_tmp))
    monkeypatch.delenv("SB3_LOGDIR", raising=False)  # else SB3's default logger writes there
    args = [
        "--out",
        str(tmp_path),
        "--algos",
        algo,
        "--budgets",
        "300",
        "--seeds",
        "0-1",
        "--tasks",
        f"{robot}-{task}",
        "--save-model",
    ]
    assert baselines.main(args) == 0
    rows = sorted((tmp_path / "runs" / algo / "300" / f"{robot}-{task}").glob("seed_*.json"))
    assert [p.name for p in rows] == ["seed_0.json", "seed_1.json"]
    fractions = []
    for path in rows:
        row = json.loads(path.read_text())
        fractions.append(row["fraction_of_optimal"])
        assert row["env_steps"] >= 300 and row["budget"] == 300
        model = baselines.algorithm_class(algo).load(path.with_suffix(".zip"), device="cpu")
        assert math.isclose(
            row["fraction_of_optimal"], independent_fraction(model, robot, task), abs_tol=1e-9
        )
    assert any(abs(f) > 1e-3 for f in fractions)  # a policy that moves: the comparison is not 0 == 0
    assert list(system_tmp.glob("SB3-*")) == []  # no SB3-<time> log folder left behind per run
    table = (tmp_path / "baselines.md").read_text()
    assert f"{algo} @ 300" in table and "## Provenance" in table
    assert "wall time" in table and "done in" in capsys.readouterr().out
    # a part of the study run: the report lists the whole study's runs not done, other algorithms too
    assert "ppo @ 50,000" in table.split("- partial; the runs not done yet:")[1]
    # a re-run finds every row written and trains nothing
    before = [p.stat().st_mtime_ns for p in rows]
    assert baselines.main(args) == 0
    assert "0 runs to do" in capsys.readouterr().out
    assert [p.stat().st_mtime_ns for p in rows] == before
    assert baselines.TASK_ORDER == list(baselines.ALL_TASKS)  # --tasks held for those calls only


def test_the_zoo_schedule_is_scaled_to_the_budget():
    spec, n_envs = baselines.hyperparameters("dqn", 5_000)
    assert (n_envs, spec["learning_starts"], spec["exploration_fraction"]) == (1, 100, 0.16)
    assert baselines.hyperparameters("dqn", 50_000)[0]["learning_starts"] == 1000  # the zoo's own
    spec, n_envs = baselines.hyperparameters("ppo", 5_000)
    assert (
        n_envs == 8 and spec["learning_rate"](1.0) == pytest.approx(1e-3) and spec["learning_rate"](0.0) == 0
    )
    spec, _ = baselines.hyperparameters("dqn", 50_000, {"net_arch": [64, 64], "learning_rate": 7e-4})
    assert spec["policy_kwargs"]["net_arch"] == [64, 64] and spec["learning_rate"] == 7e-4


def test_the_package_rows_are_its_committed_snapshots():
    rows = baselines.package_rows()
    for tag in ("reliable", "robot_ready"):
        mine = [r for r in rows if r["config"] == tag]
        assert len(mine) == 8 * 32 and {r["seed"] for r in mine} == set(range(100, 132))
    assert np.isfinite([r["fraction_of_optimal"] for r in rows]).all()


@pytest.mark.parametrize(
    "pair", ["wheeled-forward", "wheeled-rotate_right", "swimmer-forward", "swimmer-rotate_left"]
)
def test_the_yardstick_is_the_one_a_reliable_run_is_scored_by(pair):
    # the registered env's task and a reliable job's (reshaped reward, own robot kwargs) share the
    # optimum and the evaluation: the SB3 scores and the package's rows are the same measure
    from snake_dqn.run.config import compose_train_config, env_kwargs

    cfg = compose_train_config([f"+pair={pair}"])
    theirs = Yardstick(
        env_kwargs(cfg), cfg.agent.gamma, float(cfg.task.eval_duration), cfg.agent.reward_scale
    )
    ours = baselines.yardstick(*pair.split("-", 1))
    assert ours.duration == theirs.duration
    assert ours.optimal_progress == pytest.approx(theirs.optimal_progress, rel=1e-12)
    assert ours.optimal_steady == pytest.approx(theirs.optimal_steady, rel=1e-12)


def _cell(config, budget, iqm, low, high, share=1.0, n=16, robot="wheeled", task="forward"):
    return {
        "config": config,
        "budget": budget,
        "robot": robot,
        "task": task,
        "iqm": iqm,
        "ci_low": low,
        "ci_high": high,
        "n_seeds": n,
        "share_success": share,
    }


def test_the_goal_table_gives_each_margin_to_three_decimals_and_what_it_means():
    """A margin the other tables' two decimals would show as a tie (1.00 against 1.00) is given
    signed to three, with ahead/behind/level, 'CIs apart' only past every SB3 row's CI, and both
    sides' seeds at 0.9; the best SB3 row is the highest IQM at the longer budget only."""
    cells = [
        _cell("dqn", 50_000, 0.997, 0.99, 1.004, share=0.75, n=12),
        _cell("ppo", 50_000, 0.40, 0.2, 1.02),  # lower IQM, but the widest CI
        _cell("qrdqn", 5_000, 1.2, 1.1, 1.3),  # the paper's budget: not the comparison
        _cell("reliable", 5_000, 1.0014, 1.01, 1.03, share=27 / 32, n=32),  # apart from dqn's CI only
        _cell("robot_ready", 5_000, 0.9952, 0.98, 1.0, share=30 / 32, n=32),
        _cell("dqn", 50_000, 1.0, 0.9, 1.0, robot="swimmer", task="backward"),
        _cell("reliable", 5_000, 1.05, 1.01, 1.06, n=32, robot="swimmer", task="backward"),
        _cell("robot_ready", 5_000, 1.0 + 2e-16, 0.95, 1.0, n=32, robot="swimmer", task="backward"),
    ]
    table = "\n".join(baselines.goal_lines(cells))
    wheeled = next(line for line in table.splitlines() if line.startswith("| wheeled | forward"))
    assert "| dqn (n=12) | 0.997 [0.990, 1.004] | 9/12 |" in wheeled
    assert "1.001, +0.004 (ahead), 27/32" in wheeled  # not apart: under ppo's CI high
    assert "0.995, -0.002 (behind), 30/32" in wheeled
    swimmer = next(line for line in table.splitlines() if line.startswith("| swimmer | backward"))
    assert "1.050, +0.050 (ahead, CIs apart), 32/32" in swimmer
    assert "1.000, +0.000 (level), 32/32" in swimmer
