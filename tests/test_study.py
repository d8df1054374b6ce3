"""The study report: IQM and its bootstrap CI, success shares, failures named, figures written."""

import json

import numpy as np
import pytest
from omegaconf import OmegaConf

from snake_dqn.common.statistics import bootstrap_iqm, iqm
from snake_dqn.report import main as report_main
from snake_dqn.report.study import load_cells, study_report


def make_job(root, tag, robot, task, scores, corrupt=None, error=None):
    job = root / tag / f"{robot}-{task}"
    (job / ".hydra").mkdir(parents=True)
    cfg = {"tag": tag, "robot": {"name": robot}, "task": {"name": task}}
    (job / ".hydra" / "config.yaml").write_text(OmegaConf.to_yaml(cfg))
    if error:
        (job / "error.txt").write_text(error)
        return job
    for seed, score in enumerate(scores):
        metrics = {
            "seed": seed,
            "wall_seconds": 1.0,
            "eval": {"fraction_of_optimal": score, "steady_fraction": score},
            "eval_history": [
                {"iteration": 500, "fraction_of_optimal": score / 2},
                {"iteration": 1000, "fraction_of_optimal": score},
            ],
        }
        path = job / f"seed_{seed}" / "metrics.json"
        path.parent.mkdir()
        path.write_text("{ truncated" if seed == corrupt else json.dumps(metrics))
    return job


def test_iqm_is_the_mean_of_the_middle_half_and_its_ci_covers_it():
    values = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 100.0])
    assert iqm(values) == pytest.approx(np.mean([2.0, 3.0, 4.0, 5.0]))
    low, high = bootstrap_iqm([values], np.random.default_rng(0), n=500)
    assert low <= iqm(values) <= high
    assert bootstrap_iqm([np.ones(10)], np.random.default_rng(0), n=50) == (1.0, 1.0)


