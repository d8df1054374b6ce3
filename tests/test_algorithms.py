"""DQN variants as plugins on the torch engine (snake_dqn/algorithms/, conf/variant/): each trains,
checkpoints, resumes and evaluates through the run layer, and its loss or target against a hand
computation."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from hydra_utils import QUICK, compose_train

from snake_dqn.run.config import validate
from snake_dqn.train import train


def train_checkpoint_resume_evaluate(tmp_path, variant: str, engine: str) -> None:
    from snake_dqn.run.checkpoint import load_policy
    from snake_dqn.run.evaluation import evaluate_run

    overrides = [f"+variant={variant}", "n_seeds=2"]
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
