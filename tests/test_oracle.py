"""The yardstick: Q* of the lattice MDP, the optimal policy's rollout, and the evaluation's fractions."""

import numpy as np
import pytest

from snake_dqn.analysis.gaits import lattice
from snake_dqn.analysis.oracle import (
    Yardstick,
    discounted_return,
    optimal_q,
    optimal_rollout,
    reference_kwargs,
    solve,
    step_rewards,
)
from snake_dqn.envs import SnakeEnv
from snake_dqn.run.evaluation import displacement

SWIMMER = {"robot": "swimmer", "t_interval": 4.0, "robot_kwargs": {"link_length": 4.0}}
WHEELED = {"robot": "wheeled", "t_interval": 2.0, "robot_kwargs": {"link_length": 2.0}}


def kwargs(robot, task):
    return {**(SWIMMER if robot == "swimmer" else WHEELED), "task": task}


@pytest.mark.parametrize("robot", ["swimmer", "wheeled"])
def test_the_solve_started_from_coarser_grids_is_the_full_grids_own_optimum(robot, monkeypatch):
    """The coarse-to-fine start moves only where policy iteration begins: the same Q* as the
    iteration on the 2,048-point grid alone, through the 128- and 512-point grids; a step that does
    not divide the grid is left out (1,000 points: 250, then 1,000)."""
    from snake_dqn.analysis import oracle

    grids = []
    theta_mdp = oracle._theta_mdp
    monkeypatch.setattr(oracle, "_theta_mdp", lambda *a: grids.append(a[-1]) or theta_mdp(*a))
    env = SnakeEnv(**kwargs(robot, "forward"))
    _, next_state, motion = lattice(env.robot, env.action_values, env.t_interval, env.robot.start_shape())
    thetas, q = solve(next_state, motion, env.reward_fn, 0.99)
    thetas_alone, q_alone = solve(next_state, motion, env.reward_fn, 0.99, coarse_steps=())
    assert grids == [128, 512, 2048, 2048]
    np.testing.assert_array_equal(thetas, thetas_alone)
    np.testing.assert_allclose(q, q_alone, rtol=0, atol=1e-10 * np.abs(q_alone).max())
    grids.clear()
    _, q_odd = solve(next_state, motion, env.reward_fn, 0.99, n_theta=1000)
    _, q_odd_alone = solve(next_state, motion, env.reward_fn, 0.99, n_theta=1000, coarse_steps=())
    assert grids == [250, 1000, 1000]
    np.testing.assert_allclose(q_odd, q_odd_alone, rtol=0, atol=1e-10 * np.abs(q_odd_alone).max())


def test_the_solve_refuses_what_it_cannot_solve_before_any_work(monkeypatch):
    from snake_dqn.analysis import oracle

    monkeypatch.setattr(oracle, "_theta_mdp", lambda *a: pytest.fail("worked before refusing"))
    oracle_kwargs = kwargs("swimmer", "forward")
    env = SnakeEnv(**oracle_kwargs)
    _, next_state, motion = lattice(env.robot, env.action_values, env.t_interval, env.robot.start_shape())
    with pytest.raises(ValueError, match="gamma < 1, got 1.0"):
        solve(next_state, motion, env.reward_fn, 1.0)
    for steps in ((0,), (4.0,), (1, 4)):
        with pytest.raises(ValueError, match="coarse_steps must be integers above 1"):
            solve(next_state, motion, env.reward_fn, 0.99, coarse_steps=steps)


def test_lattice_sizes_and_the_bellman_equation_holds_on_the_grid():
    oracle = optimal_q(kwargs("swimmer", "forward"))
    assert oracle.q.shape == (9, 2048, 8)
    assert len(optimal_q(kwargs("wheeled", "forward")).states) == 8  # the singular corner is never reached
    # Q*(s, theta_i, a) = r + gamma V*(s', theta_i + dtheta), V* interpolated: the solver's fixed point.
    v = oracle.v
    for s in (0, 4, 8):
        rewards, next_theta = step_rewards(oracle.motion[s], oracle.reward, oracle.thetas)
        for a in range(8):
            future = oracle._interpolate(v[oracle.next_state[s, a]], next_theta[:, a])
            np.testing.assert_allclose(oracle.q[s, :, a], rewards[:, a] + 0.99 * future, rtol=1e-9, atol=1e-7)


