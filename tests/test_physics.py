"""MuJoCo as the physical robot: the envs pass Gymnasium's checker, the simulated swimmer approaches
the kinematic one as its links get light and its servos stiff, the wheeled snake as its wheels grip,
and K robots in one model move as K separate ones."""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import snake_dqn  # noqa: F401  (registers the environments)
from snake_dqn.robots import Swimmer, WheeledSnake

mujoco = pytest.importorskip("mujoco")

from snake_dqn.apps.physics_validation import (  # noqa: E402
    SQUARE,
    WHEELED_SQUARE,
    departure,
    one_step_departure,
)
from snake_dqn.envs import SnakeVectorEnv  # noqa: E402
from snake_dqn.physics import PhysicsParams, WheeledPhysicsParams  # noqa: E402
from snake_dqn.physics.env import MujocoSwimmerVectorEnv, MujocoVectorEnv  # noqa: E402
from snake_dqn.physics.sim import MujocoSwimmers, MujocoWheeledSnakes  # noqa: E402

ROBOT = Swimmer(link_length=4.0)
GAIT = np.array(SQUARE, dtype=float) * (np.pi / 8)


@pytest.mark.parametrize(
    "env_id, task",
    [
        ("snake_dqn/MujocoSwimmer-v0", "forward"),
        ("snake_dqn/MujocoSwimmer-v0", "rotate_left"),
        ("snake_dqn/MujocoWheeledSnake-v0", "forward"),
        ("snake_dqn/MujocoWheeledSnake-v0", "rotate_left"),
    ],
)
def test_gymnasium_env_checker(env_id, task):
    env = gym.make(env_id, task=task)
    check_env(env.unwrapped)
    assert env.spec.max_episode_steps == 500


def test_light_stiff_swimmer_approaches_the_kinematic_gait_cycle():
    """Measured (python -m snake_dqn.apps.physics_validation): 0.13% of the cycle's displacement at link
    mass 0.01, 1.0% at mass 1, 10% at mass 10; the bounds leave a factor of about 2."""
    light = departure(ROBOT, GAIT, 4.0, 1, PhysicsParams(link_mass=0.01, timestep=0.001))
    heavy = departure(ROBOT, GAIT, 4.0, 1, PhysicsParams(link_mass=10.0, timestep=0.002))
    assert light["translation_error"] < 0.003 and light["rotation_error_rad_per_cycle"] < 2e-3
    assert heavy["translation_error"] > 0.05  # inertia shows: the test can tell the models apart
    exact = np.array(light["exact_per_cycle"])
    assert np.hypot(*exact[:2]) > 0.5  # the gait moves


WHEELED = WheeledSnake()


def test_gripping_wheels_approach_the_kinematic_snake_and_slip_when_they_do_not():
    """Measured (python -m snake_dqn.apps.physics_validation): the square gait's cycle departs by 1.7% at
    the baseline (friction 5, dt 0.002) and by 77% at friction 0.03; one env step from random
    states departs by 1.5% far from the singular lines at the env's defaults, 6.8% at friction 1."""
    gait = np.array(WHEELED_SQUARE, dtype=float) * (np.pi / 8)
    grip = departure(WHEELED, gait, 2.0, 1, WheeledPhysicsParams(timestep=0.002))
    ice = departure(WHEELED, gait, 2.0, 1, WheeledPhysicsParams(timestep=0.002, friction=0.03))
    assert grip["translation_error"] < 0.04 and grip["rotation_error_rad_per_cycle"] < 5e-3
    assert ice["translation_error"] > 0.3
    assert np.hypot(*grip["exact_per_cycle"][:2]) > 0.3  # the gait moves
    default = one_step_departure(WheeledPhysicsParams(), copies=4, actions=15)
    rubber = one_step_departure(WheeledPhysicsParams(friction=1.0), copies=4, actions=15)
    assert default["one_step_far"] < 0.03 < rubber["one_step_far"]