def test_stratified_bootstrap_resamples_each_task_on_its_own_and_matches_one_resample_at_a_time():
    rng = np.random.default_rng(3)
    groups = [rng.uniform(0, 1, 32), rng.uniform(0.5, 1.5, 20), rng.uniform(0, 2, 7)]
    draws = np.random.default_rng(11)
    reference = []
    for _ in range(300):  # the definition, written out: each task resampled with its own size
        pooled = np.concatenate([g[draws.integers(0, len(g), len(g))] for g in groups])
        middle = np.sort(pooled)[len(pooled) // 4 : len(pooled) - len(pooled) // 4]
        reference.append(middle.mean())
    expected = np.percentile(reference, [2.5, 97.5])
    low, high = bootstrap_iqm(groups, np.random.default_rng(11), n=300)
    np.testing.assert_allclose([low, high], expected, rtol=1e-12)


def test_the_report_keeps_going_names_what_failed_and_says_so(tmp_path):
    runs = tmp_path / "runs"
    make_job(runs, "good", "swimmer", "forward", [1.0, 0.95, 0.92, 0.2])
    make_job(runs, "good", "wheeled", "forward", [1.0, 1.0, 1.0, 1.0])
    make_job(runs, "bad", "swimmer", "forward", [0.1, 0.2, 0.3], corrupt=1)
    make_job(runs, "bad", "wheeled", "forward", [], error="agent.symmetry=['mirror'] is invalid")
    cells, failures = load_cells(runs)
    assert cells[("good", "swimmer", "forward")].scores == [1.0, 0.95, 0.92, 0.2]
    assert cells[("bad", "swimmer", "forward")].scores == [0.1, 0.3]
    assert any("seed_1/metrics.json: unreadable" in f for f in failures)
    assert any("mirror" in f for f in failures)
    path, failed = study_report(runs, tmp_path / "out")
    assert failed
    text = path.read_text()
    assert "| good | 2 | 8 |" in text  # tasks, runs
    assert "share >= 0.9" in text and "Failed or skipped" in text and "failed" in text
    assert (tmp_path / "out" / "performance_profile.png").is_file()
    assert (tmp_path / "out" / "learning_curves.png").is_file()
    rows = (tmp_path / "out" / "cells.csv").read_text().splitlines()
    assert len(rows) == 1 + 4
    with pytest.raises(SystemExit, match="some jobs failed"):
        report_main(["study", "--runs", str(runs), "--out", str(tmp_path / "again")])


def test_gaits_report_draws_the_best_seed_of_every_job_any_number_of_links(tmp_path):
    from hydra_utils import compose_train

    from snake_dqn.train import train

    runs = tmp_path / "runs"
    for n_links in (3, 4):
        cfg = compose_train(
            [
                "robot=swimmer",
                "task=forward",
                f"robot.params.n_links={n_links}",
                "seeds=[0,1]",
                "agent.episodes=1",
                "agent.iterations_per_episode=60",
                "eval_every=60",
                "write_gait_figure=false",
                "task.eval_duration=40",
            ]
        )
        job = runs / f"n{n_links}"
        train(cfg, job)
        (job / ".hydra").mkdir()
        (job / ".hydra" / "config.yaml").write_text(OmegaConf.to_yaml(cfg))
    report_main(["gaits", "--runs", str(runs), "--out", str(tmp_path / "out")])
    text = (tmp_path / "out" / "gaits.md").read_text()
    assert "| n3 | 3 | forward | 2 |" in text and "| n4 | 4 | forward | 2 |" in text
    assert (tmp_path / "out" / "gaits.png").stat().st_size > 10_000


def test_own_task_report_scores_a_changed_task_against_its_own_optimum(tmp_path):
    from hydra_utils import compose_train

    from snake_dqn.report.own_task import own_task_rows

    runs = tmp_path / "runs"
    for tag, extra, scores in (
        ("table1", [], [0.95, 0.85]),
        ("released_code", ["+variant=released_code"], [0.62, 0.5]),
    ):
        cfg = compose_train(["robot=swimmer", "task=forward", *extra])
        cfg.tag = tag
        job = make_job(runs, tag, "swimmer", "forward", scores)
        (job / ".hydra" / "config.yaml").write_text(OmegaConf.to_yaml(cfg))
    rows = {row[0]: row for row in own_task_rows(runs)}
    # the paper's own task: its optimum is the yardstick itself
    assert rows["table1"][5] == pytest.approx(1.0, abs=1e-12) and rows["table1"][6] == "1/2"
    # t_interval 8 s and weights 50/50/5: measured 0.673 of the paper's optimum (README's table)
    assert 0.6 < rows["released_code"][5] < 0.75
    assert rows["released_code"][6] == "1/2" and rows["released_code"][4] == pytest.approx(0.56)


def test_sweep_legends_show_the_keys_that_vary_whole():
    """A sweep's jobs are named by all their overrides; the legend shows the varying keys only, not
    cut off, however late they sort; a named configuration keeps its name."""
    from snake_dqn.report.figures import varying_labels

    base = "agent.episodes=2,agent.iterations_per_episode=100,robot=wheeled,task.eval_duration=40"
    tags = [f"{base},zz_late.key=1", f"{base},zz_late.key=2", "reliable"]
    assert varying_labels(tags) == {
        tags[0]: "zz_late.key=1",
        tags[1]: "zz_late.key=2",
        "reliable": "reliable",
    }
    assert varying_labels(["a=1,b=2", "a=1,b=2"]) == {"a=1,b=2": "a=1,b=2"}  # nothing varies: all of it


def test_compare_puts_two_configs_side_by_side_with_fishers_exact_test(tmp_path):
    from scipy import stats

    runs = tmp_path / "runs"
    make_job(runs, "fast", "wheeled", "forward", [1.0] * 30 + [0.1] * 2)
    make_job(runs, "torch", "wheeled", "forward", [1.0] * 29 + [0.1] * 3)
    make_job(runs, "fast", "swimmer", "forward", [1.0] * 32)
    make_job(runs, "torch", "swimmer", "forward", [0.1] * 32)  # a real difference
    make_job(runs, "fast", "swimmer", "backward", [1.0] * 32)  # no counterpart: left out
    report_main(
        ["compare", "--runs", str(runs), "--out", str(tmp_path / "out"), "--a", "fast", "--b", "torch"]
    )
    saved = json.loads((tmp_path / "out" / "compare.json").read_text())
    cells = {(c["robot"], c["task"]): c for c in saved["cells"]}
    assert set(cells) == {("wheeled", "forward"), ("swimmer", "forward")}
    wheeled = cells[("wheeled", "forward")]
    assert (wheeled["a_share"], wheeled["b_share"]) == (30 / 32, 29 / 32)
    assert wheeled["fisher_p"] == pytest.approx(stats.fisher_exact([[30, 2], [29, 3]])[1])
    assert cells[("swimmer", "forward")]["fisher_p"] < 1e-10
    text = (tmp_path / "out" / "compare.md").read_text()
    assert "Cells at p < 0.05: 1 of 2 (swimmer forward)." in text


def test_convergence_iteration_is_the_first_evaluation_at_90_percent_of_the_final():
    from snake_dqn.envs import RewardConfig
    from snake_dqn.report.analysis import convergence_iteration

    reward = RewardConfig("forward")  # progress is dx
    history = [{"iteration": i, "dx": dx, "dtheta": 0.0} for i, dx in ((500, 1.0), (1000, 8.9), (1500, 9.2))]
    metrics = {"eval": {"dx": 10.0, "dtheta": 0.0}, "eval_history": history, "iterations": 5000}
    assert convergence_iteration(reward, metrics) == 1500  # 8.9 < 0.9 * 10 <= 9.2
    metrics["eval"]["dx"] = 9.0
    assert convergence_iteration(reward, metrics) == 1000
    metrics["eval"]["dx"] = 20.0  # never within 90% before the end: the run's length
    assert convergence_iteration(reward, metrics) == 5000
    metrics["eval"]["dx"] = -1.0  # a run that went the wrong way has no convergence
    assert convergence_iteration(reward, metrics) is None


def test_the_study_reports_every_start_when_the_runs_measured_it(tmp_path):
    runs = tmp_path / "runs"
    job = make_job(runs, "reliable", "swimmer", "forward", [1.0, 0.95, 0.5])
    for seed, low in enumerate([0.95, 0.3, None]):
        path = job / f"seed_{seed}" / "metrics.json"
        metrics = json.loads(path.read_text())
        metrics["eval"]["fraction_all_starts_min"] = low
        path.write_text(json.dumps(metrics))
    out, _ = study_report(runs, tmp_path / "out")
    text = out.read_text()
    assert "## From every start" in text
    assert "| reliable | 0.33 (0.62) |" in text  # 1 of 3 seeds at 0.9 from every start; median of 0.95, 0.3
    assert "off the lattice" not in text  # no run measured random starts
    for seed, off in enumerate([0.85, 0.99, 0.97]):  # now with starts off the lattice: the worse of the two
        path = job / f"seed_{seed}" / "metrics.json"
        metrics = json.loads(path.read_text())
        metrics["eval"]["fraction_off_lattice_min"] = off
        path.write_text(json.dumps(metrics))
    text = study_report(runs, tmp_path / "out3")[0].read_text()
    off_table = text.split("off the lattice")[1]
    assert "| reliable | 0.00 (0.57) |" in off_table  # min(0.95, 0.85), min(0.3, 0.99); None stays unknown
    (plain := tmp_path / "plain").mkdir()
    make_job(plain, "reliable", "swimmer", "forward", [1.0])
    assert "From every start" not in study_report(plain, tmp_path / "out2")[0].read_text()


def test_efficiency_reads_iterations_to_0_9_and_the_shares_at_each_budget(tmp_path):
    from snake_dqn.report.efficiency import efficiency_report, iterations_to

    assert iterations_to([50, 100, 150], [0.5, 0.91, 0.2]) == 100  # the first evaluation at 0.9
    assert iterations_to([50, 100], [0.5, 0.89]) == float("inf")
    runs = tmp_path / "runs"
    job = make_job(runs, "se", "swimmer", "forward", [1.0, 1.0, 1.0, 0.5])
    curves = [[0.2, 0.95, 1.0, 1.0], [0.1, 0.5, 0.92, 1.0], [0.9, 0.6, 0.95, 1.0], [0.1, 0.1, 0.2, 0.5]]
    for seed, curve in enumerate(curves):
        path = job / f"seed_{seed}" / "metrics.json"
        metrics = json.loads(path.read_text())
        metrics["eval_history"] = [
            {"iteration": i, "fraction_of_optimal": f} for i, f in zip((500, 1000, 2000, 5000), curve)
        ]
        path.write_text(json.dumps(metrics))
    out, failed = efficiency_report(runs, tmp_path / "out")
    assert not failed
    cell = json.loads((tmp_path / "out" / "efficiency.json").read_text())["cells"][0]
    assert cell["median_iterations_to_0.9"] == 1500  # seeds reach it at 500, 1000, 2000 and never
    assert cell["never"] == 1
    assert [cell[f"share_at_{i}"] for i in (500, 1000, 2000, 5000)] == [0.25, 0.25, 0.75, 0.75]
    assert cell["goal"] == "not met"
    text = out.read_text()
    assert "| se | swimmer | forward | 4 | 1500 | 1 | 0.25 | 0.25 | 0.75 | 0.75 | not met |" in text
    assert (tmp_path / "out" / "efficiency_curves.png").is_file()
