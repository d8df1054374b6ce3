"""agent.start=weakest (snake_dqn.run.starts): each episode after the first starts, for a share of
the seeds, at the lattice joint state where the seed's current greedy policy scores worst against
the optimum, checked here against greedy rollouts in the exact single env written out in the test."""

from pathlib import Path

import numpy as np
import pytest

from snake_dqn.run.config import compose_train_config
from snake_dqn.run.starts import WeakestStarts, weakest_start

QUICK = [
    "agent.iterations_per_episode=100",
    "agent.replay_start=20",
    "eval_every=0",
    "write_gait_figure=false",
]


def test_a_vector_env_takes_one_start_per_copy_and_draws_where_a_row_is_nan():
    from snake_dqn.envs import SnakeVectorEnv

    env, plain = SnakeVectorEnv(3, robot="swimmer"), SnakeVectorEnv(3, robot="swimmer")
    rows = np.array([[0.3, -0.2], [np.nan, np.nan], [-0.5, 0.1]])
    env.reset(seed=[7, 8, 9], options={"alpha": rows})
    plain.reset(seed=[7, 8, 9])
    assert np.array_equal(env.alpha[[0, 2]], rows[[0, 2]])
    assert np.array_equal(env.alpha[1], plain.alpha[1])  # the draw a plain reset makes on that copy
    with pytest.raises(ValueError, match=r"reset option alpha must be \(2,\) or \(3, 2\)"):
        env.reset(options={"alpha": np.zeros((2, 2))})


def test_the_weakest_start_never_is_one_without_a_fraction_nor_rounding_noise():
    assert weakest_start(np.array([0.9, np.nan, 0.4, 0.4])) == 2
    assert weakest_start(np.array([np.nan, 1.0])) == 1
    assert weakest_start(np.array([0.3, 0.0, -1e-15])) == 1  # -1e-15 is 0 here: the first zero
    assert weakest_start(np.array([np.nan, np.nan])) is None


def exact_fractions(network, seed_index: int, starts, kwargs: dict, duration: float) -> np.ndarray:
    """Seed k's greedy policy rolled out in the single SnakeEnv from each start, theta 0: forward
    progress over the optimal policy's from the same start."""
    from snake_dqn.analysis.oracle import PAPER_GAMMA, optimal_rollout, reference_kwargs
    from snake_dqn.envs import SnakeEnv

    fractions = []
    for start in starts:
        env = SnakeEnv(**kwargs)
        obs, info = env.reset(options={"alpha": start, "theta": 0.0})
        x0 = info["x"]
        for _ in range(int(round(duration / env.t_interval))):
            batch = np.repeat(obs[None, None].astype(np.float32), network.n_seeds, axis=0)  # (K, 1, n)
            obs, _, _, _, info = env.step(int(np.argmax(network.all_q_values(batch)[seed_index, 0])))
        best = optimal_rollout(reference_kwargs(kwargs), duration, PAPER_GAMMA, start)
        fractions.append((info["x"] - x0) / (best["x"][0, -1] - best["x"][0, 0]))
    return np.array(fractions)


def test_each_seed_starts_where_its_greedy_policy_is_worst_in_the_exact_env(tmp_path):
    from omegaconf import OmegaConf

    from snake_dqn.run.config import AgentConfig, env_kwargs
    from snake_dqn.run.harness import Harness
    from snake_dqn.run.learner import build_agent
    from snake_dqn.run.train import training_env

    cfg = compose_train_config(["agent.start=weakest", "seeds=[0,1,2]", *QUICK])
    kwargs, seeds = env_kwargs(cfg), [0, 1, 2]
    env = training_env(cfg, seeds, kwargs)
    agent_cfg: AgentConfig = OmegaConf.to_object(cfg.agent)
    agent = build_agent(agent_cfg, env, seeds)  # untrained: its greedy policy is weak somewhere
    harness = Harness(cfg, Path(tmp_path), seeds, agent, env)
    starts = WeakestStarts(harness, seeds, share=1.0)
    assert starts(0) is None  # the first episode starts as agent.start=random
    options = starts(1)
    lattice = harness.yardstick.starts()
    for k in range(3):
        fractions = exact_fractions(agent.online, k, lattice, kwargs, float(cfg.task.eval_duration))
        np.testing.assert_allclose(starts.last["fractions"][k], fractions, rtol=1e-9, atol=1e-12)
        assert np.array_equal(options["alpha"][k], lattice[int(np.argmin(np.round(fractions, 9)))])


def test_a_share_of_zero_is_the_random_start():
    starts = WeakestStarts(harness=None, seeds=[0, 1], share=0.0)  # never asks for an evaluation
    assert all(starts(e) is None for e in range(5))


def metrics(run: Path, seed: int) -> dict:
    import json

    return json.loads((run / f"seed_{seed}" / "metrics.json").read_text())["eval"]


def test_weakest_starts_train_seed_k_as_its_single_run_and_resume_exactly(tmp_path):
    from snake_dqn.run.train import train

    weakest = ["agent.start=weakest", *QUICK, "checkpoint_every=100"]
    train(compose_train_config([*weakest, "agent.episodes=3", "seeds=[3,4]"]), tmp_path / "both")
    single = train(compose_train_config([*weakest, "agent.episodes=3", "seed=4"]), tmp_path / "one")
    assert metrics(tmp_path / "both", 4) == single[0]["eval"]
    train(compose_train_config([*weakest, "agent.episodes=2", "seeds=[3,4]"]), tmp_path / "resumed")
    train(
        compose_train_config([*weakest, "agent.episodes=3", "seeds=[3,4]", "resume=true"]),
        tmp_path / "resumed",
    )
    for seed in (3, 4):
        assert metrics(tmp_path / "resumed", seed) == metrics(tmp_path / "both", seed)


def test_weakest_needs_the_kinematic_robot_without_latency():
    from snake_dqn.run.config import ConfigError, validate

    with pytest.raises(
        ConfigError, match="agent.start='weakest' is invalid: .* with task.latency=1 use agent.start=random"
    ):
        validate(compose_train_config(["agent.start=weakest", "task.latency=1"]))


def test_a_weakest_share_without_the_weakest_start_is_refused():
    from snake_dqn.run.config import ConfigError, validate

    with pytest.raises(
        ConfigError, match="agent.weakest_start_share=0.3 is invalid: applies to agent.start=weakest"
    ):
        validate(compose_train_config(["agent.weakest_start_share=0.3"]))
    validate(compose_train_config(["agent.start=weakest", "agent.weakest_start_share=0.3"]))
    with pytest.raises(ConfigError, match=r"agent.weakest_start_share=1.5 is invalid: must lie in \[0, 1\]"):
        validate(compose_train_config(["agent.start=weakest", "agent.weakest_start_share=1.5"]))