@pytest.mark.parametrize(
    "simulator, robot, alpha_range",
    [(MujocoSwimmers, ROBOT, (-1.5, 1.5)), (MujocoWheeledSnakes, WHEELED, None)],
)
def test_k_robots_in_one_model_move_as_k_separate_ones(simulator, robot, alpha_range):
    rng = np.random.default_rng(0)
    if alpha_range is None:  # the wheeled box: joint 1 negative, joint 2 positive, off the corner
        alpha = np.stack([rng.uniform(-1.4, -0.6, 3), rng.uniform(0.6, 1.4, 3)], axis=1)
    else:
        alpha = rng.uniform(*alpha_range, (3, 2))
    pose = rng.normal(size=(3, 3))
    many = simulator(robot, 3)
    many.reset(alpha, pose)
    np.testing.assert_allclose(many.pose(), pose, atol=1e-12)
    single = [simulator(robot, 1) for _ in range(3)]
    for k, sim in enumerate(single):
        sim.reset(alpha[k : k + 1], pose[k : k + 1])
    for _ in range(3):
        v = rng.choice([-np.pi / 8, 0.0, np.pi / 8], size=(3, 2))
        turned, refused = many.act(v, 2.0)
        alone = [sim.act(v[k : k + 1], 2.0) for k, sim in enumerate(single)]
        np.testing.assert_allclose(turned, [a[0][0] for a in alone], atol=1e-12)
        np.testing.assert_array_equal(refused, [a[1][0] for a in alone])
    np.testing.assert_allclose(many.pose(), np.concatenate([s.pose() for s in single]), atol=1e-12)
    np.testing.assert_allclose(many.alpha(), np.concatenate([s.alpha() for s in single]), atol=1e-12)


def test_vector_env_measures_what_the_kinematic_env_predicts():
    kwargs = {"robot": "swimmer", "robot_kwargs": {"link_length": 4.0}, "task": "forward", "t_interval": 4.0}
    sim = MujocoSwimmerVectorEnv(4, max_episode_steps=None, **kwargs)
    exact = SnakeVectorEnv(4, max_episode_steps=None, **kwargs)
    obs_sim, _ = sim.reset(seed=[1, 2, 3, 4])
    obs_exact, _ = exact.reset(seed=[1, 2, 3, 4])
    np.testing.assert_array_equal(obs_sim, obs_exact)  # the same random starts
    for i in range(4):
        actions = np.array([0, 2, 5, 7])[(np.arange(4) + i) % 4]
        obs_sim, _, _, _, info_sim = sim.step(actions)
        obs_exact, _, _, _, info_exact = exact.step(actions)
        np.testing.assert_allclose(info_sim["dx"], info_exact["dx"], atol=0.03)
        np.testing.assert_allclose(obs_sim, obs_exact, atol=0.02)
    assert sim.observation_space.contains(obs_sim)


def test_the_wheeled_env_refuses_the_steps_the_kinematic_guard_rejects_and_holds_still():
    kwargs = {"robot": "wheeled", "task": "forward", "t_interval": 2.0}
    sim = MujocoVectorEnv(8, max_episode_steps=None, **kwargs)
    exact = SnakeVectorEnv(8, max_episode_steps=None, **kwargs)
    sim.reset(seed=list(range(8)))
    exact.reset(seed=list(range(8)))
    rng, refused = np.random.default_rng(1), 0
    for _ in range(12):
        actions = rng.integers(0, 8, 8)
        exact.pose, exact.alpha = sim.pose.copy(), sim.sim.command.copy()  # the same state
        before = sim.pose.copy()
        _, _, _, _, info_sim = sim.step(actions)
        _, _, _, _, info_exact = exact.step(actions)
        np.testing.assert_array_equal(info_sim["rejected"], info_exact["rejected"])
        still = info_sim["rejected"]
        refused += still.sum()
        # only what the previous action's servo lag leaves moving (measured up to 0.034; steps 0.36)
        np.testing.assert_allclose(sim.pose[still, :2], before[still, :2], atol=0.06)
        assert np.all(info_sim["dtheta"][still] == 0.0)
    assert refused > 0  # random actions from random starts do reach the guard


