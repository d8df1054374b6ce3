"""The state-action Q-network of §4.3, with a leading seed axis so K learners train as one."""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn


class QNetwork(nn.Module):
    """Q(s, a): input = state concatenated with the action's joint velocities (5 numbers for the
    paper's robots), hidden ReLU layers (50 and 10 by default), one linear output.

    Parameters are stacked over `n_seeds` learners: weights (K, fan_in, fan_out), biases (K, 1, fan_out),
    and the forward pass is one batched matmul per layer. Seed k is initialised with its own
    generator exactly like torch.nn.Linear (uniform in +-1/sqrt(fan_in)), so learner k of a K-seed
    network equals a one-seed network built with `seeds[k]`.
    """

    def __init__(self, obs_dim: int, action_values: torch.Tensor, hidden: tuple[int, ...], seeds: list[int]):
        super().__init__()
        self.register_buffer("action_values", torch.as_tensor(action_values, dtype=torch.float32))
        sizes = [obs_dim + self.action_values.shape[1], *hidden, 1]
        weights, biases = [], []
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            weights.append(nn.Parameter(torch.empty(len(seeds), fan_in, fan_out)))
            biases.append(nn.Parameter(torch.empty(len(seeds), 1, fan_out)))
        for k, seed in enumerate(seeds):
            generator = torch.Generator().manual_seed(int(seed))
            with torch.no_grad():
                for w, b in zip(weights, biases):
                    bound = 1.0 / math.sqrt(w.shape[1])
                    w[k].uniform_(-bound, bound, generator=generator)
                    b[k].uniform_(-bound, bound, generator=generator)
        self.weights, self.biases = nn.ParameterList(weights), nn.ParameterList(biases)

    @property
    def n_actions(self) -> int:
        return self.action_values.shape[0]

    def forward(self, state_action: torch.Tensor) -> torch.Tensor:
        """(K, N, obs_dim + n_joints) -> (K, N)."""
        x = state_action
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            x = torch.baddbmm(b, x, w)
            if i < last:
                x = torch.relu(x)
        return x.squeeze(-1)

    def q_value(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """Q(s_j, a_j) for obs (K, B, obs_dim) and action indices (K, B) -> (K, B)."""
        return self(torch.cat([obs, self.action_values[actions]], dim=-1))

    def all_q_values(self, obs: torch.Tensor) -> torch.Tensor:
        """Q(s, a) for every action in one batched evaluation: obs (K, B, obs_dim) -> (K, B, n_actions)."""
        k, b, d = obs.shape
        pairs = torch.cat(
            [obs[:, :, None, :].expand(k, b, self.n_actions, d), self.action_values.expand(k, b, -1, -1)],
            dim=-1,
        )
        return self(pairs.reshape(k, b * self.n_actions, -1)).reshape(k, b, self.n_actions)


class FastQ:
    """The training hot path's view of a QNetwork: numpy arrays sharing the parameters' memory, with a
    hand-written forward and backward pass.

    The network is tiny (5 -> 50 -> 10 -> 1), so the cost of a step is the per-call overhead of the
    array library; numpy's is several times lower than torch's for matrices this small. Updating the
    numpy views updates the torch parameters in place, so checkpoints, evaluation and the autograd
    forward pass (`QNetwork.forward`, which tests compare this with) always see the same weights.
    """

    def __init__(self, network: QNetwork):
        self.weights = [w.detach().numpy() for w in network.weights]
        self.biases = [b.detach().numpy() for b in network.biases]
        self.action_values = network.action_values.numpy()

    @property
    def parameters(self) -> list[np.ndarray]:
        return [p for layer in zip(self.weights, self.biases) for p in layer]

    def forward(self, x: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
        """(K, N, n_in) -> Q (K, N), and each layer's input (kept for the backward pass)."""
        inputs = []
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            inputs.append(x)
            x = x @ w + b
            if i < last:
                x = np.maximum(x, 0.0)
        return x[..., 0], inputs

    def backward(self, inputs: list[np.ndarray], d_q: np.ndarray) -> list[np.ndarray]:
        """Gradients (in `parameters` order) of sum(d_q * Q) with respect to every weight and bias."""
        grads = []
        d = d_q[..., None]
        for i in range(len(self.weights) - 1, -1, -1):
            x = inputs[i]
            grads += [d.sum(axis=1, keepdims=True), np.swapaxes(x, 1, 2) @ d]  # bias, weight
            if i > 0:
                d = (d @ np.swapaxes(self.weights[i], 1, 2)) * (x > 0)  # x = relu(previous) here
        return grads[::-1]

    def state_action(self, obs: np.ndarray, actions: np.ndarray) -> np.ndarray:
        return np.concatenate([obs, self.action_values[actions]], axis=-1)

    def all_q_values(self, obs: np.ndarray) -> np.ndarray:
        """Q(s, a) of every action, obs (K, B, n_obs) -> (K, B, n_actions), in one forward pass."""
        k, b, d = obs.shape
        n = len(self.action_values)
        pairs = np.empty((k, b, n, d + self.action_values.shape[1]), dtype=np.float32)
        pairs[..., :d] = obs[:, :, None, :]
        pairs[..., d:] = self.action_values
        q, _ = self.forward(pairs.reshape(k, b * n, -1))
        return q.reshape(k, b, n)

    def copy_from(self, other: FastQ) -> None:
        for mine, theirs in zip(self.parameters, other.parameters):
            np.copyto(mine, theirs)


class RMSprop:
    """RMSprop exactly as torch.optim.RMSprop without momentum or centering, on numpy parameters:
    v <- alpha v + (1 - alpha) g^2;  p <- p - lr g / (sqrt(v) + eps). Elementwise, so one optimizer
    over seed-stacked parameters is K independent optimizers."""

    def __init__(self, parameters: list[np.ndarray], lr: float, alpha: float, eps: float):
        self.parameters, self.lr, self.alpha, self.eps = parameters, lr, alpha, eps
        self.square_avg = [np.zeros_like(p) for p in parameters]

    def step(self, grads: list[np.ndarray]) -> None:
        for p, g, v in zip(self.parameters, grads, self.square_avg):
            v *= self.alpha
            v += (1.0 - self.alpha) * (g * g)
            denominator = np.sqrt(v)
            denominator += self.eps
            p -= self.lr * (g / denominator)

    def state_dict(self) -> dict:
        return {"square_avg": [torch.from_numpy(v.copy()) for v in self.square_avg]}

    def load_state_dict(self, state: dict) -> None:
        for v, saved in zip(self.square_avg, state["square_avg"]):
            np.copyto(v, saved.numpy())
