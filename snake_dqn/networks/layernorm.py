"""A state-action MLP with LayerNorm after each hidden layer: the paper's 5-input form of Q(s, a)
(state and the action's joint velocities in, one value out), normalised."""

from __future__ import annotations

from torch import nn


def layernorm_mlp(n_inputs: int, n_state: int, n_actions: int, hidden=(50, 10)) -> nn.Module:
    """(N, n_inputs) -> (N, 1): Linear, LayerNorm, ReLU per hidden layer, then a linear output."""
    layers: list[nn.Module] = []
    width = n_inputs
    for size in hidden:
        layers += [nn.Linear(width, size), nn.LayerNorm(size), nn.ReLU()]
        width = size
    layers.append(nn.Linear(width, 1))
    return nn.Sequential(*layers)