@pytest.mark.parametrize(
    "physics, match",
    [
        ({"link_mass": -1.0}, "physics.link_mass must be a positive number, got -1.0"),
        ({"mass": 1}, "unknown physics keys"),
    ],
)
def test_bad_physics_names_the_key(physics, match):
    with pytest.raises(ValueError, match=match):
        MujocoSwimmerVectorEnv(1, physics=physics)


def test_the_wheeled_robot_is_refused_by_the_swimmer_env():
    with pytest.raises(ValueError, match="simulates the Swimmer, got robot=WheeledSnake"):
        MujocoSwimmerVectorEnv(1, robot="wheeled", t_interval=2.0)


@pytest.mark.parametrize(
    "physics, match",
    [
        ({"friction": -1.0}, "physics.friction must be a positive number, got -1.0"),
        ({"link_radius": 0.2}, "physics.link_radius=0.2 must be below wheel_radius=0.1"),
        ({"drag": 1.0}, "unknown physics keys \\['drag'\\]"),
    ],
)
def test_bad_wheeled_physics_names_the_key(physics, match):
    with pytest.raises(ValueError, match=match):
        MujocoVectorEnv(1, robot="wheeled", t_interval=2.0, physics=physics)


def _short_mujoco(extra, robot="swimmer"):
    return [
        f"robot={robot}",
        "task=forward",
        "robot.backend=mujoco",
        "agent.episodes=1",
        "agent.iterations_per_episode=60",
        "eval_every=60",
        "write_gait_figure=false",
        "task.eval_duration=40",
        *extra,
    ]


def test_training_in_mujoco_seed_k_equals_the_single_run_and_evaluates_across_backends(tmp_path):
    from hydra_utils import compose_train

    from snake_dqn.run.evaluation import evaluate_run
    from snake_dqn.train import train

    batch = train(compose_train(_short_mujoco(["seeds=[4,5]"])), tmp_path / "batch")
    single = train(compose_train(_short_mujoco(["seed=5"])), tmp_path / "single")
    np.testing.assert_allclose(batch[1]["episode_returns"], single[0]["episode_returns"], rtol=1e-9)
    assert batch[1]["eval"]["dx"] == pytest.approx(single[0]["eval"]["dx"], abs=1e-9)
    # the same policy on the kinematic robot: its own folder, the same kind of result
    on_kinematic = evaluate_run(tmp_path / "single", gait_figure=False, backend="kinematic")[0]
    assert on_kinematic["backend"] == "kinematic"
    assert (tmp_path / "single" / "eval_40s_kinematic" / "metrics.json").is_file()
    assert on_kinematic["dx"] == pytest.approx(single[0]["eval"]["dx"], abs=0.05 * 40 / 4)


def test_the_wheeled_snake_trains_in_mujoco_seed_k_as_the_single_run(tmp_path):
    from hydra_utils import compose_train

    from snake_dqn.train import train

    short = ["agent.iterations_per_episode=30", "eval_every=30", "task.eval_duration=20"]
    batch = train(compose_train(_short_mujoco(["seeds=[4,5]", *short], "wheeled")), tmp_path / "b")
    single = train(compose_train(_short_mujoco(["seed=5", *short], "wheeled")), tmp_path / "s")
    np.testing.assert_allclose(batch[1]["episode_returns"], single[0]["episode_returns"], rtol=1e-9)
    assert batch[1]["eval"]["dx"] == pytest.approx(single[0]["eval"]["dx"], abs=1e-9)
    assert np.isfinite(single[0]["eval"]["fraction_of_optimal"])


@pytest.mark.parametrize(
    "override, message",
    [
        ("+robot.physics.mass=2", "robot.physics.mass=2 is invalid: not a physics parameter"),
        ("+robot.physics.timestep=0", "physics.timestep must be a positive number, got 0"),
        ("+robot.physics.friction=1", "robot.physics.friction=1 is invalid: not a physics parameter"),
    ],
)
def test_bad_backend_settings_name_key_and_value(override, message):
    from hydra_utils import compose_train

    from snake_dqn.run.config import ConfigError, validate

    overrides = [o for o in _short_mujoco([]) if not o.startswith("robot.backend")] + ["robot.backend=mujoco"]
    with pytest.raises(
        ConfigError, match=message.replace("[", r"\[").replace("]", r"\]").replace("(", r"\(")
    ):
        validate(compose_train([*overrides, override]))


