"""A learner from outside the package (agent.learner._target_): a linear Q per action in numpy.

It implements snake_dqn.dqn.learner.Learner and nothing else of the package: the tests train,
checkpoint, resume and evaluate it through the run layer with no edit to snake_dqn/."""

from __future__ import annotations

import numpy as np


class LinearQ:
    """Q(s, a) = w[k, a] . [s * scale, 1] for K seeds (snake_dqn.common.interfaces.QFunction)."""

    expensive = False

    def __init__(self, weights: np.ndarray, action_values: np.ndarray, scale: np.ndarray):
        self.weights, self.action_values, self.scale = weights, action_values, scale
        self.n_seeds, self.n_state = weights.shape[0], weights.shape[2] - 1

    def features(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float64) * self.scale
        return np.concatenate([obs, np.ones((*obs.shape[:-1], 1))], axis=-1)

    def all_q_values(self, obs: np.ndarray) -> np.ndarray:
        return np.einsum("kbi,kai->kba", self.features(obs), self.weights).astype(np.float32)

    def greedy(self, obs: np.ndarray, allowed: np.ndarray | None = None) -> np.ndarray:
        q = self.all_q_values(np.asarray(obs)[:, None, :])[:, 0]
        return (q if allowed is None else np.where(allowed, q, -np.inf)).argmax(axis=-1)


class LinearLearner:
    """Semi-gradient Q-learning of a linear Q on the minibatch mean of (y - Q)^2."""

    engine = "linear_for_tests"

    def __init__(self, agent, n_state, action_values, seeds, input_scale=None, init_scale: float = 0.01):
        self.cfg = agent
        n_actions = len(action_values)
        weights = np.stack(
            [np.random.default_rng(s).normal(scale=init_scale, size=(n_actions, n_state + 1)) for s in seeds]
        )
        scale = np.ones(n_state) if input_scale is None else np.asarray(input_scale)[:n_state]
        self.q = LinearQ(weights, np.asarray(action_values), scale)
        self.target = LinearQ(weights.copy(), np.asarray(action_values), scale)

    def update(self, memory, index, lr):
        b = memory.gather(index)
        next_q = self.target.all_q_values(b.next_observations).astype(np.float64)
        if b.next_masks is not None:
            next_q = np.where(b.next_masks, next_q, -np.inf)
        y = b.rewards + b.discounts * next_q.max(axis=-1)
        x = self.q.features(b.observations)
        q = np.take_along_axis(self.q.all_q_values(b.observations), b.actions[..., None], -1)[..., 0]
        error = y - q
        grad = np.zeros_like(self.q.weights)
        k = np.arange(grad.shape[0])[:, None]
        np.add.at(grad, (k, b.actions), -2.0 * error[..., None] * x / error.shape[1])
        self.q.weights -= lr * 10.0 * grad
        return error.astype(np.float32), q.astype(np.float32)

    def sync_target(self, tau: float = 1.0) -> None:
        self.target.weights[:] = tau * self.q.weights + (1.0 - tau) * self.target.weights

    def state_dict(self) -> dict:
        return {"weights": self.q.weights.copy(), "target_weights": self.target.weights.copy()}

    def load_state_dict(self, state: dict) -> None:
        self.q.weights[:] = state["weights"]
        self.target.weights[:] = state["target_weights"]


class ThreadsSeenLearner(LinearLearner):
    """LinearLearner that notes, at its first update, the threads torch and the BLAS libraries
    (threadpoolctl) would use then: a training's compute threads
    (snake_dqn.common.threads.compute_threads)."""

    seen: list = []

    def update(self, memory, index, lr):
        if not ThreadsSeenLearner.seen:
            import torch
            from threadpoolctl import threadpool_info

            blas = sorted({i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"})
            ThreadsSeenLearner.seen.append((torch.get_num_threads(), blas))
        return super().update(memory, index, lr)
