"""The standard DQN architecture (as in Stable-Baselines3 and CleanRL): the state alone in, one Q
value per action out. The paper's network instead takes the action as an input (5 numbers in, 1
out); this is the question of whether that form matters."""

from __future__ import annotations

import torch
from torch import nn


class PerActionMLP(nn.Module):
    """(N, n_state) -> (N, n_actions) through ReLU hidden layers (SB3's DQN default: 64, 64)."""

    per_action = True  #: the torch engine feeds states only and reads one output per action

    def __init__(self, n_state: int, n_actions: int, hidden=(64, 64)):
        super().__init__()
        layers: list[nn.Module] = []
        width = n_state
        for size in hidden:
            layers += [nn.Linear(width, size), nn.ReLU()]
            width = size
        layers.append(nn.Linear(width, n_actions))
        self.net = nn.Sequential(*layers)

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        return self.net(state)


def per_action_mlp(n_inputs: int, n_state: int, n_actions: int, hidden=(64, 64)) -> PerActionMLP:
    """A per-action network of your own: the state in, one Q value per action out.

    Its module sets `per_action = True`, so the torch engine feeds it states only.

    Args:
        n_inputs: Numbers in a state-action input (unused: this network takes the state alone).
        n_state: Numbers in a state.
        n_actions: Number of actions, its outputs.
        hidden: Widths of the hidden ReLU layers.

    Returns:
        A `PerActionMLP` mapping (N, n_state) to (N, n_actions).
    """
    return PerActionMLP(n_state, n_actions, tuple(hidden))
