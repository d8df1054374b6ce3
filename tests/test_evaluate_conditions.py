"""`python -m snake_dqn.evaluate` in another condition than the run's own: at a latency (task.latency),
on the randomised robot (robot=randomized), from every start and off the lattice (every_start,
off_lattice_starts); each checked against the exact single env or the training's own evaluation, and
bad input named before any rollout."""

import json
import shutil

import numpy as np
import pytest
from hydra_utils import compose_train

from snake_dqn.common.errors import UsageError
from snake_dqn.run.evaluation import evaluate_run

RUN = [
    "robot=swimmer",
    "task=forward",
    "+variant=reliable",
    "agent.iterations_per_episode=50",
    "agent.replay_start=20",
    "eval_every=0",
    "checkpoint_every=0",
    "progress=false",
    "write_gait_figure=false",
    "task.eval_duration=40",
]
SEEDS = (3, 4)


@pytest.fixture(scope="module")
def varied_run(shared_folder):
    """Two seeds trained over latencies drawn from {0, 1, 2}, scored at the end from every start and
    one start off the lattice."""
    from snake_dqn.train import train

    def make(folder):
        options = [*RUN, "task.latency_choices=[0,1,2]", "agent.episodes=2", "seeds=[3,4]"]
        train(compose_train([*options, "eval_off_lattice_starts=1"]), folder)

    return shared_folder("evaluate_latency_choices", make)


@pytest.fixture
def run(varied_run, tmp_path):
    """A copy of the run to write evaluations into."""
    shutil.copytree(varied_run, tmp_path / "run")
    return tmp_path / "run"


def trained_eval(run, seed: int) -> dict:
    return json.loads((run / f"seed_{seed}" / "metrics.json").read_text())["eval"]


def read_rollout(path) -> dict:
    rows = np.genfromtxt(path, delimiter=",", names=True)
    return {name: rows[name] for name in rows.dtype.names}


def test_at_each_latency_the_rollout_is_the_exact_env_running_each_choice_k_steps_late(run):
    from snake_dqn.analysis.oracle import PAPER_GAMMA, optimal_rollout, reference_kwargs
    from snake_dqn.envs import SnakeVectorEnv
    from snake_dqn.run.config import env_kwargs

    kwargs = env_kwargs(compose_train(RUN))
    best = optimal_rollout(reference_kwargs(kwargs), 40.0, PAPER_GAMMA)
    optimal = best["x"][0, -1] - best["x"][0, 0]
    for k in (0, 1, 2):
        results = evaluate_run(run, gait_figure=False, latency=k)
        for result, seed in zip(results, SEEDS):
            assert result["outputs"].endswith("eval_40s" if k == 0 else f"eval_40s_latency{k}")
            assert result["latency"] == k and ("delay_optimum_fraction" in result) == (k > 0)
            recorded = read_rollout(f"{result['outputs']}/rollout.csv")
            chosen = recorded["action"].astype(int)[1:]  # row 0 is the start (action -1)
            exact = SnakeVectorEnv(1, max_episode_steps=None, **kwargs)
            exact.reset(seed=0, options={"alpha": np.zeros(2), "theta": 0.0})
            x = [exact.pose[0, 0]]
            for t in range(len(chosen)):  # the first k actions hold the joints still
                if t >= k:
                    exact.step(np.array([chosen[t - k]]))
                x.append(exact.pose[0, 0])
            np.testing.assert_allclose(recorded["x"], x, atol=1e-9)
            assert result["fraction_of_optimal"] == pytest.approx((x[-1] - x[0]) / optimal, abs=1e-9)
            # the command's figure is the training's final one at that latency
            by_latency = trained_eval(run, seed)["fraction_by_latency"][str(k)]
            assert result["fraction_of_optimal"] == pytest.approx(by_latency, abs=1e-12)


def test_from_every_start_and_off_the_lattice_as_the_training_scored_it(run):
    from snake_dqn.analysis.oracle import PAPER_GAMMA, optimal_rollout, reference_kwargs
    from snake_dqn.envs import SnakeEnv
    from snake_dqn.run.checkpoint import load_policy
    from snake_dqn.run.config import env_kwargs

    results = evaluate_run(run, gait_figure=False, every_start=True, off_lattice_starts=1)
    for result, seed in zip(results, SEEDS):
        trained = trained_eval(run, seed)
        for key in ("fraction_by_start", "fraction_all_starts_min", "fraction_off_lattice_min"):
            assert json.dumps(result[key]) == json.dumps(trained[key])
        assert len(result["fraction_by_off_lattice_start"]) == len(result["off_lattice_starts"]) == 1
    # one seed from every lattice start in the single exact env, its observation written out here:
    # the robot's state, two empty pending slots and the latency 0
    kwargs, policy = env_kwargs(compose_train(RUN)), load_policy(run, seed=4)
    scored = 0
    for start, fraction in zip(results[1]["starts"], results[1]["fraction_by_start"]):
        env = SnakeEnv(**kwargs)
        obs, info = env.reset(options={"alpha": np.array(start), "theta": 0.0})
        x0 = info["x"]
        for _ in range(10):
            obs, _, _, _, info = env.step(policy(np.concatenate([obs, np.zeros(5)])))
        best = optimal_rollout(reference_kwargs(kwargs), 40.0, PAPER_GAMMA, np.array(start))
        most = best["x"][0, -1] - best["x"][0, 0]
        if most <= 0:  # the optimum makes no progress from there in 40 s: no fraction
            assert fraction is None
            continue
        assert fraction == pytest.approx((info["x"] - x0) / most, abs=1e-9)
        scored += 1
    assert scored >= 5


