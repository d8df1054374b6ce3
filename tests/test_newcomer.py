"""What a new user hits: the policy API on bad input, a network that no longer builds, conflicting
seed settings, what evaluate lists, free-form keys without +, a report of an unfinished sweep."""

import math
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from hydra_utils import QUICK, compose_train, train_in_process

import snake_dqn
from snake_dqn.run.config import ConfigError, free_form_as_adds, validate
from snake_dqn.run.preflight import check
from snake_dqn.train import train

REPO = Path(__file__).resolve().parents[1]
SHORT = ["agent.episodes=1", *QUICK[1:]]


@pytest.fixture(scope="session")
def runs(shared_folder):
    """One short run per engine (the torch one with the paper's network and with the null-action
    mask), trained once for the whole session; a test that writes into one copies it first."""

    def make(root):
        for name, overrides in {
            "fast": [],
            "torch": ["agent.engine=torch"],
            "masked": ["agent.mask_null_actions=true", "robot=wheeled"],
        }.items():
            train(compose_train([*SHORT, *overrides]), root / name)

    return shared_folder("newcomer_runs", make)


BAD = [
    ([0.0, 0.0], "shape (2,)"),
    ([0.0], "shape (1,)"),
    ([0.0] * 5, "shape (5,)"),
    ([math.nan] * 3, "obs[0]=nan is invalid: obs must not hold NaN"),
    ([0.0, math.inf, 0.0], "obs[1]=inf is invalid: obs must not hold NaN or infinity"),
    (np.zeros((1, 1)), "shape (1, 1)"),
    (np.zeros((2, 2, 3)), "shape (2, 2, 3)"),
    ([], "shape (0,)"),
    ([[0.0, 0.0], [0.0]], "expected numbers of shape (3,)"),
    ("abc", "expected numbers of shape (3,)"),
]


@pytest.mark.parametrize("engine", ["fast", "torch", "masked"])
@pytest.mark.parametrize("obs, message", BAD)
def test_the_policy_refuses_a_wrong_shape_or_nan_naming_the_expected_shape(runs, engine, obs, message):
    policy = snake_dqn.load_policy(runs / engine)
    for call in (policy, policy.q_values):
        with pytest.raises(ValueError) as refused:
            call(obs)
        assert message in str(refused.value)
        assert "(3,) or (batch, 3)" in str(refused.value) or "NaN" in message


@pytest.mark.parametrize("engine", ["fast", "torch", "masked"])
def test_the_policy_gives_one_action_per_observation(runs, engine):
    policy = snake_dqn.load_policy(runs / engine)
    box = policy.observation_space
    obs = np.random.default_rng(0).uniform(box.low, box.high, (6, 3))
    batch = policy(obs)
    assert batch.shape == (6,) and [policy(o) for o in obs] == batch.tolist()
    assert policy.q_values(obs).shape == (6, len(policy.q.action_values))
    assert np.array_equal(policy.q_values(obs[:1]), policy.q_values(obs[0]))


@pytest.mark.parametrize("engine", ["fast", "masked"])
def test_an_observation_outside_the_trained_box_is_answered_with_a_warning(runs, engine):
    """A joint angle past its limit, or theta past pi, is the network's extrapolation: the action
    comes with a warning naming the entry, its value and the box (a probe there may be on purpose)."""
    policy = snake_dqn.load_policy(runs / engine)
    box = policy.observation_space
    inside = (box.low + box.high) / 2
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        policy(inside)
    outside = inside.copy()
    outside[0] = box.high[0] + 1.0
    with pytest.warns(
        UserWarning, match=r"obs\[0\]=.* is outside the observation space the policy was trained on"
    ):
        action = policy(outside)
    assert action in range(len(policy.q.action_values))
    with warnings.catch_warnings():  # once per policy: a rollout loop is not flooded
        warnings.simplefilter("error")
        policy(outside)


def test_a_policy_whose_box_is_not_known_has_none_and_warns_of_nothing(runs):
    """A perturbed robot's training readings leave the env's box (pose noise on theta), so its
    policy has no box to hold observations to."""
    from snake_dqn.run.checkpoint import Policy, load_checkpoint, load_network

    network, kwargs = load_network(load_checkpoint(runs / "fast"))
    policy = Policy(network, kwargs, 0, 0, exact_box=False)
    assert policy.observation_space is None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        policy([3.0, 3.0, 9.0])


def _network_run(tmp_path, width: int) -> tuple[Path, Path]:
    """A torch-engine run of a network from a module outside the package (tmp_path/nets/mynet.py)."""
    nets = tmp_path / "nets"
    nets.mkdir(exist_ok=True)
    (nets / "mynet.py").write_text(
        "import torch.nn as nn\n\n\n"
        f"def mlp(n_inputs, n_state, n_actions, width={width}):\n"
        "    return nn.Sequential(nn.Linear(n_inputs, width), nn.ReLU(), nn.Linear(width, 1))\n"
    )
    return nets, tmp_path / "run"


