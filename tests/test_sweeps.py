"""Real Hydra multiruns through the joblib and submitit launchers, and the reports built on them."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hydra_utils import QUICK, compose_train, train_in_process
from tensorboard.backend.event_processing.event_multiplexer import EventMultiplexer

from snake_dqn.report import grid_report, table1_report, tinterval_report
from snake_dqn.report import main as report_main

REPO = Path(__file__).resolve().parents[1]


def multirun_here(monkeypatch, capsys, sweep_dir, *overrides) -> tuple[str, str]:
    """The same sweep through the command's main() in this process: Hydra's real multirun, its real
    launcher (joblib's loky workers, submitit's job processes), without the seconds of a new
    interpreter for the sweep's own process. stdout and stderr of this process (a launcher's job
    processes write elsewhere: the tests of the console run the real command)."""
    code, out, err = train_in_process(
        monkeypatch, capsys, "-m", f"hydra.sweep.dir={sweep_dir}", *QUICK, *overrides
    )
    assert code == 0, err[-3000:]
    return out, err


def multirun(sweep_dir, *overrides, expect_ok=True):
    """The real command: `python -m snake_dqn.train -m ...` in a process of its own."""
    command = [
        sys.executable,
        "-m",
        "snake_dqn.train",
        "-m",
        f"hydra.sweep.dir={sweep_dir}",
        *QUICK,
        *overrides,
    ]
    result = subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=600)
    if expect_ok:
        assert result.returncode == 0, result.stderr[-3000:]
    return result


def test_table1_sweep_through_joblib_and_its_report(tmp_path, monkeypatch, capsys):
    """The experiment's own launcher (joblib) with one worker, so its jobs run in this process: the
    sweeps of test_a_failed_job_loses_none_of_the_others and tests/test_interrupt.py run joblib's
    worker processes, through the real command."""
    runs = tmp_path / "runs"
    multirun_here(
        monkeypatch,
        capsys,
        runs,
        "+experiment=table1",
        "robot=wheeled,swimmer",
        "task=forward",
        "n_seeds=2",
        "hydra.launcher.n_jobs=1",
    )
    assert sorted(p.name for p in runs.iterdir() if p.is_dir()) == ["swimmer-forward", "wheeled-forward"]
    for job in ("swimmer-forward", "wheeled-forward"):
        for seed in (0, 1):
            assert (runs / job / f"seed_{seed}" / "metrics.json").is_file()

    # TensorBoard over the sweep directory: one run per job and seed, named by the job's folder.
    multiplexer = EventMultiplexer().AddRunsFromDirectory(str(runs))
    multiplexer.Reload()
    assert {"wheeled-forward/seed_0/tb", "swimmer-forward/seed_1/tb"} <= set(multiplexer.Runs())

    out = tmp_path / "table1"
    table1_report(runs, out)
    text = (out / "table1.md").read_text()
    assert "| wheeled | forward | dx (length) |" in text
    assert "| swimmer | rotate_left | FAILED |" in text  # not in this sweep: reported, not dropped
    assert "| N_memory | agent.memory_size | 250 | 250 |" in text
    for name in (
        "table1.csv",
        "seeds.csv",
        "hyperparameters.csv",
        "fig3_wheeled_dA.png",
        "fig3_wheeled_dA.pdf",
        "fig4_gaits.png",
        "fig5_swimmer_dA.png",
    ):
        assert (out / name).is_file(), name
    seeds = (out / "seeds.csv").read_text().splitlines()
    assert len(seeds) == 1 + 4 and seeds[1].startswith("wheeled,forward,0,")
    assert (
        "| t_interval | robot.t_interval | 4 (swimmer), 2 (wheeled) in §5.1 | 4 (swimmer), 2 (wheeled) |"
        in text
    )

    # A damaged seed is left out by name, the rest stays, and the command says so by its exit code
    # (on a copy of the swimmer's job alone: its table and its two figures redrawn, not all six).
    damaged = tmp_path / "damaged"
    shutil.copytree(runs / "swimmer-forward", damaged / "swimmer-forward")
    (damaged / "swimmer-forward" / "seed_1" / "metrics.json").write_text('{"seed": 1, "ev')
    with pytest.raises(SystemExit, match="left out"):
        report_main(["table1", "--runs", str(damaged), "--out", str(tmp_path / "again")])
    again = (tmp_path / "again" / "table1.md").read_text()
    assert "swimmer-forward/seed_1: left out, JSONDecodeError" in again
    assert (tmp_path / "again" / "seeds.csv").read_text().splitlines()[1].startswith("swimmer,forward,0,")
    assert len((tmp_path / "again" / "seeds.csv").read_text().splitlines()) == 1 + 1


def test_a_failed_job_loses_none_of_the_others(tmp_path):
    """A job that fails while it trains (values that explode) keeps its folder with error.txt, prints
    one line on the console and no traceback; the sweep finishes the others and exits non-zero."""
    runs = tmp_path / "runs"
    result = multirun(
        runs,
        "hydra/launcher=local",
        "hydra.launcher.n_jobs=2",
        "robot=wheeled",
        "agent.lr=0.001,1e9",
        expect_ok=False,
    )
    assert result.returncode != 0
    assert "Traceback" not in result.stderr + result.stdout
    console = (result.stdout + result.stderr).splitlines()  # Hydra logs to stdout, main() to stderr
    assert [line for line in console if "job failed: agent.lr=1000000000.0" in line]
    assert result.stderr.strip().splitlines()[-1].startswith("error: 1 of 2 jobs failed")
    jobs = {p.name: p for p in runs.iterdir() if p.is_dir()}
    good = next(p for name, p in jobs.items() if "agent.lr=0.001" in name)
    bad = next(p for name, p in jobs.items() if "agent.lr=1000000000.0" in name)
    assert json.loads((good / "metrics.json").read_text())["iterations"] == 200
    assert "agent.lr=1000000000.0 is likely too large" in (bad / "error.txt").read_text()
    assert not (bad / "metrics.json").exists()
    text = grid_report(runs, tmp_path / "grid").read_text()
    assert text.index("agent.lr=0.001") < text.index("failed: agent.lr=1000000000.0")
    # `report sweep`: any sweep, one row per job (named by its overrides), the failed one listed.
    with pytest.raises(SystemExit, match="failed"):
        report_main(["sweep", "--runs", str(runs), "--out", str(tmp_path / "sweep")])
    summary = (tmp_path / "sweep" / "sweep.md").read_text()
    assert not (tmp_path / "sweep" / "study.md").exists()
    assert (
        "agent.lr=0.001" in summary.split("Failed or skipped")[0]
        and "agent.lr=1000000000.0" in summary.split("Failed or skipped")[1]
    )


def test_tinterval_sweep_through_submitit_local_and_its_report(tmp_path, monkeypatch, capsys):
    runs = tmp_path / "runs"
    multirun_here(
        monkeypatch,
        capsys,
        runs,
        "+experiment=tinterval",
        "hydra/launcher=cluster_local",
        "robot.t_interval=2,4",
        "n_seeds=2",
    )
    assert sorted(p.name for p in runs.iterdir() if p.name.startswith("t_interval")) == [
        "t_interval=2.0",
        "t_interval=4.0",
    ]
    text = tinterval_report(runs, tmp_path / "out").read_text()
    assert "| 2 |" in text and "| 4 |" in text
    # Fig. 5's measure (90% of the best run) beside the package's (0.9 of the optimal policy), named.
    assert "seeds reaching 90% of the best run" in text
    assert "final fraction of the optimal policy >= 0.9" in text and "Two measures" in text
    assert (tmp_path / "out" / "tinterval_curves.png").is_file()


def test_a_sweep_prints_one_line_per_job_and_each_job_logs_its_evaluations(tmp_path, monkeypatch, capsys):
    """Hydra's default launcher runs the jobs in the sweep's process: main() here prints all the
    console shows (the real command's console: test_a_failed_job_loses_none_of_the_others)."""
    runs = tmp_path / "runs"
    stdout, stderr = multirun_here(monkeypatch, capsys, runs, "robot=wheeled,swimmer")
    finished = [line for line in stderr.splitlines() + stdout.splitlines() if "seeds >= 0.9" in line]
    assert len(finished) == 2 and not [line for line in stdout.splitlines() if line.startswith("[{")]
    assert "iteration 50:" not in stdout + stderr  # the evaluations go to train.log only
    for job in (p for p in runs.iterdir() if p.is_dir()):
        log = (job / "train.log").read_text()
        assert "run directory" in log and "iteration 50: fraction of the optimal policy" in log
        assert "seeds >= 0.9" in log
        # the config: this job's overrides and where the whole of it is, not the whole on one line
        (said,) = [line for line in log.splitlines() if " - config: " in line]
        robot = "wheeled" if "robot=wheeled" in job.name else "swimmer"
        assert f"robot={robot}" in said.split("with the overrides ")[1].split(";")[0].split()
        assert str(job / ".hydra" / "config.yaml") in said
        assert "{'robot':" not in said and "'agent':" not in said  # no dict of the whole config


def test_the_reliable_experiment_is_one_job_per_pair_with_its_documented_discount():
    """+experiment=reliable sweeps conf/pair/: all eight robot x task pairs, held-out seeds 100-131,
    one tag; gamma 0.99 for the wheeled robot's rotations only, no input scaling for its forward task
    only, every other setting the reliable variant's."""
    import yaml

    experiment = yaml.safe_load((REPO / "conf" / "experiment" / "reliable.yaml").read_text())
    pairs = experiment["hydra"]["sweeper"]["params"]["+pair"].split(",")
    expected = {
        f"{r}-{t}"
        for r in ("wheeled", "swimmer")
        for t in ("forward", "backward", "rotate_left", "rotate_right")
    }
    assert set(pairs) == expected == {p.stem for p in (REPO / "conf" / "pair").glob("*.yaml")}
    base = compose_train(["+variant=reliable"])
    for pair in pairs:
        cfg = compose_train([f"+pair={pair}", "+experiment=reliable"])  # the sweeper's order
        assert cfg == compose_train(["+experiment=reliable", f"+pair={pair}"])
        robot, task = pair.split("-")
        assert (cfg.robot.name, cfg.task.name, cfg.tag, cfg.seed, cfg.n_seeds) == (
            robot,
            task,
            "reliable",
            100,
            32,
        )
        gamma = 0.99 if robot == "wheeled" and task.startswith("rotate") else 0.9
        assert cfg.agent.gamma == gamma
        assert cfg.agent.scale_inputs == (pair != "wheeled-forward")
        for key in ("lr", "optimizer", "double", "updates_per_iteration", "memory_size", "reward_scale"):
            assert cfg.agent[key] == base.agent[key], key
        assert (cfg.task.c2, cfg.task.c3) == (base.task.c2, base.task.c3)


def test_robot_ready_is_each_pair_with_its_switches_and_its_sweep_reports_every_start(
    tmp_path, monkeypatch, capsys
):
    """+experiment=robot_ready: each conf/ready job is its conf/pair job with the sample-efficient
    change, the null-action mask and (the swimmer's turns) gamma 0.99; one job through the real sweep,
    with the report's every-start tables on and off the lattice and the efficiency report."""
    for pair in ("wheeled-forward", "swimmer-rotate_left"):
        ready = compose_train(["+experiment=robot_ready", f"+ready={pair}"])
        base = compose_train([f"+pair={pair}", "+efficiency=relabel7_u16_reversal"])
        assert (ready.tag, ready.seed, ready.eval_every, ready.eval_off_lattice_starts) == (
            "robot_ready",
            100,
            50,
            8,
        )
        assert ready.agent.mask_null_actions and not base.agent.mask_null_actions
        assert ready.agent.gamma == (0.99 if pair == "swimmer-rotate_left" else base.agent.gamma)
        for key in ("heading_relabels", "symmetry", "updates_per_iteration", "memory_size", "scale_inputs"):
            assert ready.agent[key] == base.agent[key], key
    runs = tmp_path / "runs"
    multirun_here(
        monkeypatch,
        capsys,
        runs,
        "+experiment=robot_ready",
        "+ready=wheeled-forward",
        "n_seeds=2",
        "eval_off_lattice_starts=1",  # one: the path and the report (a lattice solve per start)
    )
    metrics = json.loads((runs / "robot_ready" / "wheeled-forward" / "seed_101" / "metrics.json").read_text())
    assert {"fraction_all_starts_min", "fraction_off_lattice_min"} <= set(metrics["eval"])
    report_main(["study", "--runs", str(runs), "--out", str(tmp_path / "out")])
    text = (tmp_path / "out" / "study.md").read_text()
    assert "## From every start, on and off the lattice" in text
    report_main(["efficiency", "--runs", str(runs), "--out", str(tmp_path / "out")])
    assert "| robot_ready | wheeled | forward | 2 |" in (tmp_path / "out" / "efficiency.md").read_text()
    # make robot-ready's table: the job scored afterwards at latency 1 and on the randomised robot
    # (latency 2 left unscored: its column "-"), each cell the share / median / worst of the seeds
    from snake_dqn.run.evaluation import evaluate_run

    job = runs / "robot_ready" / "wheeled-forward"
    at_1 = evaluate_run(job, gait_figure=False, latency=1)
    randomized = evaluate_run(job, gait_figure=False, robot="randomized")
    report_main(["conditions", "--runs", str(runs), "--short", str(runs), "--out", str(tmp_path / "out")])
    row = next(
        line for line in (tmp_path / "out" / "conditions.md").read_text().splitlines()
        if line.startswith("| wheeled forward |")
    )  # fmt: skip
    seeds = [json.loads((job / f"seed_{s}" / "metrics.json").read_text())["eval"] for s in (100, 101)]

    def cell(values):
        share = sum(v >= 0.9 for v in values) / len(values)
        bold = "**" if share >= 0.9 else ""
        return f"{bold}{share:.2f}{bold} / {float(np.median(values)):.2f} / {min(values):.2f}"

    every = [min(m["fraction_all_starts_min"], m["fraction_off_lattice_min"]) for m in seeds]
    start_shape = [m["fraction_of_optimal"] for m in seeds]
    expected = [
        cell(start_shape),
        cell([m["fraction_all_starts_min"] for m in seeds]),
        cell(every),
        cell([r["fraction_of_optimal"] for r in at_1]),
        "-",
        cell([r["fraction_of_optimal"] for r in randomized]),
        cell(start_shape),  # --short: the same runs here
    ]
    assert row == "| wheeled forward | " + " | ".join(expected) + " |"