def test_transfer_table_evaluates_kinematic_gaits_in_mujoco(tmp_path):
    from hydra_utils import compose_train
    from omegaconf import OmegaConf

    from snake_dqn.apps.transfer import main as transfer_main
    from snake_dqn.train import train

    for backend in ("kinematic", "mujoco"):
        cfg = compose_train([o for o in _short_mujoco(["seeds=[0,1]"]) if "backend" not in o])
        cfg.robot.backend = backend
        job = tmp_path / backend / "swimmer-forward"
        train(cfg, job)
        (job / ".hydra").mkdir()
        (job / ".hydra" / "config.yaml").write_text(OmegaConf.to_yaml(cfg))
    transfer_main([f"kinematic={tmp_path / 'kinematic'}", f"mujoco={tmp_path / 'mujoco'}", f"out={tmp_path}"])
    row = next(
        line
        for line in (tmp_path / "transfer.md").read_text().splitlines()
        if line.startswith("| swimmer | forward")
    )
    assert row.count("/") == 3 and "| 2 |" in row  # three cells of two seeds each
    assert (
        tmp_path / "kinematic" / "swimmer-forward" / "seed_0" / "eval_40s_mujoco" / "metrics.json"
    ).is_file()


def test_gymnasium_swimmer_v5_as_a_backend_and_its_own_return():
    pytest.importorskip("imageio")  # gymnasium[mujoco]
    from snake_dqn.physics.gym_swimmer import GymSwimmerVectorEnv, swimmer_v5_return

    kwargs = {"task": "forward", "t_interval": 0.2, "a_max": 2.5 * np.pi, "a_interval": 2.5 * np.pi}
    many = GymSwimmerVectorEnv(2, max_episode_steps=None, **kwargs)
    one = GymSwimmerVectorEnv(1, max_episode_steps=None, **kwargs)
    obs_many, _ = many.reset(seed=[3, 4])
    obs_one, _ = one.reset(seed=[4])
    np.testing.assert_array_equal(obs_many[1], obs_one[0])
    for actions in ([0, 5], [7, 2], [3, 3]):
        obs_many, r_many, _, _, info = many.step(np.array(actions))
        obs_one, r_one, _, _, _ = one.step(np.array(actions[1:]))
        np.testing.assert_allclose(obs_many[1], obs_one[0], atol=1e-12)
        assert r_many[1] == pytest.approx(r_one[0], abs=1e-12)
        assert many.observation_space.contains(obs_many)
    # the reward is Eq. 8 of the motion Swimmer-v5 simulated
    np.testing.assert_allclose(r_many, many.reward_fn(info["dx"], info["dtheta"], info["theta"]), atol=1e-12)
    assert np.abs(info["dx"]).max() > 1e-3
    still = swimmer_v5_return(lambda obs: 0, many.action_values, 0.2, seed=0, steps=100)
    assert np.isfinite(still) and abs(still) < 50  # one stroke held against the limit barely moves it


def test_the_open_loop_oscillator_tracks_its_sines_and_swims():
    """Swimmer-v5's zero-training reference: the joints follow A sin(w t + i phi) through the PD
    controller, and the chosen oscillator moves the swimmer forward where standing still does not."""
    import sys

    pytest.importorskip("mujoco")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
    import swimmer_v5

    targets = swimmer_v5.oscillator(1.2, 1.6, -np.pi / 12)
    q, q_dot = targets(0.4)  # a quarter period: joint 0 at its crest
    assert q[0] == pytest.approx(1.2) and q_dot[0] == pytest.approx(0.0, abs=1e-9)
    assert q[1] == pytest.approx(1.2 * np.sin(np.pi / 2 - np.pi / 12))
    swims = swimmer_v5.track(targets, seed=10, steps=300)
    still = swimmer_v5.track(lambda t: (np.zeros(2), np.zeros(2)), seed=10, steps=300)
    assert swims > 50 and swims > 4 * abs(still)  # holding the joints at 0 only settles the reset shape