def _evaluate(capsys, recwarn, run_dir) -> tuple[int, str]:
    """The evaluate command's main() in this process (the real command's one-line error:
    tests/test_train.py): the exit status and what it wrote to stderr. A warning fails the check,
    since the real command would print it as a line more."""
    from snake_dqn.apps.evaluate import main

    capsys.readouterr()
    recwarn.clear()
    with pytest.raises(SystemExit) as stopped:
        main([f"run_dir={run_dir}", "gait_figure=false"])
    assert not recwarn.list, [str(w.message) for w in recwarn.list]
    return stopped.value.code, capsys.readouterr().err


def test_evaluate_of_a_network_that_cannot_be_built_is_one_line(
    tmp_path, monkeypatch, capsys, recwarn, forget_mynet
):
    monkeypatch.delenv("HYDRA_FULL_ERROR", raising=False)
    nets, run_dir = _network_run(tmp_path, width=16)
    with monkeypatch.context() as trained_with_it:
        trained_with_it.syspath_prepend(str(nets))
        train(compose_train([*SHORT, "agent.engine=torch", "agent.network._target_=mynet.mlp"]), run_dir)
    sys.modules.pop("mynet")  # as a new process starts: the module neither loaded nor on the path

    code, err = _evaluate(capsys, recwarn, run_dir)
    assert code == 1
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert "agent.network._target_='mynet.mlp' cannot be built" in err
    assert "mynet" not in sys.modules

    _network_run(tmp_path, width=8)  # the module changed since training (and its size)
    monkeypatch.syspath_prepend(str(nets))
    code, err = _evaluate(capsys, recwarn, run_dir)
    assert code == 1
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert "no longer matches the weights this run trained" in err and "size mismatch" in err


def test_seeds_and_a_different_n_seeds_are_refused_naming_both():
    with pytest.raises(ConfigError, match=r"seeds=\[5, 6\] is invalid: conflicts with n_seeds=3"):
        validate(compose_train(["n_seeds=3", "seeds=[5,6]"]))
    validate(compose_train(["n_seeds=2", "seeds=[5,6]"]))  # the same seeds said twice
    validate(compose_train(["seeds=[5,6]"]))


def test_the_experiments_n_seeds_and_a_seed_list_conflict_before_anything_is_made(tmp_path):
    sweep = tmp_path / "sweep"
    command = [
        sys.executable,
        "-m",
        "snake_dqn.train",
        "+experiment=reliable",
        "+pair=swimmer-forward",
        "seeds=[5,6]",
        f"hydra.sweep.dir={sweep}",
    ]
    refused = subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=120)
    assert refused.returncode == 1 and refused.stderr.count("\n") == 1, refused.stderr
    assert "seeds=[5, 6] is invalid: conflicts with n_seeds=32" in refused.stderr
    assert not sweep.exists()


def test_a_free_form_key_takes_the_plain_form_and_the_run_says_what_it_wrote(tmp_path, monkeypatch, capsys):
    """A free-form key without its +; the console of that run (the command's main() in this
    process): the optimal policy's displacement with its unit, the files written, and the final
    JSON introduced, each of its evaluation fields documented in docs/training.md."""
    import json

    argv = ["agent.engine=torch", "agent.network._target_=snake_dqn.networks.layernorm.layernorm_mlp"]
    assert free_form_as_adds(argv)[1] == f"++{argv[1]}"
    assert free_form_as_adds(["+agent.network.width=3", "agent.lr=0.1"]) == [
        "+agent.network.width=3",
        "agent.lr=0.1",
    ]
    check([*free_form_as_adds(argv), f"hydra.run.dir={tmp_path / 'run'}"])  # composes and validates
    run_dir = tmp_path / "cli"  # the command's main() over these arguments, in this process
    code, stdout, stderr = train_in_process(monkeypatch, capsys, *argv, *SHORT, f"hydra.run.dir={run_dir}")
    assert code == 0, stderr
    assert (run_dir / "metrics.json").is_file()
    console = stdout + stderr
    optimum = json.loads((run_dir / "metrics.json").read_text())["optimal"]["progress"]
    assert f"the optimal policy moves {optimum:.4g} length units in the 40 s evaluation" in console
    assert "swimmer forward: seed 0, fraction of the optimal policy median" in console
    (wrote,) = [line for line in console.splitlines() if " - wrote " in line]
    assert wrote.endswith("wrote checkpoint.pt, metrics.json, rollout.csv, tb/, train.log")
    lines = stdout.strip().splitlines()
    assert "each seed's final evaluation" in lines[-2]
    final = json.loads(lines[-1])
    assert set(json.loads((run_dir / "metrics.json").read_text())["eval"]) <= set(final)
    documented = (REPO / "docs" / "training.md").read_text()
    extra = {"robot", "task", "seed", "wall_seconds", "duration"}
    assert [key for key in final if key not in extra and f"`{key}`" not in documented] == []


