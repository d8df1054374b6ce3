"""The state-action Q-network of §4.3, with a leading seed axis so K learners train as one."""

from __future__ import annotations

import math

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
            bound = 1.0 / math.sqrt(fan_in)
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