def test_swimmer_v5_experiments_dqn_trains_and_is_scored_by_swimmer_v5_itself():
    """make swimmer-v5's DQN part on a short budget: the reliable config composes, trains on
    Swimmer-v5 through the vector env, and each seed gets a finite Swimmer-v5 return."""
    import sys

    pytest.importorskip("mujoco")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
    import swimmer_v5

    returns = swimmer_v5.train_dqn(
        0.8, n_seeds=2, overrides=["agent.episodes=1", "agent.iterations_per_episode=60"], evaluations=[10]
    )
    assert len(returns) == 2 and all(np.isfinite(returns))


def test_swimmer_v5_torque_env_is_swimmer_v5_itself_with_held_torque_bins():
    """The torque env's observation and summed reward are those of a plain gym.make("Swimmer-v5")
    from the same reset, each bin's torques held for `repeat` steps; bad bins and repeats are refused
    by name."""
    import gymnasium as gym

    pytest.importorskip("mujoco")
    from snake_dqn.physics.swimmer_v5_env import SwimmerV5TorqueEnv, torque_bins

    np.testing.assert_array_equal(torque_bins(3)[[0, 4, 8]], [[-1, -1], [0, 0], [1, 1]])
    env = SwimmerV5TorqueEnv(2, bins=3, repeat=5)
    obs, _ = env.reset(seed=[7, 8])
    plain = gym.make("Swimmer-v5")
    plain_obs, _ = plain.reset(seed=8)
    np.testing.assert_allclose(obs[1], plain_obs, rtol=1e-6)
    for actions in ([0, 2], [8, 6], [4, 1]):
        obs, rewards, _, _, _ = env.step(np.array(actions))
        total = 0.0
        for _ in range(5):
            plain_obs, r, _, _, _ = plain.step(env.action_values[actions[1]])
            total += r
        np.testing.assert_allclose(obs[1], plain_obs, rtol=1e-5, atol=1e-6)
        assert rewards[1] == pytest.approx(total, abs=1e-9)
    assert env.single_observation_space.shape == (8,) and env.t_interval == pytest.approx(0.2)
    with pytest.raises(ValueError, match="swimmer_v5.bins"):
        torque_bins(1)
    with pytest.raises(ValueError, match="swimmer_v5.repeat: need a divisor of 1000, got 3"):
        SwimmerV5TorqueEnv(1, repeat=3)
    with pytest.raises(ValueError, match="swimmer_v5.previous_action: need true or false, got 'yes'"):
        SwimmerV5TorqueEnv(1, previous_action="yes")


def test_swimmer_v5_torque_env_with_the_previous_action_appends_the_held_torques():
    """previous_action=True: Swimmer-v5's own 8 numbers (as without it, from the same resets and
    actions) followed by the torque pair the last action held, zeros after a reset; the space and
    the scale have the two numbers more."""
    pytest.importorskip("mujoco")
    from snake_dqn.physics.swimmer_v5_env import SwimmerV5TorqueEnv

    plain, more = SwimmerV5TorqueEnv(2, repeat=2), SwimmerV5TorqueEnv(2, repeat=2, previous_action=True)
    a, b = plain.reset(seed=[3, 4])[0], more.reset(seed=[3, 4])[0]
    np.testing.assert_array_equal(b[:, :8], a)
    np.testing.assert_array_equal(b[:, 8:], 0.0)
    for actions in ([0, 5], [7, 7]):
        a, ra = plain.step(np.array(actions))[:2]
        b, rb = more.step(np.array(actions))[:2]
        np.testing.assert_array_equal(b[:, :8], a)
        np.testing.assert_array_equal(b[:, 8:], more.action_values[actions])
        np.testing.assert_array_equal(rb, ra)
    assert more.single_observation_space.shape == (10,) and more.observation_scale.shape == (10,)
    assert more.single_observation_space.contains(b[0])