@pytest.mark.parametrize("robot", ["swimmer", "wheeled"])
def test_tabular_q_learning_on_real_env_transitions_converges_to_q_star(robot):
    """Rotation: Q* does not depend on theta, so a table over lattice states is the whole MDP. The
    table learns from transitions the env itself returns (not from the oracle's model)."""
    oracle = optimal_q(kwargs(robot, "rotate_left"))
    env = SnakeEnv(**kwargs(robot, "rotate_left"))
    rng = np.random.default_rng(0)
    n_states, n_actions = oracle.next_state.shape
    reward, successor = np.zeros((n_states, n_actions)), np.zeros((n_states, n_actions), dtype=int)
    for s in range(n_states):
        for a in range(n_actions):
            env.reset(options={"alpha": oracle.states[s], "theta": rng.uniform(-np.pi, np.pi)})
            _, r, _, _, _ = env.step(a)
            reward[s, a], successor[s, a] = r, oracle.state_index(env.alpha)
    q = np.zeros((n_states, n_actions))
    pairs = [(s, a) for s in range(n_states) for a in range(n_actions)]
    for _ in range(3000):  # asynchronous Q-learning, random order, step size 1 (deterministic MDP)
        for index in rng.permutation(len(pairs)):
            s, a = pairs[index]
            q[s, a] = reward[s, a] + 0.99 * q[successor[s, a]].max()
    np.testing.assert_allclose(oracle.q[:, 0, :], q, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("robot", ["swimmer", "wheeled"])
@pytest.mark.parametrize("task", ["rotate_left", "rotate_right"])
def test_rotation_q_star_does_not_depend_on_theta(robot, task):
    q = optimal_q(kwargs(robot, task)).q
    assert np.abs(q - q[:, :1, :]).max() < 1e-8 * np.abs(q).max()


@pytest.mark.parametrize("robot,tolerance", [("swimmer", 1e-3), ("wheeled", 1e-2)])
@pytest.mark.parametrize("task", ["forward", "backward", "rotate_left"])
def test_the_optimal_policy_rollout_earns_v_star_from_the_start(robot, tolerance, task):
    """The discounted return of 1,500 optimal actions (gamma^1500 ~ 3e-7) through the real env is
    V*(start, theta = 0), to the theta grid's interpolation error."""
    settings = kwargs(robot, task)
    oracle = optimal_q(settings)
    rollout = optimal_rollout(settings, 1500 * settings["t_interval"])
    earned = discounted_return(rollout["reward"][0, 1:], 0.99)
    assert earned == pytest.approx(oracle.v_at(oracle.start_index, 0.0), rel=tolerance)


def test_the_grid_is_fine_enough():
    coarse = optimal_q(kwargs("wheeled", "forward"), n_theta=1024)
    fine = optimal_q(kwargs("wheeled", "forward"))
    assert coarse.v_at(0, 0.0) == pytest.approx(fine.v_at(0, 0.0), rel=2e-3)


@pytest.mark.parametrize(
    "robot,task,duration,at_least",
    [
        ("swimmer", "forward", 200.0, 10.5),
        ("swimmer", "backward", 200.0, 8.5),
        ("swimmer", "rotate_left", 400.0, 7.5),
        ("swimmer", "rotate_right", 400.0, 7.5),
        ("wheeled", "forward", 200.0, 38.0),
        ("wheeled", "backward", 200.0, 38.0),
        ("wheeled", "rotate_left", 400.0, 8.0),
        ("wheeled", "rotate_right", 400.0, 8.0),
    ],
)
def test_the_optimal_policy_moves(robot, task, duration, at_least):
    """Measured: swimmer 10.84 / 8.97 length units, 7.69 rad; wheeled 38.7 / 39.1, 8.10 rad."""
    result = displacement(optimal_rollout(kwargs(robot, task), duration), 0)
    sign = 1 if task in ("forward", "rotate_left") else -1
    progress = sign * (result["dtheta"] if task.startswith("rotate") else result["dx"])
    assert progress >= at_least


def test_the_yardstick_measures_against_the_papers_task():
    trained = {**kwargs("swimmer", "forward"), "t_interval": 8.0, "c1": 50.0, "c2": 50.0, "c3": 5.0}
    reference = reference_kwargs(trained)
    assert reference["t_interval"] == 4.0 and (reference["c1"], reference["c2"], reference["c3"]) == (
        10,
        10,
        1,
    )
    stick = Yardstick(trained, gamma=0.99, duration=200.0)
    optimal = displacement(optimal_rollout(kwargs("swimmer", "forward"), 200.0), 0)["dx"]
    assert stick.optimal_progress == pytest.approx(optimal)
    assert stick.fraction(optimal / 2) == pytest.approx(0.5)
    # Its steady rate: the gait alone, per 200 s, without the way into it.
    assert 0.8 * optimal < stick.optimal_steady < 1.2 * optimal


def test_the_cached_optimal_rollout_hands_out_copies():
    first = optimal_rollout(kwargs("swimmer", "forward"), 200.0)
    expected = first["x"].copy()
    first["x"][:] = 0.0  # a caller writing into its rollout does not change the next caller's
    np.testing.assert_array_equal(optimal_rollout(kwargs("swimmer", "forward"), 200.0)["x"], expected)


def test_the_every_start_yardstick_scores_each_start_against_its_own_optimum(tmp_path):
    from hydra_utils import QUICK, compose_train

    from snake_dqn.analysis.oracle import PAPER_GAMMA, Yardstick, optimal_rollout
    from snake_dqn.train import train

    kwargs = {"robot": "swimmer", "robot_kwargs": {"link_length": 4.0}, "task": "forward", "t_interval": 4.0}
    stick = Yardstick(kwargs, 0.99, 200.0)  # the evaluation's 200 s: from every start the optimum moves
    starts = stick.starts()
    assert len(starts) == 9 and any(np.allclose(s, 0.0) for s in starts)  # the start shape among them
    # the optimal policy from each start is 1 of its own optimum there
    best = stick.every_start(lambda s: optimal_rollout(stick.reference, 200.0, PAPER_GAMMA, s))
    np.testing.assert_allclose(best["fractions"], 1.0)
    assert (best["optimal_progress"] > 0).all() and len(set(np.round(best["optimal_progress"], 6))) > 1
    # a training run reports it, and from the start shape it is the evaluation's own fraction
    overrides = [*QUICK, "robot=swimmer", "task=forward", "seeds=[0,1]", "task.eval_duration=200"]
    metrics = train(compose_train(overrides), tmp_path)
    at_start = [i for i, s in enumerate(metrics[0]["optimal"]["starts"]) if np.allclose(s, 0.0)][0]
    for m in metrics:
        e = m["eval"]
        assert e["fraction_by_start"][at_start] == pytest.approx(e["fraction_of_optimal"], abs=1e-12)
        assert e["fraction_all_starts_min"] == pytest.approx(min(e["fraction_by_start"]))
        assert e["fraction_all_starts_mean"] == pytest.approx(np.mean(e["fraction_by_start"]))


def test_off_lattice_starts_are_scored_against_the_lattice_reachable_from_them(tmp_path):
    from hydra_utils import QUICK, compose_train

    from snake_dqn.analysis.oracle import PAPER_GAMMA, Yardstick, optimal_rollout
    from snake_dqn.run.config import env_kwargs
    from snake_dqn.train import train

    overrides = [
        *QUICK,
        "robot=wheeled",
        "task=forward",
        "task.eval_duration=200",
        "eval_off_lattice_starts=2",
    ]
    cfg = compose_train(overrides)
    (metrics,) = train(cfg, tmp_path)
    e = metrics["eval"]
    assert e["fraction_off_lattice_min"] <= e["fraction_off_lattice_mean"]
    # the run's own yardstick (its settings, so the exact solve from each off-lattice start that the
    # run made is not made a second time here)
    stick = Yardstick(env_kwargs(cfg), cfg.agent.gamma, 200.0)
    assert stick.reference["robot_kwargs"]["link_length"] == 2.0 and stick.reference["t_interval"] == 2.0
    starts = stick.off_lattice_starts(2)
    assert starts.shape == (2, 2)
    assert np.abs(stick.starts()[:, None] - starts[None]).max(axis=-1).min() > 1e-3  # off the lattice
    np.testing.assert_array_equal(starts, stick.off_lattice_starts(2))  # the same for every run
    best = stick.every_start(lambda s: optimal_rollout(stick.reference, 200.0, PAPER_GAMMA, s), starts)
    np.testing.assert_allclose(best["fractions"], 1.0)  # the optimum from an off-lattice start is 1 of itself


@pytest.mark.parametrize(("robot", "task"), [("swimmer", "forward"), ("wheeled", "rotate_left")])
@pytest.mark.parametrize("latency", [1, 2])
def test_the_delay_mdps_optimum_is_the_undelayed_one_run_k_actions_late(robot, task, latency):
    from snake_dqn.analysis.oracle import delayed_optimal_rollout

    settings, duration = kwargs(robot, task), 200.0
    late = delayed_optimal_rollout(settings, duration, latency)
    now = optimal_rollout(settings, duration)
    n = len(now["t"]) - 1
    # the first k actions move nothing (the pending slots hold the joints), then the delay-free
    # optimal sequence runs: pose and joints at step t + k are the undelayed ones at step t
    assert np.all(late["x"][0, : latency + 1] == 0) and np.all(late["theta"][0, : latency + 1] == 0)
    for key in ("x", "y", "theta"):
        np.testing.assert_allclose(late[key][0, latency:], now[key][0, : n + 1 - latency], atol=1e-9)
    np.testing.assert_allclose(late["alpha"][0, latency:], now["alpha"][0, : n + 1 - latency], atol=1e-9)
    # the prediction matters: the same oracle acting on the present state (pending ignored) through
    # the same delayed env runs another sequence
    from snake_dqn.analysis.oracle import delayed_optimal_action
    from snake_dqn.envs import SnakeVectorEnv
    from snake_dqn.envs.delay import DelayedVectorEnv
    from snake_dqn.envs.rollout import rollout

    oracle = optimal_q(settings)
    env = DelayedVectorEnv(SnakeVectorEnv(1, max_episode_steps=None, **settings), latency)
    unaware = rollout(
        lambda obs, e: np.array([delayed_optimal_action(oracle, e.alpha[0], e.pose[0, 2], [])]), env, duration
    )
    assert not np.allclose(unaware["alpha"], late["alpha"])


def test_the_latency_ceiling_script_scores_the_undelayed_optimum_at_one():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
    import latency_oracle

    fraction, actions = latency_oracle.ceiling("swimmer-forward", 0)
    assert fraction == pytest.approx(1.0, abs=1e-12) and actions == 50
