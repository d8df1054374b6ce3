"""The training app end to end: outputs, TensorBoard, determinism, seed batches, kill and resume."""

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra_utils import QUICK, compose_train, train_in_process
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from snake_dqn.run.evaluation import evaluate_run
from snake_dqn.train import train

REPO = Path(__file__).resolve().parents[1]
TIMING_KEYS = {"wall_seconds", "iterations_per_second", "peak_memory_mb"}  # of the process, not the run


def run(tmp_path, name, overrides):
    cfg = compose_train(QUICK + list(overrides))
    return cfg, train(cfg, tmp_path / name)


def weights(run_dir):
    return torch.load(Path(run_dir) / "checkpoint.pt", weights_only=False)["agent"]["q"]


def comparable(metrics):
    return {k: v for k, v in metrics.items() if k not in TIMING_KEYS | {"n_seeds_in_process"}}


@pytest.fixture(scope="session")
def swimmer_run(shared_folder):
    """QUICK's swimmer forward run, seed 0, trained once for the session: the tests that only read a
    run read it; one that writes into it copies it first (a_copy)."""
    return shared_folder("swimmer_forward_seed0", lambda folder: run(folder.parent, folder.name, []))


def a_copy(run_dir: Path, tmp_path: Path) -> Path:
    return Path(shutil.copytree(run_dir, tmp_path / "a"))