def test_swimmer_v5_torque_dqn_trains_and_its_score_is_swimmer_v5_return_of_its_greedy_policy():
    """make swimmer-v5's torque DQN on a short budget: the named config composes, trains two seeds in
    lockstep, and each seed's score is the Swimmer-v5 return of its greedy policy, replayed here
    through a plain gym.make("Swimmer-v5") from the same reset."""
    import sys

    import gymnasium as gym

    pytest.importorskip("mujoco")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
    import swimmer_v5

    agents = []
    result = swimmer_v5.train_torque_dqn(
        "torque3_r4", [0, 1], [12], env_steps=3000, overrides=["agent.replay_start=200"], keep=agents
    )
    assert result["env_steps_per_seed"] == 3000 and np.shape(result["returns"]) == (2, 1)
    agent, env = agents[0]
    # it learned: one update an iteration once D holds 200 (8-step returns: the first 7 wait)
    assert agent.updates == 3 * 250 - (200 + 7) + 1
    plain = gym.make("Swimmer-v5")
    obs, _ = plain.reset(seed=12)
    total, repeat = 0.0, env.repeat
    for _ in range(1000 // repeat):
        both = np.repeat(obs[None].astype(np.float32), 2, axis=0)
        torque = env.action_values[agent.act(both, 0.0)[1]]
        for _ in range(repeat):
            obs, r, _, _, _ = plain.step(torque)
            total += r
    assert result["returns"][1][0] == pytest.approx(total, rel=1e-4, abs=1e-3)
    with pytest.raises(SystemExit, match="swimmer_v5 config='nope'"):
        swimmer_v5.train_torque_dqn("nope", [0], [0])


@pytest.mark.parametrize(
    "args, expected",
    [
        (["--parts", "gait,nope"], "--parts: unknown part 'nope'"),
        (
            ["--parts", "gait,choose", "--candidates", "torque3_r4,nope"],
            "--candidates: swimmer_v5 config='nope'",
        ),
        (["--parts", "gait,torque_dqn", "--config", "nope"], "--config: swimmer_v5 config='nope'"),
        (
            ["--parts", "gait,choose", "--candidates", "torque3_r4", "--choose-seeds", "0-101"],
            "--choose-seeds='0-101': the reported seeds 100-114 are never chosen on",
        ),
        (
            ["--parts", "gait,choose", "--candidates", "torque3_r4", "--choose-seeds", "3-1"],
            "--choose-seeds='3-1': need FIRST <= LAST",
        ),
        (
            ["--parts", "gait,choose", "--candidates", "torque3_r4", "--choose-seeds", "three"],
            "--choose-seeds='three': need FIRST-LAST",
        ),
        (
            ["--parts", "gait,choose", "--candidates", "torque3_r4", "--choose-steps", "1500"],
            "--choose-steps=1500: need whole episodes",
        ),
        (["--parts", "gait,choose"], "--parts choose needs --candidates"),
        (
            ["--parts", "gait,choose", "--candidates", "torque3_r4,torque3_r1,torque3_r4"],
            "--candidates='torque3_r4,torque3_r1,torque3_r4': torque3_r4 is named twice",
        ),
        (["--parts", "gait,torque_dqn", "--seeds", "x"], "--seeds='x': need FIRST-LAST"),
        (["--parts", "gait,torque_dqn", "--seeds", "0-3"], "--seeds='0-3': need two seeds or more"),
        (["--parts", "gait,torque_dqn", "--seeds", "105-105"], "--seeds='105-105': need two seeds or more"),
        (["--parts", "gait", "--keep-earlier", "why"], "--keep-earlier='why': needs --parts torque_dqn"),
    ],
)
def test_swimmer_v5_script_refuses_a_bad_input_before_any_work(tmp_path, monkeypatch, args, expected):
    # the script as its command line runs it (as __main__ on sys.argv), in this process
    import runpy
    import sys

    script = Path(__file__).resolve().parents[1] / "experiments" / "swimmer_v5.py"
    monkeypatch.setattr(sys, "argv", [str(script), *args, "--out", str(tmp_path / "out")])
    with pytest.raises(SystemExit) as stopped:
        runpy.run_path(str(script), run_name="__main__")
    # SystemExit(message): the interpreter prints the message on stderr and exits with status 1
    message = stopped.value.code
    assert isinstance(message, str) and expected in message
    assert not (tmp_path / "out").exists()


def test_swimmer_v5_script_refuses_an_out_that_is_a_file_or_an_unreadable_snapshot(tmp_path, monkeypatch):
    import runpy
    import sys

    script = Path(__file__).resolve().parents[1] / "experiments" / "swimmer_v5.py"
    (tmp_path / "file").write_text("x")
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "swimmer_v5.json").write_text("{nope")
    for out, expected in (
        ("file", "is a file, not a folder"),
        ("broken", "its swimmer_v5.json does not parse"),
    ):
        monkeypatch.setattr(sys, "argv", [str(script), "--parts", "open_loop", "--out", str(tmp_path / out)])
        with pytest.raises(SystemExit) as stopped:
            runpy.run_path(str(script), run_name="__main__")
        assert f"--out={tmp_path / out}: {expected}" in stopped.value.code
    assert (tmp_path / "broken" / "swimmer_v5.json").read_text() == "{nope"


