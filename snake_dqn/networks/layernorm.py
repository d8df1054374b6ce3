"""A state-action MLP with LayerNorm after each hidden layer: the paper's 5-input form of Q(s, a)
(state and the action's joint velocities in, one value out), normalised."""

from __future__ import annotations

from torch import nn


def layernorm_mlp(n_inputs: int, n_state: int, n_actions: int, hidden=(50, 10)) -> nn.Module:
    """(N, n_inputs) -> (N, 1): Linear, LayerNorm, ReLU per hidden layer, then a linear output.

    A network of your own in the form the torch engine builds (`agent.network._target_`): called
    once per seed with the sizes below, it returns one seed's module.

    Args:
        n_inputs: Numbers in a state-action input (the state, then the action's joint velocities).
        n_state: Numbers in a state.
        n_actions: Number of actions.
        hidden: Widths of the hidden layers.

    Returns:
        A `torch.nn.Module` mapping (N, n_inputs) to (N, 1).
    """
    layers: list[nn.Module] = []
    width = n_inputs
    for size in hidden:
        layers += [nn.Linear(width, size), nn.LayerNorm(size), nn.ReLU()]
        width = size
    layers.append(nn.Linear(width, 1))
    return nn.Sequential(*layers)