def test_outputs_and_tensorboard_tags(tmp_path):
    cfg, (metrics,) = run(
        tmp_path, "a", ["robot=wheeled", "task=rotate_left", "seed=3", "write_gait_figure=true"]
    )
    out = tmp_path / "a"
    for name in ("metrics.json", "checkpoint.pt", "rollout.csv", "gait.png", "learning_curve.png"):
        assert (out / name).is_file(), name
    saved = json.loads((out / "metrics.json").read_text())
    assert saved == json.loads(json.dumps(metrics))
    assert {
        "robot",
        "task",
        "seed",
        "iterations",
        "wall_seconds",
        "iterations_per_second",
        "final_epsilon",
        "eval",
    } <= set(saved)
    assert saved["iterations"] == 200 and saved["seed"] == 3 and saved["robot"] == "wheeled"
    assert 100 < saved["peak_memory_mb"] < 8000  # this process's own peak: torch alone is 100+ MB
    assert set(saved["eval"]) == {
        "duration",
        "dx",
        "dy",
        "dtheta",
        "progress",
        "fraction_of_optimal",
        "q_error",
        "steady_rate",
        "steady_fraction",
        "fraction_all_starts_min",
        "fraction_all_starts_mean",
        "fraction_by_start",
    }
    assert saved["eval"]["duration"] == 40
    assert saved["eval"]["progress"] == pytest.approx(saved["eval"]["dtheta"])
    assert saved["eval"]["fraction_of_optimal"] == pytest.approx(
        saved["eval"]["progress"] / saved["optimal"]["progress"]
    )
    assert [e["iteration"] for e in saved["eval_history"]] == [50, 100, 150, 200]
    with (out / "rollout.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["t", "x", "y", "theta", "alpha1", "alpha2", "action", "alpha_dot1", "alpha_dot2"]
    assert len(rows) == 21  # 40 s at 2 s per action, plus the start
    assert float(rows[-1]["theta"]) - float(rows[0]["theta"]) == pytest.approx(saved["eval"]["dtheta"])

    events = EventAccumulator(str(out / "tb"), size_guidance={"scalars": 0, "tensors": 0})
    events.Reload()
    scalars = set(events.Tags()["scalars"])
    expected = {
        "charts/episodic_return",
        "charts/epsilon",
        "charts/SPS",
        "losses/td_loss",
        "losses/q_values",
        "eval/dx",
        "eval/dy",
        "eval/dtheta",
        "eval/fraction_of_optimal",
        "eval/q_error",
    }
    assert expected <= scalars
    assert [e.step for e in events.Scalars("eval/dtheta")] == [50, 100, 150, 200]
    assert events.Scalars("eval/dtheta")[-1].value == pytest.approx(saved["eval"]["dtheta"], rel=1e-5)
    assert [e.step for e in events.Scalars("charts/episodic_return")] == [100, 200]
    assert events.Scalars("charts/epsilon")[0].value == pytest.approx(0.99954**9, rel=1e-6)
    assert "hyperparameters/text_summary" in events.Tags()["tensors"]
    assert "_hparams_/session_start_info" in events.PluginTagToContent("hparams")
    assert events.Scalars("hparam/eval_dtheta")[0].value == pytest.approx(saved["eval"]["dtheta"], rel=1e-5)


def test_same_seed_same_run_and_different_seeds_differ(tmp_path, swimmer_run):
    """Seed 0 trained here and in the session's shared run (possibly in another xdist worker's
    process): the same run, to the last weight; seed 1 differs."""
    a = json.loads((swimmer_run / "metrics.json").read_text())
    _, (b,) = run(tmp_path, "b", ["seed=0"])
    _, (c,) = run(tmp_path, "c", ["seed=1"])
    assert comparable(a) == comparable(json.loads(json.dumps(b)))
    for key, value in weights(swimmer_run).items():
        assert torch.equal(value, weights(tmp_path / "b")[key]), key
    assert comparable(json.loads(json.dumps(b))) != comparable(json.loads(json.dumps(c)))
    assert not torch.equal(weights(tmp_path / "b")["weights.0"], weights(tmp_path / "c")["weights.0"])


def test_seed_k_of_a_seed_batch_reproduces_the_single_run(tmp_path):
    _, batch = run(tmp_path, "batch", ["seeds=[0,1,2]", "robot=wheeled"])
    _, (single,) = run(tmp_path, "single", ["seed=1", "robot=wheeled"])
    assert [m["seed"] for m in batch] == [0, 1, 2]
    assert (tmp_path / "batch" / "seed_1" / "metrics.json").is_file()
    assert (tmp_path / "batch" / "seed_2" / "tb").is_dir()
    one = batch[1]
    for key in ("dx", "dy", "dtheta"):
        assert one["eval"][key] == pytest.approx(single["eval"][key], abs=1e-4)
    np.testing.assert_allclose(one["episode_returns"], single["episode_returns"], rtol=1e-4)
    stacked, alone = weights(tmp_path / "batch"), weights(tmp_path / "single")
    for key, value in alone.items():
        if key.startswith(("weights", "biases")):
            torch.testing.assert_close(stacked[key][1], value[0], rtol=1e-4, atol=1e-5)
    assert batch[0]["eval"] != batch[1]["eval"]


def train_command(run_dir, *overrides):
    return [sys.executable, "-m", "snake_dqn.train", f"hydra.run.dir={run_dir}", *overrides]


LONG = [
    "agent.episodes=2",
    "agent.iterations_per_episode=300",
    "checkpoint_every=100",
    "eval_every=100",
    "progress=false",
    "write_gait_figure=false",
    "task.eval_duration=40",
    "seed=5",
]


def test_sigkill_and_resume_ends_identical_to_an_uninterrupted_run(tmp_path, monkeypatch, capsys):
    killed = tmp_path / "killed"
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    process = subprocess.Popen(
        train_command(killed, *LONG), cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    checkpoint = killed / "checkpoint.pt"
    deadline = time.monotonic() + 120
    while not checkpoint.exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    assert process.returncode == -signal.SIGKILL
    saved_at = torch.load(checkpoint, weights_only=False)["progress"]["iteration"]
    assert 0 < saved_at < 600 and not (killed / "metrics.json").exists()

    # resumed by the command's main() in this process (the killed run was a process of its own)
    code, _, stderr = train_in_process(monkeypatch, capsys, *train_command(killed, *LONG, "resume=true")[3:])
    assert code == 0, stderr
    straight = train(compose_train(LONG), tmp_path / "straight")[0]
    after = json.loads((killed / "metrics.json").read_text())
    assert comparable(after) == comparable(json.loads(json.dumps(straight)))
    for key, value in weights(tmp_path / "straight").items():
        assert torch.equal(value, weights(killed)[key]), key
    # TensorBoard shows each iteration once: purge_step dropped what the killed run logged
    # past its checkpoint.
    events = EventAccumulator(str(killed / "tb"))
    events.Reload()
    steps = [e.step for e in events.Scalars("eval/dx")]
    assert steps == sorted(set(steps)) == list(range(100, 601, 100))


def test_bad_config_exits_before_any_work_and_leaves_no_run_directory(tmp_path, monkeypatch, capsys):
    run_dir = tmp_path / "bad"
    code, _, stderr = train_in_process(monkeypatch, capsys, f"hydra.run.dir={run_dir}", "agent.lr=-0.5")
    assert code != 0
    assert "agent.lr=-0.5" in stderr
    assert not run_dir.exists()


def test_evaluate_a_saved_run(tmp_path, swimmer_run):
    a_copy(swimmer_run, tmp_path)  # evaluate_run writes eval_<duration>s/ into the run
    (result,) = evaluate_run(tmp_path / "a", duration=80)
    assert result["duration"] == 80 and result["iteration"] == 200
    assert (tmp_path / "a" / "eval_80s" / "rollout.csv").is_file()
    saved = json.loads((tmp_path / "a" / "metrics.json").read_text())
    first_40s = evaluate_run(tmp_path / "a", duration=40, gait_figure=False, video=True)[0]
    from PIL import Image

    with Image.open(tmp_path / "a" / "eval_40s" / "rollout.gif") as gif:
        assert gif.n_frames == 11  # the start and ten 4 s actions
    assert first_40s["dx"] == pytest.approx(saved["eval"]["dx"])
    with pytest.raises(ValueError, match="run_dir"):
        evaluate_run(tmp_path / "missing")


def test_console_scripts_work_from_any_directory(tmp_path):
    scripts = Path(sys.executable).parent
    shown = subprocess.run(
        [str(scripts / "snake-dqn-train"), "robot=wheeled", "--cfg", "job"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert shown.returncode == 0, shown.stderr
    assert "name: wheeled" in shown.stdout
    usage = subprocess.run(
        [str(scripts / "snake-dqn-evaluate")], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    assert usage.returncode != 0 and "run_dir is required" in usage.stderr


def test_exploding_values_stop_the_run_naming_lr_and_keep_the_last_good_checkpoint(tmp_path):
    from snake_dqn.run.harness import TrainingDiverged

    cfg = compose_train(
        [
            "agent.lr=1e9",
            "agent.episodes=2",
            "agent.iterations_per_episode=100",
            "checkpoint_every=50",
            "write_gait_figure=false",
        ]
    )
    with pytest.raises(TrainingDiverged, match=r"agent\.lr=1000000000\.0 is likely too large"):
        train(cfg, tmp_path)
    saved = torch.load(tmp_path / "checkpoint.pt", weights_only=False)
    assert saved["progress"]["iteration"] == 50
    assert all(torch.isfinite(v).all() for v in saved["agent"]["q"].values())


def test_evaluate_cli_errors_are_one_line_naming_key_and_value(tmp_path, swimmer_run, monkeypatch, capsys):
    """Each error through snake_dqn.evaluate's main() in this process; the first, and --help, through
    the real snake-dqn-evaluate too."""
    from snake_dqn.apps.evaluate import main as evaluate_main

    damaged = tmp_path / "damaged"
    damaged.mkdir()
    (damaged / "checkpoint.pt").write_bytes((swimmer_run / "checkpoint.pt").read_bytes()[:500])
    sweep = tmp_path / "sweep"
    for job in ("task=forward", "task=backward"):
        (sweep / job).mkdir(parents=True)
        (sweep / job / "checkpoint.pt").write_bytes((swimmer_run / "checkpoint.pt").read_bytes())
    bare = sweep / "task=forward" / "tb"
    bare.mkdir()  # a folder with no run in it or below it
    inside = sweep / "task=forward" / "seed_0"  # a checkpoint inside a run: not another run
    inside.mkdir()
    (inside / "checkpoint.pt").write_bytes(b"")
    scripts = Path(sys.executable).parent
    cases = {
        "run_dir=/nonexistent": "run_dir='/nonexistent' is not a directory",
        "run_dir=": "run_dir= is empty: give a run's folder, e.g. run_dir=outputs/my-run\n",
        f"run_dir={sweep}": f"holds no checkpoint.pt, but 2 runs below it do, as a sweep's jobs: take "
        f"one of them, e.g. run_dir='{sweep / 'task=backward'}'\n",
        f"run_dir={bare}": f"run_dir='{bare}' holds no checkpoint.pt\n",
        f"run_dir={damaged}": "is not a checkpoint of this package, or is damaged",
        f"run_dir={swimmer_run} duration=-5": "duration=-5.0 is invalid",
        f"run_dir={swimmer_run} speed=3": "speed=3 is not a key",
        f"run_dir={swimmer_run} vidio=true": "vidio=true is not a key (did you mean video?",
    }
    monkeypatch.delenv("HYDRA_FULL_ERROR", raising=False)
    before = sorted(p.name for p in swimmer_run.iterdir())
    for args, message in cases.items():
        capsys.readouterr()
        with pytest.raises(SystemExit) as stopped:
            evaluate_main(args.split())
        err = capsys.readouterr().err
        assert stopped.value.code == 1 and message in err, (args, err)
        assert err.count("\n") == 1 and "Traceback" not in err
    assert sorted(p.name for p in swimmer_run.iterdir()) == before  # nothing written
    args, message = next(iter(cases.items()))
    out = subprocess.run(
        [str(scripts / "snake-dqn-evaluate"), *args.split()], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 1 and message in out.stderr, (args, out.stderr)
    assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    shown = subprocess.run([str(scripts / "snake-dqn-evaluate"), "--help"], capture_output=True, text=True)
    assert shown.returncode == 0 and "duration" in shown.stdout


def test_load_policy_acts_in_a_plain_gymnasium_loop(tmp_path):
    import gymnasium as gym

    import snake_dqn

    run(tmp_path, "a", ["robot=swimmer", "task=forward", "seeds=[3,4]"])
    policy = snake_dqn.load_policy(tmp_path / "a", seed=4)
    env = gym.make("snake_dqn/Swimmer-v0", task="forward")
    obs, _ = env.reset(seed=0, options={"alpha": [0.0, 0.0], "theta": 0.0})
    dx = 0.0
    for _ in range(10):  # 40 s, the run's evaluation
        obs, _, _, _, info = env.step(policy(obs))
        dx += info["dx"]
    saved = json.loads((tmp_path / "a" / "seed_4" / "metrics.json").read_text())
    assert dx == pytest.approx(saved["eval"]["dx"], abs=1e-6)
    batch = policy(np.zeros((5, 3), dtype=np.float32))
    assert batch.shape == (5,) and isinstance(policy(obs), int)


def test_resume_takes_the_runs_config_and_refuses_what_would_mix_runs(tmp_path, monkeypatch, capsys):
    run_dir = tmp_path / "w"
    short = [
        "agent.episodes=1",
        "agent.iterations_per_episode=200",
        "write_gait_figure=false",
        "progress=false",
    ]
    # the run and its resume through main() in this process (the real command resumes in
    # test_sigkill_and_resume_... and in tests/test_interrupt.py)
    code, _, stderr = train_in_process(
        monkeypatch, capsys, *train_command(run_dir, "robot=wheeled", *short)[3:]
    )
    assert code == 0, stderr
    # No robot= on the command line: the run continues as the wheeled run it was, with a larger budget.
    code, _, stderr = train_in_process(
        monkeypatch, capsys, *train_command(run_dir, "resume=true", "agent.episodes=2")[3:]
    )
    assert code == 0, stderr
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert metrics["robot"] == "wheeled" and metrics["iterations"] == 400
    assert "robot=wheeled" in (run_dir / ".hydra" / "overrides.yaml").read_text()
    refusals = (
        ("robot=swimmer", "robot.name='swimmer' is invalid on resume"),
        ("agent.lr=0.001", "agent.lr=0.001 is invalid on resume"),
        ("seed=3", "invalid on resume"),
        ("agent.episodes=1", "agent.episodes=1 is invalid on resume: 200 iterations is below the 400"),
    )
    # each refusal through main() in this process (the preflight refuses before Hydra runs), the first
    # through the real command too
    for override, message in refusals:
        code, _, stderr = train_in_process(
            monkeypatch, capsys, *train_command(run_dir, "resume=true", override)[3:]
        )
        assert code == 1 and message in stderr, (override, stderr)
    override, message = refusals[0]
    refused = subprocess.run(
        train_command(run_dir, "resume=true", override), cwd=REPO, capture_output=True, text=True
    )
    assert refused.returncode == 1 and message in refused.stderr, (override, refused.stderr)
    assert json.loads((run_dir / "metrics.json").read_text())["iterations"] == 400  # untouched


def test_resume_without_a_checkpoint_deletes_nothing(tmp_path, monkeypatch, capsys):
    """Through main() in this process: the refusal comes before Hydra runs (the real command's
    refusals: tests/test_command_line.py)."""
    mine = tmp_path / "mine"
    (mine / ".hydra").mkdir(parents=True)
    (mine / "notes.log").write_text("my notes")
    time.sleep(1.1)  # older than the run
    code, _, stderr = train_in_process(monkeypatch, capsys, *train_command(mine, "resume=true")[3:])
    assert code == 1 and "no " in stderr and "checkpoint.pt" in stderr
    assert (mine / "notes.log").read_text() == "my notes"


def test_help_documents_every_key_of_the_schema(monkeypatch, capsys):
    import dataclasses

    from snake_dqn.run.config import AgentConfig, RobotConfig, TaskConfig, TrainConfig, field_docs

    docs = field_docs()
    expected = {
        f"{p}{f.name}"
        for p, s in (("robot.", RobotConfig), ("task.", TaskConfig), ("agent.", AgentConfig))
        for f in dataclasses.fields(s)
    }
    expected |= {f.name for f in dataclasses.fields(TrainConfig) if f.name not in ("robot", "task", "agent")}
    assert expected <= set(docs) and all(docs[k] for k in expected), sorted(
        k for k in expected if not docs.get(k)
    )
    code, stdout, _ = train_in_process(monkeypatch, capsys, "--help")  # the command's main() here
    assert code == 0
    for key in ("agent.double", "agent.symmetry", "robot.t_interval", "n_seeds"):
        assert f"  {key} " in stdout and docs[key] in stdout
    assert "agent.episodes x agent.iterations_per_episode" in stdout


def test_peak_memory_is_the_process_own_not_a_large_parents():
    """getrusage's ru_maxrss survives fork and execve: a run started from a large process (the bench)
    read its parent's peak. The harness reads the process's own high-water mark."""
    import subprocess
    import sys

    from snake_dqn.run.harness import peak_memory_mb

    ballast = np.ones(400 * 2**20 // 8)  # this process: 400 MB more than the child will ever use
    ballast[::4096] = 2.0  # touch every page
    code = "from snake_dqn.run.harness import peak_memory_mb; print(peak_memory_mb())"
    child = float(
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    )
    assert child < peak_memory_mb() - 300
    del ballast


def test_the_animation_text_sits_beside_the_path_not_over_it():
    from snake_dqn.analysis.animation import animation_figure
    from snake_dqn.envs import SnakeEnv

    env = SnakeEnv(robot="swimmer", task="forward")
    n = 12
    t = np.arange(n) * 4.0
    rollout = {
        "t": t,
        "x": np.linspace(0, 5, n)[None],
        "y": np.zeros((1, n)),
        "theta": np.zeros((1, n)),
        "alpha": np.zeros((1, n, 2)),
    }
    fig, ax, label, draw = animation_figure(env.robot, rollout, 0, "test")
    for i in (0, n - 1):
        draw(i)
        fig.canvas.draw()
        box, plane = label.get_window_extent(), ax.get_window_extent()
        assert box.width > 0 and not box.overlaps(plane)


def test_a_training_computes_on_its_torch_threads_and_puts_every_count_back(tmp_path):
    """torch_threads sets torch's threads and the loaded BLAS libraries' (numpy's and scipy's
    OpenBLAS) for the training, whatever the process had (two here), and puts them back after it."""
    import scipy.linalg  # noqa: F401  (its own OpenBLAS loaded before, so that both are checked)
    import torch
    from learners_for_tests import ThreadsSeenLearner
    from threadpoolctl import threadpool_info, threadpool_limits

    def blas_threads():
        return sorted({i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"})

    learner = "+agent.learner={_target_: learners_for_tests.ThreadsSeenLearner}"
    ThreadsSeenLearner.seen.clear()
    before = torch.get_num_threads()
    try:
        with threadpool_limits(limits=2, user_api="blas"):
            torch.set_num_threads(2)
            assert blas_threads() == [2]
            train(compose_train([*QUICK, learner, "torch_threads=3"]), tmp_path / "run")
            assert (blas_threads(), torch.get_num_threads()) == ([2], 2), "the training left them changed"
    finally:
        torch.set_num_threads(before)
    assert ThreadsSeenLearner.seen == [(3, [3])]


def test_a_blas_library_loaded_during_a_training_starts_on_its_threads():
    """scipy's OpenBLAS loads at the yardstick's first solve, inside the training: compute_threads
    sets the variables it reads as it loads (OMP_NUM_THREADS=1, which the suite sets, is below them
    in OpenBLAS's order), and puts them back after."""
    probe = (
        "import json, os, numpy\n"
        "from threadpoolctl import threadpool_info\n"
        "from snake_dqn.common.threads import compute_threads\n"
        "with compute_threads(2):\n"
        "    import scipy.linalg\n"
        "    seen = sorted(i['num_threads'] for i in threadpool_info() if i['user_api'] == 'blas')\n"
        "print(json.dumps([seen, os.environ.get('OPENBLAS_NUM_THREADS')]))\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
    env["OMP_NUM_THREADS"] = "1"  # what scipy's OpenBLAS would start on without the block's variables
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, check=True)
    assert json.loads(done.stdout.strip().splitlines()[-1]) == [[2, 2], None]