def test_a_choosing_round_is_written_at_each_evaluation_and_kept_beside_the_others(tmp_path, monkeypatch):
    """The `choose` part on a short budget: each candidate's greedy returns per training seed at
    each evaluation, written to swimmer_v5.json as they come, in a round named by its seeds and
    budget, and at its end; another round, another candidate of the round and the result's other
    fields are kept, the candidate run again replaces its row, and the table has a section per round."""
    import json
    import sys

    pytest.importorskip("mujoco")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
    import swimmer_v5

    monkeypatch.setattr(swimmer_v5, "EVAL_EVERY", 1)
    monkeypatch.setattr(swimmer_v5, "CHOOSING_RESETS", range(1))
    seen = []  # swimmer_v5.json as each write left it
    real_write = swimmer_v5.write_result

    def write(out, r, **kw):
        rounds = real_write(out, r, **kw)
        seen.append((out / "swimmer_v5.json").read_text())
        return rounds

    monkeypatch.setattr(swimmer_v5, "write_result", write)
    key, other = "seeds 7-7, 2,000 env steps a seed", "seeds 0-1, 300,000 env steps a seed"
    rounds = {other: {"a": {"1000": [1, 2]}}, key: {"b": {"1000": [3]}, "torque3_r4": {"5000": [4]}}}
    earlier = {"open_loop": {"x": 1}, swimmer_v5.CHOICE_KEY: rounds}
    rounds = swimmer_v5.choose_into(tmp_path, earlier, ["torque3_r4"], [7], env_steps=2000)
    assert rounds[other] == {"a": {"1000": [1, 2]}} and rounds[key]["b"] == {"1000": [3]}
    assert list(rounds[key]["torque3_r4"]) == ["1000", "2000"] and len(rounds[key]["torque3_r4"]["2000"]) == 1
    assert len(seen) == 2 and json.loads(seen[-1])[swimmer_v5.CHOICE_KEY] == rounds
    assert json.loads((tmp_path / "swimmer_v5.json").read_text())["open_loop"] == {"x": 1}
    # a budget that ends between two evaluations is scored at its end too
    monkeypatch.setattr(swimmer_v5, "EVAL_EVERY", 5)
    short = swimmer_v5.choose_into(tmp_path, {}, ["torque3_r4"], [7], env_steps=1000)
    assert list(short["seeds 7-7, 1,000 env steps a seed"]["torque3_r4"]) == ["1000"]
    swimmer_v5.write_table(tmp_path, {swimmer_v5.CHOICE_KEY: rounds})
    text = (tmp_path / "swimmer_v5.md").read_text()
    assert text.count("## The torque configs tried on training seeds:") == 2 and "| seed 7 |" in text
    assert (
        "| b (stopped) | 1,000 |" in text and "| torque3_r4 | 2,000 |" in text
    )  # b ended short of its round's budget