def test_on_the_randomised_robot_reproducibly_and_apart_from_the_exact_one(run):
    exact = evaluate_run(run, gait_figure=False)
    randomized = evaluate_run(run, gait_figure=False, robot="randomized")
    again = evaluate_run(run, gait_figure=False, robot="randomized")
    # a run trained exact: +variant=randomized's ranges
    assert randomized[0]["randomize"] == {
        "velocity_scale": [0.8, 1.2],
        "velocity_noise": [0.0, 0.2],
        "pose_noise": [0.0, 0.2],
    }
    assert exact[0]["randomize"] == {} and randomized[0]["outputs"].endswith("eval_40s_randomized")
    assert [r["dx"] for r in randomized] == [r["dx"] for r in again]
    assert any(r["dx"] != e["dx"] for r, e in zip(randomized, exact))  # another robot moved


@pytest.fixture(scope="module")
def fixed_runs(shared_folder):
    """Tiny runs trained at latency 0 and at a fixed latency of 1, delay-aware."""
    from snake_dqn.train import train

    def make(folder):
        for name, latency in (("plain", 0), ("fixed", 1)):
            options = [*RUN, "agent.episodes=1", "agent.iterations_per_episode=30", f"task.latency={latency}"]
            train(compose_train([*options, "seed=0"]), folder / name)

    return shared_folder("evaluate_fixed_latency", make)


def test_a_run_without_pending_actions_runs_delay_unaware_and_a_fixed_one_only_at_its_latency(
    fixed_runs, tmp_path
):
    shutil.copytree(fixed_runs, tmp_path / "runs")
    (plain,) = evaluate_run(tmp_path / "runs" / "plain", gait_figure=False, latency=2)
    assert plain["latency"] == 2 and plain["outputs"].endswith("eval_40s_latency2")
    recorded = read_rollout(f"{plain['outputs']}/rollout.csv")
    np.testing.assert_array_equal(recorded["x"][:3], 0.0)  # two actions held still
    with pytest.raises(UsageError) as error:
        evaluate_run(tmp_path / "runs" / "fixed", gait_figure=False, latency=2)
    assert str(error.value).startswith(
        "task.latency=2 is invalid: this run's observation carries 1 pending action(s)"
    )


@pytest.mark.parametrize(
    "arguments,message",
    [
        ({"latency": 3}, "task.latency=3 is invalid: this run's observation carries up to 2 pending"),
        ({"latency": -1}, "task.latency=-1 is invalid: a whole number of actions >= 0"),
        ({"robot": "wobbly"}, "robot='wobbly' is invalid: one of ['exact', 'randomized']"),
        ({"off_lattice_starts": 8}, "off_lattice_starts=8 is invalid: it applies with every_start=true"),
        ({"every_start": "yes"}, "every_start='yes' is invalid: must be true or false"),
    ],
)
def test_bad_conditions_are_one_line_naming_key_and_value_before_any_output(run, arguments, message):
    before = sorted(p.name for p in (run / "seed_3").iterdir())
    with pytest.raises(UsageError) as error:
        evaluate_run(run, gait_figure=False, **arguments)
    assert str(error.value).startswith(message) and "\n" not in str(error.value)
    assert sorted(p.name for p in (run / "seed_3").iterdir()) == before  # nothing written


def test_the_command_evaluates_at_another_latency_and_names_a_key_it_does_not_take(run, capsys):
    from snake_dqn.apps.evaluate import main

    main([f"run_dir={run}", "task.latency=2", "gait_figure=false"])
    printed = json.loads(capsys.readouterr().out)
    assert [r["latency"] for r in printed] == [2, 2]
    assert (run / "seed_3" / "eval_40s_latency2" / "metrics.json").is_file()
    with pytest.raises(SystemExit) as stopped:
        main([f"run_dir={run}", "task.latency_aware=false"])
    err = capsys.readouterr().err
    assert stopped.value.code == 1 and err.count("\n") == 1
    assert "task.latency_aware=False is not a key (of task, the command takes task.latency)" in err
