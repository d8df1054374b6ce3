"""DQN variants as plugins on the torch engine (snake_dqn/algorithms/, conf/variant/): each trains,
checkpoints, resumes and evaluates through the run layer, and its loss or target against a hand
computation."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from hydra_utils import QUICK, compose_train

from snake_dqn.envs import SnakeVectorEnv
from snake_dqn.run.config import validate
from snake_dqn.train import train


def train_checkpoint_resume_evaluate(tmp_path, variant: str, engine: str) -> None:
    from snake_dqn.run.checkpoint import load_policy
    from snake_dqn.run.evaluation import evaluate_run

    # two updates per iteration, not the variant's four: the same checks at half the updates, and a
    # count of updates that is not the count of iterations (the target's sync counts updates)
    overrides = [f"+variant={variant}", "n_seeds=2", "agent.updates_per_iteration=2"]
    cfg = compose_train([*QUICK, *overrides])
    validate(cfg)
    whole = train(cfg, tmp_path / "whole")
    assert len(whole) == 2 and all(np.isfinite(m["eval"]["q_error"]) for m in whole)
    saved = json.loads((tmp_path / "whole" / "seed_1" / "metrics.json").read_text())
    again = evaluate_run(tmp_path / "whole", gait_figure=False)[1]  # rebuilt from the checkpoint
    assert again["dx"] == pytest.approx(saved["eval"]["dx"])
    assert load_policy(tmp_path / "whole", seed=1)(np.zeros(3, dtype=np.float32)) in range(8)
    checkpoint = torch.load(tmp_path / "whole" / "checkpoint.pt", weights_only=False)
    assert checkpoint["agent"]["engine"] == engine
    # half the budget, then a resume that grows it: the same run as the uninterrupted one
    train(compose_train([*QUICK[1:], "agent.episodes=1", *overrides]), tmp_path / "half")
    resumed = train(compose_train([*QUICK, *overrides, "resume=true"]), tmp_path / "half")
    for a, b in zip(resumed, whole):
        assert a["eval"]["dx"] == b["eval"]["dx"] and a["episode_returns"] == b["episode_returns"]


def test_qr_dqn_trains_checkpoints_resumes_and_evaluates(tmp_path):
    train_checkpoint_resume_evaluate(tmp_path, "qr_dqn", "qr_dqn")


def test_the_quantile_huber_loss_against_its_written_out_sum():
    from snake_dqn.algorithms.qr_dqn import quantile_huber_loss

    rng = np.random.default_rng(0)
    prediction, target = rng.normal(size=(2, 3, 4)), rng.normal(scale=2, size=(2, 3, 4))
    n, total = 4, 0.0
    for k in range(2):
        per_sample = []
        for b in range(3):
            value = 0.0
            for i in range(n):
                tau = (2 * i + 1) / (2 * n)
                for j in range(n):
                    u = target[k, b, j] - prediction[k, b, i]
                    huber = 0.5 * u * u if abs(u) <= 1 else abs(u) - 0.5
                    value += abs(tau - (u < 0)) * huber / n
            per_sample.append(value)
        total += np.mean(per_sample)
    got = quantile_huber_loss(torch.as_tensor(prediction), torch.as_tensor(target))
    assert float(got) == pytest.approx(total, rel=1e-12)


def test_munchausen_trains_checkpoints_resumes_and_evaluates(tmp_path):
    train_checkpoint_resume_evaluate(tmp_path, "munchausen", "munchausen")


def test_the_munchausen_target_against_a_hand_computation():
    from omegaconf import OmegaConf

    from snake_dqn.dqn.torch_engine import Batch
    from snake_dqn.run.learner import build_agent

    cfg = compose_train(["+variant=munchausen", "agent.mask_null_actions=true"])
    env = SnakeVectorEnv(2, robot="swimmer")
    learner = build_agent(OmegaConf.to_object(cfg.agent), env, [0, 1]).learner
    rng = np.random.default_rng(1)
    obs = torch.as_tensor(rng.uniform(-1.5, 1.5, size=(2, 5, 3)), dtype=torch.float32)
    nxt = torch.as_tensor(rng.uniform(-1.5, 1.5, size=(2, 5, 3)), dtype=torch.float32)
    actions = torch.as_tensor(rng.integers(0, 8, size=(2, 5)))
    rewards = torch.as_tensor(rng.normal(size=(2, 5)), dtype=torch.float32)
    masks = torch.as_tensor(rng.random((2, 5, 8)) < 0.7)
    masks[..., 0] = True
    b = Batch(obs, actions, rewards, nxt, torch.full((2, 5), 0.9), masks)
    with torch.no_grad():
        got = learner.td_target(b).numpy()
        q_s, q_next = learner.target.all_q(obs).double().numpy(), learner.target.all_q(nxt).double().numpy()
    tau, alpha, want = 0.03, 0.9, np.zeros((2, 5))
    for k in range(2):
        for j in range(5):
            z = q_s[k, j] / tau
            log_pi = z - z.max() - np.log(np.exp(z - z.max()).sum())
            bonus = alpha * np.clip(tau * log_pi[actions[k, j]], -1.0, 0.0)
            allowed = masks[k, j].numpy()
            z = q_next[k, j, allowed] / tau
            log_pi = z - z.max() - np.log(np.exp(z - z.max()).sum())
            soft = (np.exp(log_pi) * (q_next[k, j, allowed] - tau * log_pi)).sum()
            want[k, j] = rewards[k, j] + bonus + 0.9 * soft
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5)