def test_two_choosing_processes_into_one_folder_keep_each_others_candidates(tmp_path, monkeypatch):
    """Two `choose` runs into one --out, each started from the snapshot as it was before either
    wrote (two processes side by side): the round ends with both candidates, and the snapshot's
    other rounds and fields, in one readable swimmer_v5.json and no temporary file left."""
    import json
    import sys

    pytest.importorskip("mujoco")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
    import swimmer_v5

    monkeypatch.setattr(swimmer_v5, "CHOOSING_RESETS", range(1))
    other = "seeds 0-1, 300,000 env steps a seed"
    before = {"open_loop": {"x": 1}, swimmer_v5.CHOICE_KEY: {other: {"a": {"1000": [1.0, 2.0]}}}}
    swimmer_v5.write_result(tmp_path, before)
    for name in ("torque3_r4", "torque3_r1"):  # each as if it had read the snapshot before either ran
        swimmer_v5.choose_into(tmp_path, before, [name], [7], env_steps=1000)
    result = json.loads((tmp_path / "swimmer_v5.json").read_text())
    rounds = result[swimmer_v5.CHOICE_KEY]
    assert sorted(rounds["seeds 7-7, 1,000 env steps a seed"]) == ["torque3_r1", "torque3_r4"]
    assert rounds[other] == {"a": {"1000": [1.0, 2.0]}} and result["open_loop"] == {"x": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == [".swimmer_v5.lock", "swimmer_v5.json"]
    # any other part's write (a process that read the folder before these rounds) keeps them too
    swimmer_v5.write_result(tmp_path, {"open_loop": {"x": 2}})
    after = json.loads((tmp_path / "swimmer_v5.json").read_text())
    assert after == {"open_loop": {"x": 2}, swimmer_v5.CHOICE_KEY: rounds}
    # ... and a `choose` part's write keeps the fields another part wrote meanwhile
    swimmer_v5.write_result(tmp_path, before, own={other: {"c": {"1000": [5.0]}}})
    after = json.loads((tmp_path / "swimmer_v5.json").read_text())
    assert after["open_loop"] == {"x": 2} and after[swimmer_v5.CHOICE_KEY][other]["c"] == {"1000": [5.0]}


def test_a_write_of_the_swimmer_v5_snapshot_waits_for_the_folders_lock(tmp_path):
    """write_result reads and writes swimmer_v5.json only while it holds OUT's lock: with the lock
    held elsewhere (another process's read-merge-write), it waits, and writes once it is released."""
    import fcntl
    import json
    import sys
    import threading

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
    import swimmer_v5

    with open(tmp_path / ".swimmer_v5.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        writer = threading.Thread(target=swimmer_v5.write_result, args=(tmp_path, {"open_loop": {"x": 1}}))
        writer.start()
        writer.join(0.3)
        assert writer.is_alive() and not (tmp_path / "swimmer_v5.json").exists()
        fcntl.flock(lock, fcntl.LOCK_UN)
    writer.join(10)
    assert not writer.is_alive()
    assert json.loads((tmp_path / "swimmer_v5.json").read_text()) == {"open_loop": {"x": 1}}


def test_the_swimmer_v5_tables_are_the_snapshots_own(tmp_path):
    """docs/results/swimmer_v5/swimmer_v5.md is what the script's write_table makes of the committed
    swimmer_v5.json, and the snapshot keeps each training seed's mean over the held-out resets."""
    import json
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
    import swimmer_v5

    snapshot = Path(__file__).resolve().parents[1] / "docs" / "results" / "swimmer_v5"
    result = json.loads((snapshot / "swimmer_v5.json").read_text())
    swimmer_v5.write_table(tmp_path, result)
    assert (tmp_path / "swimmer_v5.md").read_text() == (snapshot / "swimmer_v5.md").read_text()
    per_seed = result["dqn_returns_per_seed"]
    assert len(per_seed) == len(result["dqn_training_seeds"]) >= 5
    assert per_seed == result["dqn_progress"][str(result["dqn_env_steps_per_seed"])]
    assert result["dqn_mean"] == pytest.approx(np.mean(per_seed))
