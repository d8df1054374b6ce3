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

    Args:
        obs_dim: Numbers in an observation (3 for the paper's robots: two joints and theta).
        action_values: (n_actions, n_joints) joint velocities, the action half of the input.
        hidden: Widths of the hidden ReLU layers.
        seeds: One learner per seed, each initialised from its own generator.
        input_scale: (obs_dim + n_joints,) positive factors applied to the input; None for ones.
        init: `"torch"` (as torch.nn.Linear) or `"glorot"` (Keras' Glorot-uniform).

    Raises:
        ValueError: `input_scale` has the wrong shape or a non-positive value, or `init` is unknown.
    """

    def __init__(
        self,
        obs_dim: int,
        action_values: torch.Tensor,
        hidden: tuple[int, ...],
        seeds: list[int],
        input_scale: np.ndarray | None = None,
        init: str = "torch",
    ):
        super().__init__()
        self.register_buffer("action_values", torch.as_tensor(action_values, dtype=torch.float32))
        n_in = obs_dim + self.action_values.shape[1]
        scale = np.ones(n_in) if input_scale is None else np.asarray(input_scale, dtype=float)
        if scale.shape != (n_in,) or not np.all(np.isfinite(scale)) or np.any(scale <= 0):
            raise ValueError(f"input_scale must be {n_in} positive numbers, got {input_scale!r}")
        if init not in ("torch", "glorot"):
            raise ValueError(f"init must be 'torch' or 'glorot', got {init!r}")
        #: every input (state, then action) is multiplied by this before the first layer
        self.register_buffer("input_scale", torch.as_tensor(scale, dtype=torch.float32))
        sizes = [n_in, *hidden, 1]
        shapes = []
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            shapes += [(len(seeds), fan_in, fan_out), (len(seeds), 1, fan_out)]
        # Every parameter is a view into one flat buffer, so the optimizer and the target copy are a
        # few operations on one array (FastQ, RMSprop) instead of a few per parameter.
        self.flat = torch.zeros(sum(math.prod(shape) for shape in shapes))
        views, offset = [], 0
        for shape in shapes:
            views.append(nn.Parameter(self.flat[offset : offset + math.prod(shape)].view(shape)))
            offset += math.prod(shape)
        weights, biases = views[0::2], views[1::2]
        for k, seed in enumerate(seeds):
            generator = torch.Generator().manual_seed(int(seed))
            with torch.no_grad():
                for w, b in zip(weights, biases):
                    if init == "torch":  # torch.nn.Linear: weights and biases uniform in +-1/sqrt(fan_in)
                        bound = 1.0 / math.sqrt(w.shape[1])
                        w[k].uniform_(-bound, bound, generator=generator)
                        b[k].uniform_(-bound, bound, generator=generator)
                    else:  # Keras' Dense default: Glorot-uniform weights, zero biases
                        bound = math.sqrt(6.0 / (w.shape[1] + w.shape[2]))
                        w[k].uniform_(-bound, bound, generator=generator)
        self.weights, self.biases = nn.ParameterList(weights), nn.ParameterList(biases)

    @property
    def n_actions(self) -> int:
        return self.action_values.shape[0]

    def forward(self, state_action: torch.Tensor) -> torch.Tensor:
        """(K, N, obs_dim + n_joints) -> (K, N); the inputs are scaled by `input_scale` first."""
        x = state_action * self.input_scale
        last = len(self.weights) - 1
        # the lists' own dicts: iterating a ParameterList costs more than the tiny layers' matmuls
        layers = zip(self.weights._parameters.values(), self.biases._parameters.values())
        for i, (w, b) in enumerate(layers):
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