def test_evaluate_lists_the_files_this_call_wrote(runs, tmp_path):
    from snake_dqn.run.evaluation import evaluate_run

    run_dir = tmp_path / "fast"
    shutil.copytree(runs / "fast", run_dir)
    (first,) = evaluate_run(run_dir, 20, gait_figure=True)
    assert first["written"] == ["gait.png", "metrics.json", "rollout.csv"]
    (second,) = evaluate_run(run_dir, 20, gait_figure=False)
    assert second["written"] == ["metrics.json", "rollout.csv"]  # gait.png is the first call's
    assert (Path(second["outputs"]) / "gait.png").is_file()
    assert not list(run_dir.glob(".eval_*"))


def test_the_report_of_a_sweep_with_no_finished_job_warns_of_nothing(tmp_path):
    from snake_dqn.report.study import study_report

    job = tmp_path / "sweep" / "task=forward"
    (job / ".hydra").mkdir(parents=True)
    (job / ".hydra" / "config.yaml").write_text(
        "robot:\n  name: swimmer\ntask:\n  name: forward\ntag: null\n"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        path, failed = study_report(tmp_path / "sweep", tmp_path / "report", "Sweep", "sweep")
    assert failed and "no metrics.json" in path.read_text()


def test_the_sweep_report_labels_rows_by_what_varies(runs, tmp_path):
    import shutil

    from omegaconf import OmegaConf

    from snake_dqn.report.study import study_report

    for engine in ("fast", "torch"):
        job = tmp_path / "sweep" / f"agent.episodes=1,agent.engine={engine},robot=swimmer"
        shutil.copytree(runs / engine, job)
        cfg = compose_train([*SHORT] + (["agent.engine=torch"] if engine == "torch" else []))
        (job / ".hydra").mkdir()
        OmegaConf.save(cfg, job / ".hydra" / "config.yaml")
    path, failed = study_report(tmp_path / "sweep", tmp_path / "report", "Sweep", "sweep")
    rows = [line.split(" | ")[0] for line in path.read_text().splitlines() if line.startswith("| agent")]
    assert not failed and sorted(set(rows)) == ["| agent.engine=fast", "| agent.engine=torch"], rows


@pytest.mark.parametrize("shape", [(1, 1, 1), (1, 2, 5), (2, 1, 3)])
def test_the_compiled_q_function_refuses_an_input_it_would_read_past(runs, shape):
    q = snake_dqn.load_policy(runs / "fast").q
    with pytest.raises(ValueError, match=r"expected \(1, batch, 3\)"):
        q.all_q_values(np.zeros(shape, dtype=np.float32))
    assert q.all_q_values(np.zeros((1, 2, 3), dtype=np.float32)).shape == (1, 2, len(q.action_values))


def test_the_command_a_stopped_run_names_is_this_interpreter_as_the_shell_would_find_it(
    tmp_path, monkeypatch
):
    """`python` only when the shell's `python` is this interpreter (an activated venv); else its path,
    relative from a folder that holds it (the clone's .venv/bin/python), absolute from elsewhere:
    pasted into a shell without the venv, the command does not fall to a Python without the package."""
    import os
    import sys

    from snake_dqn.apps.train import python_command

    exe = os.path.abspath(sys.executable)
    monkeypatch.setenv("PATH", os.path.dirname(exe))
    assert python_command() == ("python" if os.path.basename(exe) == "python" else exe)
    monkeypatch.setenv("PATH", str(tmp_path))  # no python there
    monkeypatch.chdir(tmp_path)
    assert python_command() == exe
    monkeypatch.chdir(Path(exe).parents[2])  # the folder that holds the venv
    assert python_command() == os.path.relpath(exe)


def test_the_config_line_outside_a_hydra_job_and_with_several_seeds(tmp_path):
    """train(cfg, run_dir) without the command line: no overrides to name, no Hydra folder; several
    seeds: their TensorBoard folders are per seed."""
    from snake_dqn.run.harness import config_line

    (tmp_path / ".hydra").mkdir()
    (tmp_path / ".hydra" / "config.yaml").write_text("a: 1\n")  # not a Hydra job's: not named
    assert config_line(tmp_path, [0], None, False) == (
        "the whole of it in TensorBoard's hyperparameters text (tb/), checkpoint.pt (resolved)"
    )
    line = config_line(tmp_path, [3, 4], ["robot=swimmer"], True)
    assert line.startswith("resumed from the run started with the overrides robot=swimmer; ")
    assert "(seed_<s>/tb/)" in line and ".hydra" not in line
    from snake_dqn.apps.train import _seeds_text

    texts = [_seeds_text(s) for s in ([7], [100, 101, 102], [0, 5])]
    assert texts == ["seed 7", "seeds 100-102", "seeds [0, 5]"]
