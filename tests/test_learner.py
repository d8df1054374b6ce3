"""The learner behind its declared interface (snake_dqn.dqn.learner.Learner): both engines satisfy
it, and a learner from outside the package (agent.learner._target_, tests/learners_for_tests.py)
trains, checkpoints, resumes and evaluates through the run layer with no edit to snake_dqn/."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hydra_utils import QUICK, compose_train
from omegaconf import OmegaConf

from snake_dqn.common.interfaces import LearnerEnv, QFunction
from snake_dqn.dqn import Learner, make_agent
from snake_dqn.envs import SnakeVectorEnv
from snake_dqn.physics.swimmer_v5_env import SwimmerV5TorqueEnv
from snake_dqn.run.config import validate
from snake_dqn.train import train

LINEAR = "+agent.learner={_target_: learners_for_tests.LinearLearner, init_scale: 0.02}"


@pytest.mark.parametrize("engine", ["fast", "torch"])
def test_both_engines_are_learners_behind_the_interface(engine):
    cfg = compose_train([f"agent.engine={engine}"])
    env = SnakeVectorEnv(2, robot="swimmer")
    agent = make_agent(OmegaConf.to_object(cfg.agent), env, [0, 1])
    assert isinstance(env, LearnerEnv) and isinstance(agent.learner, Learner)
    assert isinstance(agent.q, QFunction) and agent.engine == engine
    # neither engine's learner inherits the other's code
    assert type(agent.learner).__mro__[1:] == (object,)


def test_the_swimmer_v5_env_declares_what_the_learner_reads_and_has_no_robot():
    env = SwimmerV5TorqueEnv(2)
    assert isinstance(env, LearnerEnv) and not hasattr(env, "robot")
    assert env.action_masks().shape == (2, 9) and env.action_masks().all()
    env.close()


def test_a_learner_of_your_own_trains_checkpoints_resumes_and_evaluates(tmp_path):
    from snake_dqn.run.checkpoint import load_policy
    from snake_dqn.run.evaluation import evaluate_run

    cfg = compose_train([*QUICK, "n_seeds=2", LINEAR])
    validate(cfg)
    whole = train(cfg, tmp_path / "whole")
    assert len(whole) == 2 and whole[0]["eval"] != whole[1]["eval"]  # each seed its own weights
    assert all(np.isfinite(m["eval"]["q_error"]) for m in whole)
    saved = json.loads((tmp_path / "whole" / "seed_1" / "metrics.json").read_text())
    again = evaluate_run(tmp_path / "whole", gait_figure=False)[1]  # rebuilt from the checkpoint
    assert again["dx"] == pytest.approx(saved["eval"]["dx"])
    policy = load_policy(tmp_path / "whole", seed=1)
    assert policy(np.zeros(3, dtype=np.float32)) in range(8)

    # half the budget, then a resume that grows it: the same run as the uninterrupted one
    half = compose_train([*QUICK[1:], "agent.episodes=1", "n_seeds=2", LINEAR])
    train(half, tmp_path / "half")
    resumed = train(compose_train([*QUICK, "n_seeds=2", LINEAR, "resume=true"]), tmp_path / "half")
    for a, b in zip(resumed, whole):
        assert a["eval"]["dx"] == b["eval"]["dx"] and a["episode_returns"] == b["episode_returns"]


@pytest.mark.parametrize(
    "overrides, message",
    [
        (
            ["agent.learner._target_=nosuch.Learner"],
            "agent.learner._target_='nosuch.Learner' cannot be built",
        ),
        (["agent.learner._target_=collections.OrderedDict"], "OrderedDict is not a Learner"),
        (["+variant=qr_dqn", "agent.learner.n_quantiles=0"], "agent.learner.n_quantiles=0 is invalid"),
        (["+variant=munchausen", "agent.learner.tau=0"], "agent.learner.tau=0 is invalid"),
        (["+variant=munchausen", "agent.n_step=3"], "agent.n_step=3 is invalid with Munchausen-DQN"),
        (
            ["+variant=qr_dqn", "agent.network._target_=snake_dqn.networks.layernorm.layernorm_mlp"],
            "agent.network is invalid with QR-DQN",
        ),
    ],
)
def test_a_learner_that_cannot_be_built_is_refused_before_training(overrides, message):
    from snake_dqn.run.config import ConfigError, compose_train_config, validate

    with pytest.raises(ConfigError) as refused:
        validate(compose_train_config(overrides))
    assert message in str(refused.value) and "\n" not in str(refused.value)
